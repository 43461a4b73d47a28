// solve_margin: option checks and dispatch to the Ipopt or the NLopt backend.
#include "spoofguard/synth/margin_solver.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "solver_common.hpp"

namespace spoofguard::synth {

std::string to_string(Solver solver) { return solver == Solver::kIpopt ? "ipopt" : "nlopt"; }

std::string to_string(SolveStatus status) {
  switch (status) {
    case SolveStatus::kConverged: return "converged";
    case SolveStatus::kIterationLimit: return "iteration_limit";
    case SolveStatus::kNumericalTrouble: break;
  }
  return "numerical_trouble";
}

double lmi_margin(const MarginProblem& problem, const Eigen::VectorXd& x) {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(detail::symmetric(problem.lmi(x)),
                                                           Eigen::EigenvaluesOnly);
  if (eig.info() != Eigen::Success) return std::numeric_limits<double>::quiet_NaN();
  return -eig.eigenvalues()(eig.eigenvalues().size() - 1);
}


MarginSolution solve_margin(const MarginProblem& problem, Solver solver, const SolverOptions& options) {
  if (!(options.relative_gap > 0 && options.relative_gap < 1 && options.absolute_gap > 0 &&
        std::isfinite(options.absolute_gap) && options.max_iterations > 0)) {
    throw std::invalid_argument(
        "solve_margin: expected 0 < relative_gap < 1, absolute_gap > 0 and max_iterations > 0");
  }
  return solver == Solver::kIpopt ? detail::solve_with_ipopt(problem, options)
                                  : detail::solve_with_nlopt(problem, options);
}

}  // namespace spoofguard::synth
