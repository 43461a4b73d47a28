#pragma once
// A small SDP in SDPA form (sdpa_writer.hpp) solved on its log-det barrier with Ipopt (private to
// verify: Ipopt's types never leave barrier_sdp.cpp). Used by check `realizable` to search the
// Lyapunov matrix and multipliers of Theorem R for fixed gains; nothing it returns is trusted:
// the point is certified afterwards with certify_negative_definite.
#include <Eigen/Dense>
#include <string>

#include "spoofguard/verify/sdpa_writer.hpp"

namespace spoofguard::verify::detail {

struct BarrierSolution {
  Eigen::VectorXd y;          ///< the last strictly feasible point
  std::string status;         ///< Ipopt's last status in its words
  int iterations = 0;         ///< Ipopt iterations summed over the stages
  int stages = 0;             ///< barrier weights used
  double gap = 0;             ///< mu theta at the last centred stage: c^T y - optimum <= gap on the central path
};

/// Minimizes c^T y over sum_i y_i F_i - F_0 > 0 from the strictly feasible y0, by the barrier
/// phi_mu(y) = c^T y - mu sum_b log det G_b(y) for mu = 0.1, 0.01, ... until
/// mu theta <= max(gap_target, 1e-4 |c^T y|) (theta = the summed block sizes; on the central path
/// the optimum is within mu theta) or the budget of Ipopt iterations is spent.
BarrierSolution solve_barrier_sdp(const SdpaProblem& problem, const Eigen::VectorXd& y0, double gap_target,
                                  int max_iterations = 600);

}  // namespace spoofguard::verify::detail
