#pragma once
// A small SDP in SDPA form (sdpa_writer.hpp) solved on its log-det barrier by Newton's method
// (private to verify). Used by check `realizable` to search the Lyapunov matrix and multipliers of
// Theorem R for fixed gains; nothing it returns is trusted: the point is certified afterwards with
// certify_negative_definite.
#include <Eigen/Dense>
#include <limits>
#include <string>

#include "spoofguard/verify/sdpa_writer.hpp"

namespace spoofguard::verify::detail {

struct BarrierOptions {
  /// Optimization (objective_target infinite): stop once a centred stage's bound on c^T y - optimum
  /// (BarrierSolution::gap) is at most max(gap_target, 1e-4 |c^T y|). "Centred" here and below
  /// includes a stage that stalled near the central path (barrier_sdp.cpp, kNearCentral).
  double gap_target = 1e-9;
  int max_iterations = 600;  ///< Newton steps summed over the stages
  /// Feasibility only, when finite: stop as soon as the solver evaluates a point inside the domain
  /// (every block positive definite) with c^T y <= objective_target (`target_reached`), or once a
  /// centred stage puts the optimum above it, c^T y - gap > objective_target (`target_unreachable`).
  /// Nothing else ends such a solve early (no gap_target), so a solve that ends with neither flag
  /// set ran out of its budget, stalled or failed (`status` says which): it decided nothing.
  double objective_target = -std::numeric_limits<double>::infinity();
};

struct BarrierSolution {
  /// The last point accepted: strictly feasible (the target's, when reached), except when the start
  /// y0 itself is outside the domain (status "start outside the domain"): then y0, unchanged.
  Eigen::VectorXd y;
  /// How the solve ended, in words: "centred" (the last stage, and the rule of BarrierOptions stopped
  /// it), "target reached", "iteration limit", "stage limit", "stalled (g^T H^-1 g = ...)" (no step
  /// along the Newton direction decreases phi), "start outside the domain", "derivatives not
  /// finite", "Hessian not positive definite", "Newton decrement negative".
  std::string status;
  int iterations = 0;         ///< Newton steps summed over the stages
  int stages = 0;             ///< barrier weights used
  /// At the last centred stage (0 before one): c^T y - optimum <= gap there in exact arithmetic, the
  /// bound of a point near the central path, mu (theta + (lambda + sqrt(theta)) lambda / (1 - lambda))
  /// with lambda the Newton decrement (barrier_sdp.cpp says why).
  double gap = 0;
  bool target_reached = false;      ///< BarrierOptions::objective_target: y reaches it
  bool target_unreachable = false;  ///< BarrierOptions::objective_target: the optimum is above it
};

/// Minimizes c^T y over sum_i y_i F_i - F_0 > 0 from y0 (which should be strictly feasible), by the
/// barrier phi_mu(y) = c^T y - mu sum_b log det G_b(y) for mu = 0.1, 0.01, ... until the rule of
/// BarrierOptions stops it (theta = the summed block sizes; on the central path the optimum is
/// within mu theta), the budget of Newton steps or stages is spent, or a stage stalls or fails.
BarrierSolution solve_barrier_sdp(const SdpaProblem& problem, const Eigen::VectorXd& y0,
                                  const BarrierOptions& options = {});

}  // namespace spoofguard::verify::detail
