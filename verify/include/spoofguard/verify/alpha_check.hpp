#pragma once
// Check 5 of spoofguard-verify: the alpha condition (32) and the contractions of G (23) and of the
// attack error (26) (docs/math.md 8).
#include <Eigen/Dense>
#include <string>

#include "spoofguard/models/model.hpp"
#include "spoofguard/verify/verdict.hpp"

namespace spoofguard::verify {

struct AlphaCheck {
  Verdict verdict = Verdict::kFail;  ///< pass: alpha_min finite, rho_G < 1 and rho_theta < 1
  std::string reason;
  double sigma_max_phi_a = 0;  ///< largest singular value of Phi_a (the paper's "Phi")
  double sigma_min_phi_a = 0;  ///< smallest: 0 means some attack direction is invisible to (26)
  double q_min = 0, q_max = 0; ///< extreme eigenvalues of Q
  double k_min = 0, k_max = 0; ///< extreme eigenvalues of K
  double lipschitz_c = 0;      ///< c with |Delta f| <= c |z~| (30), from the Assumption-3 search
  double nu = 0;               ///< the multiplier nu of (27) in use
  double norm_G = 0;           ///< ||G||_2, G = Aa - K^-1 L^T Ca (23)
  double mu = 0;               ///< ||G||_2 + c: the rigorous mu (docs/math.md 8.1)
  double mu_paper = 0;         ///< ||G + c I||_2 as printed (not an upper bound in general)
  double alpha_min = 0;        ///< (32) with mu: (sigma^2 + q_max)^2 / (4 q_min) (k_max + k_max^2 mu^2 / nu)
  double alpha_min_paper = 0;  ///< same with mu_paper
  double rho_G = 0;            ///< spectral radius of G
  double rho_theta = 0;        ///< spectral radius of I - Phi_a^T Xi Phi_a (26)
};

/// K, L, Q: candidate gains (K, Q symmetric positive definite: the structure check passed);
/// G = Aa - K^-1 L^T Ca (23) and Phi_a^T Xi (24) are derived from them in double.
AlphaCheck check_alpha(const models::AugmentedSystem& system, const Eigen::MatrixXd& K,
                       const Eigen::MatrixXd& L, const Eigen::MatrixXd& Q, double nu,
                       double lipschitz_c);
/// The same with the correction gain M = K^-1 L^T (p x m) and the attack gain Phi_a^T Xi (q x p)
/// as the runtime holds them (e.g. rounded to float): G = Aa - M Ca, (26) with I - attack_gain Phi_a.
AlphaCheck check_alpha(const models::AugmentedSystem& system, const Eigen::MatrixXd& K,
                       const Eigen::MatrixXd& Q, const Eigen::MatrixXd& correction_gain,
                       const Eigen::MatrixXd& attack_gain, double nu, double lipschitz_c);

}  // namespace spoofguard::verify
