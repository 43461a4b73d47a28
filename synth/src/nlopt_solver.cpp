// The NLopt backend of the margin problem (docs/synth.md, "NLopt: the smallest eigenvalue"), a
// formulation independent of the barrier: maximize
//   phi(x) = lambda_min( blockdiag( -M(x), g (K(x) - k_min I), g (k_max I - K(x)) ) ),  g = 10,
// with the free multipliers in their box as NLopt bounds. phi > 0 means the LMI holds inside the
// normalization; at the maximum, -lambda_max(M) is the margin (the K blocks only hold K in its box,
// g making them cost little margin). lambda_min is not smooth where eigenvalues cross, so it is
// replaced by the soft-min -1/s log sum_i exp(-s lambda_i) (within log(N)/s below it, smooth, with
// gradient sum_i pi_i v_i^T dB v_i, pi = softmax(-s lambda)), and s grows tenfold per stage, each
// stage an L-BFGS run (NLopt LD_LBFGS) warm-started from the last.
#include <Eigen/Eigenvalues>
#include <chrono>
#include <cmath>
#include <limits>
#include <nlopt.hpp>
#include <ostream>
#include <vector>

#include "solver_common.hpp"

namespace spoofguard::synth::detail {
namespace {

constexpr double kBoxWeight = 10.0;  // g

struct SoftMinObjective {
  const MarginProblem& problem;
  double sharpness = 1;  // s
  int evaluations = 0;

  // Returns the soft-min and fills gradient (size()) if non-null.
  double operator()(const Eigen::VectorXd& x, double* gradient) {
    ++evaluations;
    const Normalization& nz = problem.normalization();
    const Eigen::Index p = problem.p();
    const Eigen::MatrixXd K = problem.K(x);
    const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(p, p);
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> e1(-symmetric(problem.lmi(x)));
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> e2(kBoxWeight * (K - nz.k_min * I));
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> e3(kBoxWeight * (nz.k_max * I - K));
    if (e1.info() != Eigen::Success || e2.info() != Eigen::Success || e3.info() != Eigen::Success) {
      return -std::numeric_limits<double>::infinity();
    }
    const double lowest = std::min({e1.eigenvalues()(0), e2.eigenvalues()(0), e3.eigenvalues()(0)});
    // Weights exp(-s (lambda - lowest)) <= 1: no overflow.
    auto weights = [&](const Eigen::VectorXd& lambda) {
      return Eigen::VectorXd((-sharpness * (lambda.array() - lowest)).exp());
    };
    const Eigen::VectorXd w1 = weights(e1.eigenvalues()), w2 = weights(e2.eigenvalues()),
                          w3 = weights(e3.eigenvalues());
    const double total = w1.sum() + w2.sum() + w3.sum();
    const double value = lowest - std::log(total) / sharpness;
    if (gradient != nullptr) {
      auto z = [&](const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>& e, const Eigen::VectorXd& w) {
        return Eigen::MatrixXd(e.eigenvectors() * (w / total).asDiagonal() * e.eigenvectors().transpose());
      };
      const Eigen::VectorXd g = -problem.lmi_adjoint(z(e1, w1)) +
                                kBoxWeight * (problem.k_adjoint(z(e2, w2)) - problem.k_adjoint(z(e3, w3)));
      for (Eigen::Index i = 0; i < g.size(); ++i) gradient[i] = g(i);
    }
    return value;
  }
};

// NLopt works on y = x / k_max (its tolerances and L-BFGS's first step are absolute; the problem is
// homogeneous in k_max), so x = k_max y and d/dy = k_max d/dx.
double nlopt_callback(unsigned n, const double* y, double* gradient, void* data) {
  auto* objective = static_cast<SoftMinObjective*>(data);
  const double scale = objective->problem.normalization().k_max;
  const Eigen::VectorXd x = scale * Eigen::Map<const Eigen::VectorXd>(y, n);
  const double value = (*objective)(x, gradient);
  if (gradient != nullptr) {
    for (unsigned i = 0; i < n; ++i) gradient[i] *= scale;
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

}  // namespace

MarginSolution solve_with_nlopt(const MarginProblem& problem, const SolverOptions& options) {
  const auto started = std::chrono::steady_clock::now();
  MarginSolution solution;
  solution.solver = Solver::kNlopt;
  solution.margin_upper_estimate = std::numeric_limits<double>::quiet_NaN();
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
  std::vector<double> x(start.data(), start.data() + start.size());

  SoftMinObjective objective{problem};
  const int evaluation_budget = 10 * options.max_iterations;
  const double sharpness_final = 1e6 / nz.k_max;
  solution.status = SolveStatus::kConverged;
  for (double sharpness = 10.0 / nz.k_max; sharpness <= sharpness_final * 1.0001; sharpness *= 10.0) {
    objective.sharpness = sharpness;
    nlopt::opt opt(nlopt::LD_LBFGS, n);
    opt.set_lower_bounds(lower);
    opt.set_upper_bounds(upper);
    opt.set_max_objective(nlopt_callback, &objective);
    opt.set_ftol_abs(1e-3 / sharpness);  // well below the soft-min's own offset log(N)/s (objective in x units)
    opt.set_xtol_rel(1e-12);
    const int remaining = evaluation_budget - objective.evaluations;
    if (remaining <= 0) {
      solution.status = SolveStatus::kIterationLimit;
      break;
    }
    opt.set_maxeval(remaining);
    double value = 0;
    std::vector<double> trial = x;
    try {
      const nlopt::result r = opt.optimize(trial, value);
      solution.solver_status = nlopt_result_text(r);
      if (r == nlopt::MAXEVAL_REACHED) solution.status = SolveStatus::kIterationLimit;
      x = trial;
    } catch (const nlopt::roundoff_limited&) {
      solution.solver_status = "NLOPT_ROUNDOFF_LIMITED";
      x = trial;  // still a usable point (the best so far)
    } catch (const std::exception& e) {
      solution.solver_status = std::string("NLopt failed: ") + e.what();
      solution.status = SolveStatus::kNumericalTrouble;
    }
    ++solution.stages;
    if (options.log != nullptr) {
      *options.log << "spoofguard-synth: nlopt stage " << solution.stages << ": s = " << sharpness
                   << ", soft-min = " << value << " (" << solution.solver_status << ", "
                   << objective.evaluations << " evaluations)\n";
    }
    if (solution.status != SolveStatus::kConverged) break;
  }
  solution.x = nz.k_max * Eigen::Map<const Eigen::VectorXd>(x.data(), static_cast<Eigen::Index>(x.size()));
  solution.iterations = objective.evaluations;
  solution.margin = lmi_margin(problem, solution.x);
  solution.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return solution;
}

}  // namespace spoofguard::synth::detail
