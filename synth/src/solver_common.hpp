#pragma once
// Shared by the two solver backends (margin_solver.cpp dispatches to them).
#include <Eigen/Dense>

#include "spoofguard/synth/margin_problem.hpp"
#include "spoofguard/synth/margin_solver.hpp"

namespace spoofguard::synth::detail {

/// Symmetric part (assemble_lmi27 is exactly symmetric for symmetric K; this guards the solvers).
inline Eigen::MatrixXd symmetric(const Eigen::MatrixXd& X) { return 0.5 * (X + X.transpose()); }

/// The barrier parameter theta: the summed sizes of the blocks (3p + p + p, and two per free
/// multiplier). On the central path, optimum - t <= mu theta k_max.
inline double barrier_parameter(const MarginProblem& problem) {
  const int multipliers = (problem.epsilon1_index() >= 0 ? 1 : 0) + (problem.epsilon2_index() >= 0 ? 1 : 0);
  return static_cast<double>(5 * problem.p() + 2 * multipliers);
}

MarginSolution solve_with_ipopt(const MarginProblem& problem, const SolverOptions& options);
MarginSolution solve_with_nlopt(const MarginProblem& problem, const SolverOptions& options);

}  // namespace spoofguard::synth::detail
