#include "spoofguard/verify/alpha_check.hpp"

#include "spoofguard/common/number_text.hpp"

#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

#include "spoofguard/common/error.hpp"

namespace spoofguard::verify {
namespace {

double spectral_radius(const Eigen::MatrixXd& m) {
  if (m.size() == 0) return 0.0;
  return Eigen::EigenSolver<Eigen::MatrixXd>(m, false).eigenvalues().cwiseAbs().maxCoeff();
}

using common::text::number;

}  // namespace

// (32) with the rigorous mu = ||G||_2 + c (docs/math.md 8.1), and the paper's mu = ||G + c I||_2 beside it.
AlphaCheck check_alpha(const models::AugmentedSystem& system, const Eigen::MatrixXd& K,
                       const Eigen::MatrixXd& L, const Eigen::MatrixXd& Q, double nu,
                       double lipschitz_c) {
  const Eigen::FullPivLU<Eigen::MatrixXd> k_lu(K);
  if (!k_lu.isInvertible()) throw common::NumericalError("alpha check: K is singular");
  // Xi = 2 (Phi_a Phi_a^T + Q)^-1 (24), attack gain Phi_a^T Xi.
  const Eigen::MatrixXd S_inner = system.Phi_a * system.Phi_a.transpose() + Q;
  const Eigen::LDLT<Eigen::MatrixXd> s_ldlt(0.5 * (S_inner + S_inner.transpose()));
  if (s_ldlt.info() != Eigen::Success || !s_ldlt.isPositive()) {
    throw common::NumericalError("alpha check: Phi_a Phi_a^T + Q is not positive definite");
  }
  const Eigen::MatrixXd attack_gain = (2.0 * s_ldlt.solve(system.Phi_a)).transpose();
  return check_alpha(system, K, Q, k_lu.solve(L.transpose()), attack_gain, nu, lipschitz_c);
}

AlphaCheck check_alpha(const models::AugmentedSystem& system, const Eigen::MatrixXd& K,
                       const Eigen::MatrixXd& Q, const Eigen::MatrixXd& correction_gain,
                       const Eigen::MatrixXd& attack_gain, double nu, double lipschitz_c) {
  AlphaCheck r;
  const Eigen::Index p = system.Aa.rows();
  r.nu = nu;
  r.lipschitz_c = lipschitz_c;

  const Eigen::JacobiSVD<Eigen::MatrixXd> phi_svd(system.Phi_a);
  r.sigma_max_phi_a = phi_svd.singularValues().size() ? phi_svd.singularValues()(0) : 0.0;
  r.sigma_min_phi_a = phi_svd.singularValues().size() ? phi_svd.singularValues().tail(1)(0) : 0.0;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> q_eig(0.5 * (Q + Q.transpose()), Eigen::EigenvaluesOnly);
  r.q_min = q_eig.eigenvalues().minCoeff();
  r.q_max = q_eig.eigenvalues().maxCoeff();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> k_eig(0.5 * (K + K.transpose()), Eigen::EigenvaluesOnly);
  r.k_min = k_eig.eigenvalues().minCoeff();
  r.k_max = k_eig.eigenvalues().maxCoeff();

  const Eigen::MatrixXd G = system.Aa - correction_gain * system.Ca;  // (23)
  if (!G.allFinite()) throw common::NumericalError("alpha check: G = Aa - K^-1 L^T Ca is not finite");
  r.norm_G = Eigen::JacobiSVD<Eigen::MatrixXd>(G).singularValues()(0);
  r.mu = r.norm_G + lipschitz_c;
  r.mu_paper = Eigen::JacobiSVD<Eigen::MatrixXd>(G + lipschitz_c * Eigen::MatrixXd::Identity(p, p))
                   .singularValues()(0);
  r.rho_G = spectral_radius(G);

  // (26): theta~_{k+1} = (I - Phi_a^T Xi Phi_a) theta~_k.
  const Eigen::Index q = system.Phi_a.cols();
  r.rho_theta = spectral_radius(Eigen::MatrixXd::Identity(q, q) - attack_gain * system.Phi_a);

  const double bracket_factor = std::pow(r.sigma_max_phi_a * r.sigma_max_phi_a + r.q_max, 2) / (4.0 * r.q_min);
  if (nu > 0 && r.q_min > 0) {
    r.alpha_min = bracket_factor * (r.k_max + r.k_max * r.k_max * r.mu * r.mu / nu);
    r.alpha_min_paper = bracket_factor * (r.k_max + r.k_max * r.k_max * r.mu_paper * r.mu_paper / nu);
  } else {
    r.alpha_min = r.alpha_min_paper = std::numeric_limits<double>::infinity();
  }

  std::vector<std::string> problems;
  if (!(nu > 0)) problems.push_back("nu = " + number(nu) + " <= 0: (32) divides by nu");
  if (!(r.q_min > 0)) problems.push_back("Q is not positive definite");
  if (!(r.sigma_min_phi_a > 1e-12 * std::max(1.0, r.sigma_max_phi_a))) {
    problems.push_back("Phi_a has no full column rank: an attack direction never reaches the measurement");
  }
  if (!(r.rho_G < 1.0)) {
    problems.push_back("rho(G) = " + number(r.rho_G) + " >= 1: the state error of (25) does not contract");
  }
  if (!(r.rho_theta < 1.0)) {
    problems.push_back("rho(I - Phi_a^T Xi Phi_a) = " + number(r.rho_theta) +
                       " >= 1: the attack error of (26) does not contract");
  }
  if (!std::isfinite(r.alpha_min)) problems.push_back("alpha_min is not finite");
  if (problems.empty()) {
    r.verdict = Verdict::kPass;
    r.reason = "any alpha > " + number(r.alpha_min) + " completes the Lyapunov function (28); G and (26) contract";
  } else {
    r.verdict = Verdict::kFail;
    for (std::size_t i = 0; i < problems.size(); ++i) r.reason += (i ? "; " : "") + problems[i];
  }
  return r;
}

}  // namespace spoofguard::verify
