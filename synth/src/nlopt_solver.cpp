// The NLopt backend of the margin problem (docs/synth.md, "NLopt: the smallest eigenvalue"), a
// formulation independent of the barrier: maximize
//   phi(x) = lambda_min( blockdiag( -M(x), g (K(x) - k_min I), g (k_max I - K(x)) ) ),
// with the free multipliers in their box as NLopt bounds. phi > 0 means the LMI holds inside the
// normalization; at the maximum, -lambda_max(M) is the margin (the K blocks hold K in its box).
// lambda_min is not smooth where eigenvalues cross, so it is replaced by the soft-min
// -1/s log sum_i exp(-s lambda_i) (within log(N)/s below it, smooth, with gradient
// sum_i pi_i v_i^T dB v_i, pi = softmax(-s lambda)); s grows tenfold and g threefold per stage, each
// stage an L-BFGS run (NLopt LD_LBFGS) warm-started from the last. The run stops when the margin at the
// point and an upper bound on the optimal margin, built from the soft-min's weights (a dual point
// of the margin problem, docs/synth.md), agree to the gap of SolverOptions.
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <nlopt.hpp>
#include <ostream>
#include <utility>
#include <vector>

#include "solver_common.hpp"

namespace spoofguard::synth::detail {
namespace {

// The continuation (docs/synth.md, "NLopt: the smallest eigenvalue"). phi's maximum is the margin
// problem's with the K box shrunk by phi / g at both ends (the K blocks must stay >= phi), and the
// soft-min lies within log(N)/s of phi; both grow per stage so that both offsets fall below the gap.
// g grows slower than s (3 against 10) and stops at 1e4, where the shrinkage is below 1e-4 phi,
// because the K blocks' eigenvalues move with g s: faster growth left L-BFGS stalled on the steep
// walls of the box (measured on the instances of tests/synth/solver_agreement_test.cpp).
constexpr double kFirstBoxWeight = 10.0;   // g at the first stage
constexpr double kBoxWeightGrowth = 3.0;
constexpr double kLastBoxWeight = 1e4;
constexpr double kFirstSharpness = 10.0;   // s k_max at the first stage
constexpr double kLastSharpness = 1e10;    // s k_max: log(N)/s below the default absolute_gap k_max
// Stages beyond the last sharpness restart L-BFGS from where it stopped (fresh curvature memory),
// until one brings no progress.
constexpr int kMaxNloptStages = 40;

using EigenSolver = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>;

struct SoftMinObjective {
  const MarginProblem& problem;
  double sharpness = 1;  // s
  double box_weight = kFirstBoxWeight;  // g
  int evaluations = 0;
  double value_scale = 1;  // NLopt sees value_scale * soft-min (see run_stage)

  struct Blocks {
    EigenSolver lmi, lower, upper;  // of -M, g (K - k_min I), g (k_max I - K)
    Eigen::VectorXd w_lmi, w_lower, w_upper;  // exp(-s (lambda - lowest))
    double lowest = 0, total = 0;
    bool ok = false;
  };

  Blocks blocks(const Eigen::VectorXd& x) const {
    const Normalization& nz = problem.normalization();
    const Eigen::MatrixXd K = problem.K(x);
    const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(problem.p(), problem.p());
    Blocks b{EigenSolver(-symmetric(problem.lmi(x))), EigenSolver(box_weight * (K - nz.k_min * I)),
             EigenSolver(box_weight * (nz.k_max * I - K)), {}, {}, {}, 0, 0, false};
    if (b.lmi.info() != Eigen::Success || b.lower.info() != Eigen::Success || b.upper.info() != Eigen::Success) {
      return b;
    }
    b.lowest = std::min({b.lmi.eigenvalues()(0), b.lower.eigenvalues()(0), b.upper.eigenvalues()(0)});
    // Weights exp(-s (lambda - lowest)) <= 1: no overflow.
    auto weights = [&](const Eigen::VectorXd& lambda) {
      return Eigen::VectorXd((-sharpness * (lambda.array() - b.lowest)).exp());
    };
    b.w_lmi = weights(b.lmi.eigenvalues());
    b.w_lower = weights(b.lower.eigenvalues());
    b.w_upper = weights(b.upper.eigenvalues());
    b.total = b.w_lmi.sum() + b.w_lower.sum() + b.w_upper.sum();
    b.ok = true;
    return b;
  }

  // sum_i pi_i v_i v_i^T over one block's eigenpairs.
  static Eigen::MatrixXd weighted(const EigenSolver& e, const Eigen::VectorXd& w, double total) {
    return e.eigenvectors() * (w / total).asDiagonal() * e.eigenvectors().transpose();
  }

  // Returns the soft-min and fills gradient (size()) if non-null.
  double operator()(const Eigen::VectorXd& x, double* gradient) {
    ++evaluations;
    const Blocks b = blocks(x);
    if (!b.ok) return -std::numeric_limits<double>::infinity();
    const double value = b.lowest - std::log(b.total) / sharpness;
    if (gradient != nullptr) {
      const Eigen::VectorXd g =
          -problem.lmi_adjoint(weighted(b.lmi, b.w_lmi, b.total)) +
          box_weight * (problem.k_adjoint(weighted(b.lower, b.w_lower, b.total)) -
                        problem.k_adjoint(weighted(b.upper, b.w_upper, b.total)));
      for (Eigen::Index i = 0; i < g.size(); ++i) gradient[i] = g(i);
    }
    return value;
  }
};

// An upper bound on the optimal margin t* of the margin problem (docs/synth.md, "NLopt: the
// smallest eigenvalue", the stopping rule), from a point x0 with K inside its box and margin t0
// (so t* >= t0) and Y = Y_w / tr Y_w, Y_w the soft-min's weights on the -M block (Y >= 0, tr Y = 1).
// For every x with margin >= t0, lambda_min(-M(x)) <= <Y, -M(x)> = -<Y, M(0)> - a^T x
// (a = lmi_adjoint(Y): M is affine), so t* <= the maximum of that affine function over those x:
//   * K part: -a_K^T x_K = <G, K> with G = -sum_i a_i E_i / |E_i|_F^2 (E_i = dK/dx_i, disjoint 0/1
//     patterns); over k_min I <= K <= k_max I its maximum takes each eigenvalue of G at k_max when
//     positive, at k_min when negative;
//   * multipliers: the better end of each interval;
//   * L part: -a_L^T x_L = -<A_L, L> <= |A_L|_* |L|_2. L is bounded there: -M >= t0 I holds on the
//     blocks (1,1), (1,3), (3,3) of (27), [K - (c1 + t0) I, -P^T; -P, K - t0 I] >= 0, so
//     |P|_2^2 <= (k_max - c1_min - t0)(k_max - t0), and P = K Aa - L^T Ca gives
//     |L|_2 <= (k_max |Aa|_2 + |P|_2) / sigma_min(Ca). At the maximum of the soft-min A_L is its
//     gradient in L, so this term vanishes as the stages converge.
// Returns +inf when a step does not apply (a degenerate Y, Ca without full row rank).
double dual_margin_bound(const MarginProblem& problem, const Eigen::MatrixXd& lmi_weights, double t0) {
  const double infinity = std::numeric_limits<double>::infinity();
  const Eigen::Index p = problem.p(), m = problem.m();
  const Normalization& nz = problem.normalization();
  const double trace = lmi_weights.trace();
  if (!(trace > 1e-12)) return infinity;
  const Eigen::MatrixXd Y = symmetric(lmi_weights) / trace;
  const Eigen::VectorXd a = problem.lmi_adjoint(Y);
  double bound = -(Y.cwiseProduct(symmetric(problem.lmi(Eigen::VectorXd::Zero(problem.size())))).sum());

  const Eigen::Index k_size = p * (p + 1) / 2;
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(p, p);
  for (Eigen::Index i = 0; i < k_size; ++i) {
    const Eigen::MatrixXd E = problem.K(Eigen::VectorXd::Unit(problem.size(), i));
    G -= a(i) / E.squaredNorm() * E;
  }
  const EigenSolver g_eig(symmetric(G), Eigen::EigenvaluesOnly);
  if (g_eig.info() != Eigen::Success) return infinity;
  for (const double lambda : g_eig.eigenvalues()) bound += lambda * (lambda > 0 ? nz.k_max : nz.k_min);

  // c1 = nu + epsilon1 rho + epsilon2 beta of (27) (a free nu is 0 here), least over the box.
  const verify::LmiConstants c = problem.constants(problem.start());
  double c1_min = problem.free().nu ? 0.0 : c.nu;
  auto least = [&](bool free, double value, double coefficient) {
    return free ? std::min(coefficient * nz.multiplier_min, coefficient * nz.multiplier_max) : coefficient * value;
  };
  c1_min += least(problem.free().epsilon1, c.epsilon1, c.rho) + least(problem.free().epsilon2, c.epsilon2, c.beta);
  // The free multipliers' intervals, narrowed by -M >= t0 I: block (1,1) gives c1 <= k_max - t0
  // (so epsilon1 <= (k_max - t0 - the rest of c1) / rho, and the same for epsilon2 with beta), block
  // (2,2), epsilon2 I - K, gives epsilon2 >= k_min + t0.
  auto interval = [&](bool free, double value, double coefficient, double lowest) {
    double lo = nz.multiplier_min, hi = nz.multiplier_max;
    if (coefficient > 0) hi = std::min(hi, (nz.k_max - t0 - (c1_min - least(free, value, coefficient))) / coefficient);
    lo = std::max(lo, lowest);
    return lo <= hi ? std::pair{lo, hi} : std::pair{nz.multiplier_min, nz.multiplier_max};
  };
  const std::pair<double, double> intervals[2] = {
      interval(problem.free().epsilon1, c.epsilon1, c.rho, nz.multiplier_min),
      interval(problem.free().epsilon2, c.epsilon2, c.beta, nz.k_min + t0)};
  const Eigen::Index indices[2] = {problem.epsilon1_index(), problem.epsilon2_index()};
  for (int i = 0; i < 2; ++i) {
    if (indices[i] >= 0) bound += std::max(-a(indices[i]) * intervals[i].first, -a(indices[i]) * intervals[i].second);
  }

  if (m > 0) {
    const Eigen::MatrixXd& Ca = problem.system().Ca;
    const Eigen::JacobiSVD<Eigen::MatrixXd> ca_svd(Ca);
    const double sigma_min = ca_svd.singularValues()(m - 1);
    if (!(sigma_min > 1e-12 * ca_svd.singularValues()(0))) return infinity;
    const double p_norm = std::sqrt(std::max(0.0, nz.k_max - c1_min - t0) * std::max(0.0, nz.k_max - t0));
    const double aa_norm = Eigen::JacobiSVD<Eigen::MatrixXd>(problem.system().Aa).singularValues()(0);
    const double l_norm = (nz.k_max * aa_norm + p_norm) / sigma_min;
    const Eigen::MatrixXd A_L = Eigen::Map<const Eigen::MatrixXd>(a.data() + k_size, p, m).transpose();
    bound += Eigen::JacobiSVD<Eigen::MatrixXd>(A_L).singularValues().sum() * l_norm;
  }
  return std::isfinite(bound) ? bound : infinity;
}

// NLopt works on y = x / k_max (its tolerances and L-BFGS's first step are absolute; the problem is
// homogeneous in k_max), so x = k_max y and d/dy = k_max d/dx.
double nlopt_callback(unsigned n, const double* y, double* gradient, void* data) {
  auto* objective = static_cast<SoftMinObjective*>(data);
  const double scale = objective->problem.normalization().k_max;
  const Eigen::VectorXd x = scale * Eigen::Map<const Eigen::VectorXd>(y, n);
  const double value = objective->value_scale * (*objective)(x, gradient);
  if (gradient != nullptr) {
    for (unsigned i = 0; i < n; ++i) gradient[i] *= scale * objective->value_scale;
  }
  return std::isfinite(value) ? value : -1e300;
}

std::string nlopt_result_text(nlopt::result r) {
  switch (r) {
    case nlopt::SUCCESS: return "NLOPT_SUCCESS";
    case nlopt::STOPVAL_REACHED: return "NLOPT_STOPVAL_REACHED";
    case nlopt::FTOL_REACHED: return "NLOPT_FTOL_REACHED";
    case nlopt::XTOL_REACHED: return "NLOPT_XTOL_REACHED";
    case nlopt::MAXEVAL_REACHED: return "NLOPT_MAXEVAL_REACHED";
    case nlopt::MAXTIME_REACHED: return "NLOPT_MAXTIME_REACHED";
    default: break;
  }
  return "NLopt result " + std::to_string(static_cast<int>(r));
}

struct StageResult {
  std::string solver_status;
  double value = 0;  // the soft-min at the end
};

// One L-BFGS run at the objective's s and g from y (improved in place), to the stage's maximum: the
// relative tolerance is at rounding, because the dual bound is only as good as the stage's
// stationarity (its L term is the gradient). A loose one (the former 1e-3 / s) stopped L-BFGS where
// it crept, 0.4 to 85 % below the optimum, and no later stage recovered it.
StageResult run_stage(SoftMinObjective& objective, std::vector<double>& y, const std::vector<double>& lower,
                      const std::vector<double>& upper, int remaining) {
  StageResult result;
  nlopt::opt opt(nlopt::LD_LBFGS, static_cast<unsigned>(y.size()));
  opt.set_lower_bounds(lower);
  opt.set_upper_bounds(upper);
  opt.set_max_objective(nlopt_callback, &objective);
  opt.set_ftol_rel(1e-15);
  opt.set_xtol_rel(1e-15);
  opt.set_maxeval(remaining);
  std::vector<double> trial = y;
  const unsigned n = static_cast<unsigned>(y.size());
  // NLopt sees the soft-min divided by its size at the start (about 1): the line search of its
  // L-BFGS has absolute thresholds, and on small margins (random_20240611_46 of the solver-agreement
  // test, t = 3.6e-4 k_max) the unscaled stages stalled with the margin 1.1e-4 relative below the
  // bound, short of the default gap of 1e-4.
  objective.value_scale = 1.0;
  const double start_value = std::abs(nlopt_callback(n, y.data(), nullptr, &objective));
  objective.value_scale = 1.0 / std::max(start_value, 1e-6 * objective.problem.normalization().k_max);
  try {
    const nlopt::result r = opt.optimize(trial, result.value);
    result.solver_status = nlopt_result_text(r);  // MAXEVAL_REACHED: the caller sees the budget spent
    y = trial;
  } catch (const nlopt::roundoff_limited&) {
    result.solver_status = "NLOPT_ROUNDOFF_LIMITED";
    y = trial;  // still a usable point (the best so far)
  } catch (const std::exception& e) {
    // NLopt's generic failure (the line search of a very sharp stage gives up): a stall like the
    // one above. The point NLopt returns is its best, kept if it improves the soft-min.
    result.solver_status = std::string("NLopt failed: ") + e.what();
    if (nlopt_callback(n, trial.data(), nullptr, &objective) > nlopt_callback(n, y.data(), nullptr, &objective)) {
      y = trial;
    }
  }
  result.value /= objective.value_scale;
  objective.value_scale = 1.0;
  return result;
}

}  // namespace

MarginSolution solve_with_nlopt(const MarginProblem& problem, const SolverOptions& options) {
  const auto started = std::chrono::steady_clock::now();
  MarginSolution solution;
  solution.solver = Solver::kNlopt;
  const Normalization& nz = problem.normalization();
  const auto n = static_cast<unsigned>(problem.size());

  std::vector<double> lower(n, -HUGE_VAL), upper(n, HUGE_VAL);
  for (const Eigen::Index e : {problem.epsilon1_index(), problem.epsilon2_index()}) {
    if (e >= 0) {
      lower[static_cast<std::size_t>(e)] = nz.multiplier_min / nz.k_max;
      upper[static_cast<std::size_t>(e)] = nz.multiplier_max / nz.k_max;
    }
  }
  const Eigen::VectorXd start = problem.start() / nz.k_max;
  std::vector<double> y(start.data(), start.data() + start.size());
  auto x_of = [&](const std::vector<double>& v) {
    return Eigen::VectorXd(nz.k_max * Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size())));
  };

  SoftMinObjective objective{problem};
  objective.sharpness = kFirstSharpness / nz.k_max;
  const int evaluation_budget = 10 * options.max_iterations;
  double best_bound = std::numeric_limits<double>::infinity();
  double last_value = -std::numeric_limits<double>::infinity();
  solution.status = SolveStatus::kIterationLimit;
  while (solution.stages < kMaxNloptStages) {
    const int remaining = evaluation_budget - objective.evaluations;
    if (remaining <= 0) break;
    const bool restart = objective.sharpness * nz.k_max >= kLastSharpness * 0.999 && solution.stages > 0;
    const StageResult stage = run_stage(objective, y, lower, upper, remaining);
    ++solution.stages;
    solution.solver_status = stage.solver_status;
    const Eigen::VectorXd x = x_of(y);
    const double margin = lmi_margin(problem, x);
    const SoftMinObjective::Blocks b = objective.blocks(x);
    // K inside its box: a point of the margin problem, so t* >= margin.
    const bool inside = b.ok && b.lower.eigenvalues()(0) >= 0 && b.upper.eigenvalues()(0) >= 0;
    if (inside) {
      best_bound = std::min(best_bound, dual_margin_bound(problem, SoftMinObjective::weighted(b.lmi, b.w_lmi, b.total), margin));
    }
    if (options.log != nullptr) {
      *options.log << "spoofguard-synth: nlopt stage " << solution.stages << ": s = " << objective.sharpness
                   << ", g = " << objective.box_weight << ", soft-min = " << stage.value << ", t = " << margin
                   << ", optimum <= " << best_bound << " (" << stage.solver_status << ", " << objective.evaluations
                   << " evaluations)\n";
    }
    // Converged: the point's margin is within the gap of the bound (the rule of the Ipopt route,
    // with a bound in place of its central-path estimate), or the bound is negative: then (27) is
    // infeasible within the normalization, which is all that answer needs.
    const double gap = std::max(options.relative_gap * std::abs(margin), options.absolute_gap * nz.k_max);
    if (inside && (best_bound - margin <= gap || best_bound < 0)) {
      solution.status = SolveStatus::kConverged;
      break;
    }
    if (restart && !(stage.value > last_value)) break;  // a restart that gained nothing: stalled
    last_value = stage.value;
    if (!restart && objective.sharpness * nz.k_max < kLastSharpness * 0.999) {
      objective.sharpness *= 10.0;
      objective.box_weight = std::min(kLastBoxWeight, objective.box_weight * kBoxWeightGrowth);
    }
  }
  solution.x = x_of(y);
  solution.iterations = objective.evaluations;
  solution.margin = lmi_margin(problem, solution.x);
  solution.margin_upper_estimate = best_bound >= solution.margin ? best_bound : std::numeric_limits<double>::quiet_NaN();
  solution.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return solution;
}

}  // namespace spoofguard::synth::detail
