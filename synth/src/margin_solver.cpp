// solve_margin: option checks and dispatch to the Ipopt or the NLopt backend.
#include "spoofguard/synth/margin_solver.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <string>

#include "spoofguard/common/error.hpp"
#include "spoofguard/common/number_text.hpp"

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


void SolverOptions::validate() const {
  if (!(relative_gap > 0 && relative_gap < 1)) {
    throw common::InvalidOption("SolverOptions::relative_gap", "expected 0 < relative_gap < 1, got " + common::text::exact(relative_gap));
  }
  if (!(absolute_gap > 0 && std::isfinite(absolute_gap))) {
    throw common::InvalidOption("SolverOptions::absolute_gap", "expected a finite absolute_gap > 0, got " + common::text::exact(absolute_gap));
  }
  if (max_iterations < 1) {
    throw common::InvalidOption("SolverOptions::max_iterations", "expected max_iterations >= 1, got " + std::to_string(max_iterations));
  }
}

MarginSolution solve_margin(const MarginProblem& problem, Solver solver, const SolverOptions& options) {
  options.validate();
  return solver == Solver::kIpopt ? detail::solve_with_ipopt(problem, options)
                                  : detail::solve_with_nlopt(problem, options);
}

}  // namespace spoofguard::synth
