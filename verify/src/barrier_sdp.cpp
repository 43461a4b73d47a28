// The log-det barrier of a small SDP minimized by Ipopt with exact derivatives (barrier_sdp.hpp):
// d log det G = tr(G^-1 dG), d^2 log det G = -tr(G^-1 dG G^-1 dG). Outside the domain (a block not
// positive definite) an evaluation fails and Ipopt shortens its step, so every iterate is strictly
// feasible; mu falls tenfold per centred stage, each stage warm-started from the last.
#include "barrier_sdp.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

namespace spoofguard::verify::detail {
namespace {

using Ipopt::Index;
using Ipopt::Number;

// The blocks' nonzero directions, gathered once: term (variable k, F_kb).
struct BlockTerms {
  Eigen::Index size = 0;  // > 0 dense, < 0 diagonal
  Eigen::MatrixXd constant;  // -F_0b (dense, |size| square)
  std::vector<std::pair<Eigen::Index, Eigen::MatrixXd>> terms;
};

std::vector<BlockTerms> gather(const SdpaProblem& problem) {
  std::vector<BlockTerms> blocks;
  for (std::size_t b = 0; b < problem.block_sizes.size(); ++b) {
    BlockTerms block;
    block.size = problem.block_sizes[b];
    const Eigen::Index dim = std::abs(block.size);
    auto dense = [&](const Eigen::MatrixXd& F) -> Eigen::MatrixXd {
      if (F.size() == 0) return Eigen::MatrixXd::Zero(dim, dim);
      if (block.size > 0) return F;
      return Eigen::MatrixXd(F.diagonal().asDiagonal());
    };
    block.constant = -dense(problem.F[0][b]);
    for (Eigen::Index k = 0; k < problem.c.size(); ++k) {
      const Eigen::MatrixXd& F = problem.F[static_cast<std::size_t>(k + 1)][b];
      if (F.size() == 0 || dense(F).cwiseAbs().maxCoeff() == 0.0) continue;
      block.terms.emplace_back(k, dense(F));
    }
    blocks.push_back(std::move(block));
  }
  return blocks;
}

class BarrierNlp : public Ipopt::TNLP {
 public:
  BarrierNlp(const SdpaProblem& problem, const std::vector<BlockTerms>& blocks, Eigen::VectorXd y0, double mu)
      : problem_(problem), blocks_(blocks), y0_(std::move(y0)), y_(y0_), mu_(mu) {}

  const Eigen::VectorXd& solution() const { return y_; }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag, IndexStyleEnum& style) override {
    n = static_cast<Index>(y0_.size());
    m = 0;
    nnz_jac_g = 0;
    nnz_h_lag = n * (n + 1) / 2;
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index, Number*, Number*) override {
    for (Index i = 0; i < n; ++i) {  // the constraints are the barrier's: unconstrained for Ipopt
      x_l[i] = -2e19;
      x_u[i] = 2e19;
    }
    return true;
  }
  bool get_starting_point(Index n, bool init_x, Number* x, bool, Number*, Number*, Index, bool, Number*) override {
    if (init_x) {
      for (Index i = 0; i < n; ++i) x[i] = y0_(i);
    }
    return true;
  }
  bool eval_f(Index n, const Number* y, bool, Number& value) override {
    if (!evaluate(n, y, false)) return false;
    value = value_;
    return true;
  }
  bool eval_grad_f(Index n, const Number* y, bool, Number* gradient) override {
    if (!evaluate(n, y, false)) return false;
    for (Index i = 0; i < n; ++i) gradient[i] = gradient_(i);
    return true;
  }
  bool eval_g(Index, const Number*, bool, Index, Number*) override { return true; }
  bool eval_jac_g(Index, const Number*, bool, Index, Index, Index*, Index*, Number*) override { return true; }
  bool eval_h(Index n, const Number* y, bool, Number obj_factor, Index, const Number*, bool, Index, Index* row,
              Index* col, Number* values) override {
    if (values == nullptr) {
      Index k = 0;
      for (Index i = 0; i < n; ++i) {
        for (Index j = 0; j <= i; ++j, ++k) {
          row[k] = i;
          col[k] = j;
        }
      }
      return true;
    }
    if (!evaluate(n, y, true)) return false;
    Index k = 0;
    for (Index i = 0; i < n; ++i) {
      for (Index j = 0; j <= i; ++j, ++k) values[k] = obj_factor * hessian_(i, j);
    }
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* y, const Number*, const Number*, Index,
                         const Number*, const Number*, Number, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    // Keep the returned point only if it is strictly feasible (Ipopt returns its last iterate).
    if (evaluate(n, y, false)) y_ = Eigen::Map<const Eigen::VectorXd>(y, n);
  }

 private:
  bool evaluate(Index n, const Number* y, bool with_hessian) {
    const Eigen::Map<const Eigen::VectorXd> point(y, n);
    if (!point.allFinite()) return false;
    value_ = problem_.c.dot(point);
    gradient_ = problem_.c;
    if (with_hessian) hessian_ = Eigen::MatrixXd::Zero(n, n);
    for (const BlockTerms& block : blocks_) {
      Eigen::MatrixXd G = block.constant;
      for (const auto& [k, F] : block.terms) G += point(k) * F;
      const Eigen::LLT<Eigen::MatrixXd> llt(G);
      if (llt.info() != Eigen::Success) return false;
      const auto d = llt.matrixLLT().diagonal();
      if (!(d.array() > 0).all() || !d.allFinite()) return false;
      value_ -= mu_ * 2.0 * d.array().log().sum();
      std::vector<Eigen::MatrixXd> solved;  // G^-1 F_k
      for (const auto& [k, F] : block.terms) {
        solved.push_back(llt.solve(F));
        gradient_(k) -= mu_ * solved.back().trace();
      }
      if (!with_hessian) continue;
      // Each variable enters a block once (gather), in increasing order: a > b means i > j.
      for (std::size_t a = 0; a < block.terms.size(); ++a) {
        for (std::size_t b = 0; b <= a; ++b) {
          const double h = mu_ * solved[a].cwiseProduct(solved[b].transpose()).sum();
          const Eigen::Index i = block.terms[a].first, j = block.terms[b].first;
          hessian_(i, j) += h;
        }
      }
    }
    return std::isfinite(value_) && gradient_.allFinite();
  }

  const SdpaProblem& problem_;
  const std::vector<BlockTerms>& blocks_;
  Eigen::VectorXd y0_, y_;
  double mu_;
  double value_ = 0;
  Eigen::VectorXd gradient_;
  Eigen::MatrixXd hessian_;
};

std::string status_text(Ipopt::ApplicationReturnStatus status) {
  switch (status) {
    case Ipopt::Solve_Succeeded: return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level: return "Solved_To_Acceptable_Level";
    case Ipopt::Search_Direction_Becomes_Too_Small: return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Maximum_Iterations_Exceeded: return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed: return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation: return "Error_In_Step_Computation";
    case Ipopt::Invalid_Number_Detected: return "Invalid_Number_Detected";
    default: break;
  }
  return "Ipopt status " + std::to_string(static_cast<int>(status));
}

constexpr int kMaxStages = 40;

}  // namespace

BarrierSolution solve_barrier_sdp(const SdpaProblem& problem, const Eigen::VectorXd& y0, double gap_target,
                                  int max_iterations) {
  const std::vector<BlockTerms> blocks = gather(problem);
  double theta = 0;
  for (const Eigen::Index size : problem.block_sizes) theta += static_cast<double>(std::abs(size));
  BarrierSolution solution;
  solution.y = y0;
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = new Ipopt::IpoptApplication();
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("hessian_approximation", "exact");
  app->Options()->SetStringValue("nlp_scaling_method", "none");
  app->Options()->SetNumericValue("tol", 1e-9);
  app->Options()->SetNumericValue("acceptable_tol", 1e-6);
  if (app->Initialize() != Ipopt::Solve_Succeeded) {
    solution.status = "Ipopt failed to initialize";
    return solution;
  }
  double mu = 0.1;
  while (solution.stages < kMaxStages && solution.iterations < max_iterations) {
    Ipopt::SmartPtr<BarrierNlp> nlp = new BarrierNlp(problem, blocks, solution.y, mu);
    app->Options()->SetIntegerValue("max_iter", std::max(1, std::min(200, max_iterations - solution.iterations)));
    const Ipopt::ApplicationReturnStatus status = app->OptimizeTNLP(nlp);
    solution.status = status_text(status);
    const Ipopt::SmartPtr<Ipopt::SolveStatistics> statistics = app->Statistics();
    if (Ipopt::IsValid(statistics)) solution.iterations += statistics->IterationCount();
    ++solution.stages;
    solution.y = nlp->solution();
    const bool centred = status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level ||
                         status == Ipopt::Search_Direction_Becomes_Too_Small;
    if (!centred && status != Ipopt::Maximum_Iterations_Exceeded) break;
    if (!centred) continue;
    solution.gap = mu * theta;
    // Close enough: the optimum is within gap_target, or within 1e-4 of the objective's size.
    if (solution.gap <= std::max(gap_target, 1e-4 * std::abs(problem.c.dot(solution.y)))) break;
    mu *= 0.1;
  }
  return solution;
}

}  // namespace spoofguard::verify::detail
