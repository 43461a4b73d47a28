#pragma once
// The two solvers of the margin problem (docs/synth.md, "Solvers"). Neither certifies anything:
// synth certifies the point found with verify's rounding-proof check of (27).
//   Ipopt: the log-det barrier of the problem, minimized by Ipopt with exact first and second
//          derivatives for a decreasing sequence of barrier weights (a path-following barrier
//          method with Ipopt's Newton steps), warm-started from stage to stage.
//   NLopt: an independent route: the smallest eigenvalue of blockdiag(-M(x), g (K - k_min I),
//          g (k_max I - K)), smoothed by a soft-min whose sharpness (and g) increases, maximized
//          with NLopt's L-BFGS (LD_LBFGS) from stage to stage until the margin and a bound on the
//          optimum from the soft-min's weights agree to the gap.
#include <Eigen/Dense>
#include <iosfwd>
#include <string>

#include "spoofguard/synth/margin_problem.hpp"

namespace spoofguard::synth {

enum class Solver { kIpopt, kNlopt };
std::string to_string(Solver solver);

struct SolverOptions {
  /// Ipopt's own output (print_level 5) and one line per stage go to `log` when set.
  std::ostream* log = nullptr;
  /// Stop when the estimated distance to the optimal margin is below
  /// max(relative_gap |t|, absolute_gap k_max).
  double relative_gap = 1e-4;
  double absolute_gap = 1e-10;
  int max_iterations = 3000;  ///< summed over the stages (Ipopt iterations / NLopt evaluations x 1/10)
  /// 0 < relative_gap < 1, finite absolute_gap > 0, max_iterations >= 1; otherwise throws
  /// common::InvalidOption naming the field ("SolverOptions::relative_gap").
  void validate() const;
};

enum class SolveStatus {
  kConverged,        ///< the stopping rule was met
  kIterationLimit,   ///< the budget ran out first (the point is still the best one found)
  kNumericalTrouble, ///< the solver stopped on an error; the point is the last good one
};
std::string to_string(SolveStatus status);

struct MarginSolution {
  Solver solver = Solver::kIpopt;
  SolveStatus status = SolveStatus::kConverged;
  std::string solver_status;  ///< the last status of Ipopt / NLopt, in their words
  /// The point found. Ipopt: strictly inside the normalization box; NLopt: the multipliers inside
  /// their box, K only approximately inside its own (the K box is part of the objective there).
  Eigen::VectorXd x;
  double margin = 0;          ///< -lambda_max(M(x)), computed in double (not certified)
  /// An estimate of the optimal margin from above: Ipopt: t + mu * theta (theta: the barrier's
  /// parameter, the summed sizes of the blocks), valid on the central path; NLopt: a proven bound
  /// from the soft-min's weights (docs/synth.md, "NLopt: the smallest eigenvalue"). NaN when none.
  double margin_upper_estimate = 0;
  int iterations = 0;         ///< Ipopt iterations, or NLopt objective evaluations
  int stages = 0;             ///< barrier weights / soft-min sharpnesses used
  double seconds = 0;         ///< wall time of the solve
};

/// Solves the margin problem. Never throws for numerical trouble (status says it); validates the
/// options first (SolverOptions::validate).
MarginSolution solve_margin(const MarginProblem& problem, Solver solver, const SolverOptions& options = {});

/// -lambda_max(M(x)) in double.
double lmi_margin(const MarginProblem& problem, const Eigen::VectorXd& x);

}  // namespace spoofguard::synth
