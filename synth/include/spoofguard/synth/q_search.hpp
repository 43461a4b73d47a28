#pragma once
// The choice of Q (docs/synth.md, "Q"): Q enters only Xi = 2 (Phi_a Phi_a^T + Q)^-1 of (24), hence
// the attack-error contraction of (26), rho_theta = spectral radius of I - Phi_a^T Xi Phi_a, and the
// factor (sigma^2 + q_max)^2 / (4 q_min) of alpha_min in (32) (sigma = ||Phi_a||_2). K, L, nu do not
// depend on it. synth searches a diagonal positive Q that meets rho_theta <= target and minimizes
// that factor.
#include <Eigen/Dense>
#include <string>

#include "spoofguard/models/model.hpp"

namespace spoofguard::synth {

/// rho(I - Phi_a^T Xi Phi_a), Xi = 2 (Phi_a Phi_a^T + Q)^-1 (26). Throws common::NumericalError when
/// Phi_a Phi_a^T + Q is not positive definite.
double attack_contraction(const models::AugmentedSystem& system, const Eigen::MatrixXd& Q);
/// (sigma_max(Phi_a)^2 + lambda_max(Q))^2 / (4 lambda_min(Q)): the part of alpha_min (32) Q sets.
double alpha_factor(const models::AugmentedSystem& system, const Eigen::MatrixXd& Q);

struct QSearch {
  Eigen::MatrixXd Q;          ///< p x p, diagonal, positive
  double contraction = 0;     ///< rho(I - Phi_a^T Xi Phi_a) with this Q
  double alpha_factor = 0;    ///< (sigma^2 + q_max)^2 / (4 q_min)
  double target = 0;          ///< the model's attack_contraction
  bool target_met = false;
  /// sigma_max(Phi_a)^2 I is the unconstrained minimizer of alpha_factor over diagonal Q (for any
  /// such Q the factor is >= (sigma^2 + q_max)^2 / (4 q_max) >= sigma^2, with equality there): when
  /// it meets the target it is the answer and no search runs.
  bool unconstrained_optimum = false;
  int evaluations = 0;        ///< NLopt objective evaluations (0 when no search ran)
  std::string method;         ///< "sigma_max^2 I (unconstrained optimum)" or the NLopt algorithm
};

/// Searches log diag(Q) with NLopt (LN_COBYLA, the constraint rho_theta <= target, from
/// sigma_max^2 I, then from the point that minimizes rho_theta alone when that start fails).
/// target in [0, 1) (the model file's attack_contraction, checked when read); common::InternalError
/// for a target outside it.
QSearch search_q(const models::AugmentedSystem& system, double target);

}  // namespace spoofguard::synth
