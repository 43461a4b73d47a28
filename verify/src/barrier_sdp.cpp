// The log-det barrier of a small SDP minimized by Newton's method (barrier_sdp.hpp), the method of
// Boyd & Vandenberghe, Convex Optimization, 9.5 and 11.3: for each barrier weight mu, Newton steps
// on phi_mu(y) / mu = c^T y / mu - sum_b log det G_b(y), a self-concordant function (Nesterov and
// Nemirovski), with a backtracking line search from the full step; a trial point outside the
// domain (a block not positive definite) is rejected like one that does not decrease phi, so every
// iterate is strictly feasible. A stage is centred when the squared Newton decrement
// lambda^2 = g^T H^-1 g is at most kCentred; when no step along the Newton direction decreases phi
// any more (out of halvings) it has stalled, which is not centred: near the central path
// (kNearCentral) its own lambda still bounds the gap, farther away the solve ends. mu falls tenfold
// per centred (or near-central stalled) stage, each stage warm-started from the last.
//
// Derivatives: d log det G = tr(G^-1 dG), d^2 log det G = -tr(G^-1 dG G^-1 dG). With G = L L^T and
// S_k = L^-1 F_k L^-T, tr(G^-1 F_k) = tr(S_k) and tr(G^-1 F_a G^-1 F_b) = vec(S_a) . vec(S_b), so a
// block's whole Hessian is one product S^T S. The line search needs only values (the factors).
//
// The gap of a centred point. F = -sum log det is a self-concordant barrier with parameter theta (the
// summed block sizes): ||F'(y)||*_y <= sqrt(theta), and the central point y*(mu) has
// c^T y*(mu) - optimum <= mu theta. At y with Newton decrement lambda < 1 of f = phi_mu / mu (lambda^2
// = g^T H^-1 g, the dual local norm of f'), r = ||y - y*(mu)||_y satisfies r^2 / (1 + r) <=
// <f'(y) - f'(y*), y - y*> <= lambda r (self-concordance; Nesterov, Introductory Lectures on Convex
// Optimization, ch. 4), so r <= lambda / (1 - lambda), and c^T (y - y*(mu)) = mu <f'(y) - F'(y), y - y*>
// <= mu (lambda + sqrt(theta)) r. Hence c^T y - optimum <= mu (theta + (lambda + sqrt(theta)) lambda /
// (1 - lambda)); with lambda^2 <= kCentred the second term is below 1e-4 mu sqrt(theta). The bound
// is exact arithmetic's: the solver is trusted only with where to look (its callers certify).
#include "barrier_sdp.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "spoofguard/common/number_text.hpp"

namespace spoofguard::verify::detail {
namespace {

using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr int kMaxStages = 40;
constexpr int kMaxStageIterations = 200;
constexpr double kCentred = 1e-9;        // squared Newton decrement g^T H^-1 g at which a stage is centred
constexpr double kArmijo = 0.25;         // sufficient decrease: phi(y + s d) - phi(y) < kArmijo s g^T d
constexpr int kMaxBacktracks = 40;       // halvings of the step: 2^-40 is below any useful step
// A stage that stalls (rounding ends its line search) with g^T H^-1 g below this (lambda < 1/2) is
// near the central path: its own lambda bounds the gap (central_path_gap), and the next mu may go on.
constexpr double kNearCentral = 0.25;

// A block's nonzero directions, gathered once: G_b(y) = constant + directions * y(variables), with
// the matrices as columns vec(F_kb) (column-major, so `directions` is also [F_1b F_2b ...]).
struct BlockTerms {
  Index dim = 0;
  VectorXd constant;             // vec(-F_0b)
  std::vector<Index> variables;  // increasing
  MatrixXd directions;           // dim^2 x variables.size()
};

std::vector<BlockTerms> gather(const SdpaProblem& problem) {
  std::vector<BlockTerms> blocks;
  for (std::size_t b = 0; b < problem.block_sizes.size(); ++b) {
    BlockTerms block;
    const bool diagonal = problem.block_sizes[b] < 0;
    block.dim = std::abs(problem.block_sizes[b]);
    const Index dim = block.dim;
    auto dense = [&](const MatrixXd& F) -> MatrixXd {
      if (F.size() == 0) return MatrixXd::Zero(dim, dim);
      return diagonal ? MatrixXd(F.diagonal().asDiagonal()) : F;
    };
    const MatrixXd constant = -dense(problem.F[0][b]);
    block.constant = Eigen::Map<const VectorXd>(constant.data(), dim * dim);
    std::vector<MatrixXd> terms;
    for (Index k = 0; k < problem.c.size(); ++k) {
      MatrixXd F = dense(problem.F[static_cast<std::size_t>(k + 1)][b]);
      if (F.cwiseAbs().maxCoeff() == 0.0) continue;
      block.variables.push_back(k);
      terms.push_back(std::move(F));
    }
    block.directions.resize(dim * dim, static_cast<Index>(terms.size()));
    for (std::size_t t = 0; t < terms.size(); ++t) {
      block.directions.col(static_cast<Index>(t)) = Eigen::Map<const VectorXd>(terms[t].data(), dim * dim);
    }
    blocks.push_back(std::move(block));
  }
  return blocks;
}

// phi_mu / mu at one point: the blocks' Cholesky factors, and the derivatives formed from them.
class BarrierPoint {
 public:
  explicit BarrierPoint(const std::vector<BlockTerms>& blocks) : blocks_(&blocks), factors_(blocks.size()) {}

  // Factors every block at y; false outside the domain. The value needs nothing else.
  bool evaluate(const SdpaProblem& problem, const VectorXd& y) {
    if (!y.allFinite()) return false;
    double log_det = 0;
    for (std::size_t b = 0; b < blocks_->size(); ++b) {
      const BlockTerms& block = (*blocks_)[b];
      VectorXd g = block.constant;
      for (std::size_t t = 0; t < block.variables.size(); ++t) {
        g += y(block.variables[t]) * block.directions.col(static_cast<Index>(t));
      }
      factors_[b].compute(Eigen::Map<const MatrixXd>(g.data(), block.dim, block.dim));
      if (factors_[b].info() != Eigen::Success) return false;
      const auto d = factors_[b].matrixLLT().diagonal();
      if (!(d.array() > 0).all() || !d.allFinite()) return false;
      log_det += 2.0 * d.array().log().sum();
    }
    objective = problem.c.dot(y);
    log_det_sum = log_det;
    return std::isfinite(objective) && std::isfinite(log_det);
  }

  // The gradient and Hessian of phi_mu / mu at the point last evaluated.
  void derive(const SdpaProblem& problem, double mu, VectorXd& gradient, MatrixXd& hessian) const {
    const Index n = problem.c.size();
    gradient = problem.c / mu;
    hessian = MatrixXd::Zero(n, n);
    for (std::size_t b = 0; b < blocks_->size(); ++b) {
      const BlockTerms& block = (*blocks_)[b];
      const Index d = block.dim, terms = static_cast<Index>(block.variables.size());
      if (terms == 0) continue;
      const MatrixXd L_inverse = factors_[b].matrixL().solve(MatrixXd::Identity(d, d));
      const MatrixXd A = L_inverse * Eigen::Map<const MatrixXd>(block.directions.data(), d, d * terms);  // L^-1 F_k
      MatrixXd A_transposed(d, d * terms);
      for (Index t = 0; t < terms; ++t) A_transposed.middleCols(t * d, d) = A.middleCols(t * d, d).transpose();
      const MatrixXd S = L_inverse * A_transposed;  // [S_1 ... S_T], S_k = L^-1 F_k L^-T (F_k symmetric)
      const Eigen::Map<const MatrixXd> S_vec(S.data(), d * d, terms);
      const MatrixXd H = S_vec.transpose() * S_vec;
      for (Index a = 0; a < terms; ++a) {
        const Index i = block.variables[static_cast<std::size_t>(a)];
        gradient(i) -= S.middleCols(a * d, d).trace();
        for (Index c = 0; c < terms; ++c) hessian(i, block.variables[static_cast<std::size_t>(c)]) += H(a, c);
      }
    }
  }

  double objective = 0;    // c^T y
  double log_det_sum = 0;  // sum_b log det G_b(y): phi_mu(y) / mu = objective / mu - log_det_sum

 private:
  const std::vector<BlockTerms>* blocks_;  // a pointer: points are swapped
  std::vector<Eigen::LLT<MatrixXd>> factors_;
};

enum class StageEnd {
  kCentred,                    // g^T H^-1 g <= kCentred
  kTargetReached,              // a point of the domain with c^T y <= objective_target
  kIterationLimit,             // the stage's budget of Newton steps spent
  kStalled,                    // no halving of the Newton step decreases phi: not centred
  kStartOutsideDomain,         // the stage's start is not strictly feasible (only y0 can be)
  kDerivativesNotFinite,       // a gradient or Hessian entry is not finite
  kHessianNotPositiveDefinite, // no Cholesky factorization, not even with the shifts of newton_step
  kDecrementNegative,          // g^T H^-1 g < 0 or not finite: the step is no descent direction
};

std::string to_text(StageEnd end) {
  switch (end) {
    case StageEnd::kCentred: return "centred";
    case StageEnd::kTargetReached: return "target reached";
    case StageEnd::kIterationLimit: return "iteration limit";
    case StageEnd::kStalled: return "stalled";
    case StageEnd::kStartOutsideDomain: return "start outside the domain";
    case StageEnd::kDerivativesNotFinite: return "derivatives not finite";
    case StageEnd::kHessianNotPositiveDefinite: return "Hessian not positive definite";
    case StageEnd::kDecrementNegative: break;
  }
  return "Newton decrement negative";
}

// -H^-1 g. H is positive definite in exact arithmetic (the blocks' directions are independent);
// when rounding makes its Cholesky factorization fail, a growing multiple of its largest diagonal
// entry is added, as a Levenberg-Marquardt step (shorter, still a descent direction).
bool newton_step(const MatrixXd& hessian, const VectorXd& gradient, VectorXd& step) {
  const double scale = hessian.diagonal().cwiseAbs().maxCoeff();
  const MatrixXd identity = MatrixXd::Identity(hessian.rows(), hessian.cols());
  for (const double shift : {0.0, 1e-14, 1e-12, 1e-10, 1e-8}) {
    const Eigen::LLT<MatrixXd> llt(hessian + shift * scale * identity);
    if (llt.info() != Eigen::Success) continue;
    step = -llt.solve(gradient);
    if (step.allFinite()) return true;
  }
  return false;
}

// One stage: Newton's method on phi_mu / mu from y (strictly feasible), in place.
class Stage {
 public:
  Stage(const SdpaProblem& problem, const std::vector<BlockTerms>& blocks, double objective_target)
      : problem_(problem), point_(blocks), trial_(blocks), target_(objective_target) {}

  StageEnd run(VectorXd& y, double mu, int max_iterations, int& iterations) {
    if (!point_.evaluate(problem_, y)) return StageEnd::kStartOutsideDomain;
    if (point_.objective <= target_) return StageEnd::kTargetReached;
    VectorXd gradient;
    MatrixXd hessian;
    for (int k = 0; k < max_iterations; ++k) {
      point_.derive(problem_, mu, gradient, hessian);
      if (!gradient.allFinite() || !hessian.allFinite()) return StageEnd::kDerivativesNotFinite;
      VectorXd step;
      if (!newton_step(hessian, gradient, step)) return StageEnd::kHessianNotPositiveDefinite;
      decrement_ = -gradient.dot(step);  // g^T H^-1 g
      if (!(decrement_ >= 0) || !std::isfinite(decrement_)) return StageEnd::kDecrementNegative;
      if (decrement_ <= kCentred) return StageEnd::kCentred;
      ++iterations;
      if (!line_search(y, step, mu)) return StageEnd::kStalled;
      if (point_.objective <= target_) return StageEnd::kTargetReached;  // strictly feasible and at the target
    }
    return StageEnd::kIterationLimit;
  }

  // g^T H^-1 g at the last point the stage derived (its value at kCentred)
  double decrement() const { return decrement_; }

 private:
  // Backtracking from the full step; the first trial point in the domain that reaches the target or
  // decreases phi enough is taken (y and point_ become it). Sufficient decrease is tested on the
  // difference, s c^T d / mu - (log det sum at the trial - at y), not on the values (up to 1e10 at
  // small mu, whose rounding would swamp a late stage's decrease).
  bool line_search(VectorXd& y, const VectorXd& step, double mu) {
    const double slope = problem_.c.dot(step) / mu;
    double s = 1.0;
    for (int backtracks = 0; backtracks < kMaxBacktracks; ++backtracks, s *= 0.5) {
      const VectorXd candidate = y + s * step;
      if (!trial_.evaluate(problem_, candidate)) continue;
      const double change = s * slope - (trial_.log_det_sum - point_.log_det_sum);
      if (trial_.objective <= target_ || change < -kArmijo * s * decrement_) {  // strictly: equal is rounding
        y = candidate;
        std::swap(point_, trial_);
        return true;
      }
    }
    return false;
  }

  const SdpaProblem& problem_;
  BarrierPoint point_, trial_;
  double target_;
  double decrement_ = 0;
};

// The bound on c^T y - optimum at a point of decrement^2 = `decrement` < 1 (the header's derivation).
double central_path_gap(double mu, double theta, double decrement) {
  const double lambda = std::sqrt(decrement);
  return mu * (theta + (lambda + std::sqrt(theta)) * lambda / (1.0 - lambda));
}

}  // namespace

BarrierSolution solve_barrier_sdp(const SdpaProblem& problem, const VectorXd& y0, const BarrierOptions& options) {
  const std::vector<BlockTerms> blocks = gather(problem);
  double theta = 0;
  for (const Index size : problem.block_sizes) theta += static_cast<double>(std::abs(size));
  const bool feasibility = std::isfinite(options.objective_target);
  BarrierSolution solution;
  solution.y = y0;
  Stage stage(problem, blocks, options.objective_target);
  double mu = 0.1;
  while (solution.iterations < options.max_iterations) {
    if (solution.stages == kMaxStages) {
      solution.status = "stage limit";
      break;
    }
    VectorXd y = solution.y;
    const int budget = std::min(kMaxStageIterations, options.max_iterations - solution.iterations);
    const StageEnd end = stage.run(y, mu, budget, solution.iterations);
    ++solution.stages;
    solution.status = to_text(end);
    solution.y = y;  // the last accepted point (y0 itself when it is outside the domain)
    if (end == StageEnd::kIterationLimit) continue;  // the same mu again: the stage is not centred
    if (end == StageEnd::kTargetReached) solution.target_reached = true;
    const bool near_central = end == StageEnd::kStalled && stage.decrement() < kNearCentral;
    if (end == StageEnd::kStalled) solution.status += " (g^T H^-1 g = " + common::text::number(stage.decrement(), 3) + ")";
    if (end != StageEnd::kCentred && !near_central) break;  // reached, failed, or stalled far from the path
    solution.gap = central_path_gap(mu, theta, stage.decrement());
    const double objective = problem.c.dot(solution.y);
    if (feasibility) {
      if (objective - solution.gap > options.objective_target) {
        solution.target_unreachable = true;
        break;
      }
    } else if (solution.gap <= std::max(options.gap_target, 1e-4 * std::abs(objective))) {
      break;  // close enough: the optimum is within gap_target, or within 1e-4 of the objective's size
    }
    mu *= 0.1;
  }
  return solution;
}

}  // namespace spoofguard::verify::detail
