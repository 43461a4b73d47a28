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
  /// Stop once the central-path gap mu theta is at most max(gap_target, 1e-4 |c^T y|).
  double gap_target = 1e-9;
  int max_iterations = 600;  ///< Newton steps summed over the stages
  /// Feasibility only, when finite: stop as soon as the solver evaluates a point inside the domain
  /// (every block positive definite) with c^T y <= objective_target (`target_reached`), or once a
  /// centred stage puts the optimum above it, c^T y - mu theta > objective_target (the central
  /// path's bound; `target_unreachable`).
  double objective_target = -std::numeric_limits<double>::infinity();
};

struct BarrierSolution {
  Eigen::VectorXd y;          ///< the last strictly feasible point (the target's, when reached)
  std::string status;         ///< how the last stage ended: "centred", "target reached", ...
  int iterations = 0;         ///< Newton steps summed over the stages
  int stages = 0;             ///< barrier weights used
  double gap = 0;             ///< mu theta at the last centred stage: c^T y - optimum <= gap on the central path
  bool target_reached = false;      ///< BarrierOptions::objective_target: y reaches it
  bool target_unreachable = false;  ///< BarrierOptions::objective_target: the optimum is above it
};

/// Minimizes c^T y over sum_i y_i F_i - F_0 > 0 from the strictly feasible y0, by the barrier
/// phi_mu(y) = c^T y - mu sum_b log det G_b(y) for mu = 0.1, 0.01, ... until the rule of
/// BarrierOptions stops it (theta = the summed block sizes; on the central path the optimum is
/// within mu theta) or the budget of Newton steps is spent.
BarrierSolution solve_barrier_sdp(const SdpaProblem& problem, const Eigen::VectorXd& y0,
                                  const BarrierOptions& options = {});

}  // namespace spoofguard::verify::detail
