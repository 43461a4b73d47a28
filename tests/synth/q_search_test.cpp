// The Q search against closed forms (docs/synth.md, "Q"): for Q = q I the attack error (26) of a
// channel with singular value s contracts by |q - s^2| / (q + s^2), and the alpha factor of (32) is
// (sigma_max^2 + q)^2 / (4 q), smallest at q = sigma_max^2.
#include <gtest/gtest.h>

#include <cmath>

#include "spoofguard/common/error.hpp"
#include "spoofguard/models/model.hpp"
#include "spoofguard/synth/q_search.hpp"

namespace {

using spoofguard::models::AugmentedSystem;
using spoofguard::synth::alpha_factor;
using spoofguard::synth::attack_contraction;
using spoofguard::synth::search_q;

// p = 4 states, Phi_a with the given singular values along coordinate axes 2, 3.
AugmentedSystem system_with(double s1, double s2) {
  AugmentedSystem s;
  s.Aa = Eigen::MatrixXd::Identity(4, 4);
  s.Ca = Eigen::MatrixXd::Zero(2, 4);
  s.Ca(0, 2) = s.Ca(1, 3) = 1;
  s.Phi_a = Eigen::MatrixXd::Zero(4, 2);
  s.Phi_a(2, 0) = s1;
  s.Phi_a(3, 1) = s2;
  // A rotation of the attack coordinates keeps the singular values and makes Phi_a non-diagonal.
  const double c = std::cos(0.3), n = std::sin(0.3);
  Eigen::Matrix2d R;
  R << c, -n, n, c;
  s.Phi_a = s.Phi_a * R;
  s.A_ft = Eigen::MatrixXd::Identity(2, 2);
  return s;
}

double uniform_contraction(double q, double s1, double s2) {
  return std::max(std::abs(q - s1 * s1) / (q + s1 * s1), std::abs(q - s2 * s2) / (q + s2 * s2));
}

TEST(AttackContraction, MatchesTheClosedFormForUniformQ) {
  const AugmentedSystem s = system_with(0.5, 0.2);
  for (const double q : {0.01, 0.04, 0.1, 0.25, 1.0}) {
    EXPECT_NEAR(attack_contraction(s, q * Eigen::MatrixXd::Identity(4, 4)), uniform_contraction(q, 0.5, 0.2), 1e-13);
    EXPECT_NEAR(alpha_factor(s, q * Eigen::MatrixXd::Identity(4, 4)), std::pow(0.25 + q, 2) / (4 * q), 1e-13);
  }
}

TEST(SearchQ, EqualSingularValuesGiveSigmaSquaredIdentityAndNoSearch) {
  const AugmentedSystem s = system_with(0.5, 0.5);
  const auto r = search_q(s, 0.5);
  EXPECT_TRUE(r.unconstrained_optimum);
  EXPECT_EQ(r.evaluations, 0);
  EXPECT_TRUE(r.Q.isApprox(0.25 * Eigen::MatrixXd::Identity(4, 4), 1e-15));
  EXPECT_NEAR(r.contraction, 0.0, 1e-14);  // (q - s^2)/(q + s^2) = 0
  EXPECT_NEAR(r.alpha_factor, 0.25, 1e-14);  // (2 s^2)^2 / (4 s^2) = s^2
}

TEST(SearchQ, MeetsATightTargetAtLeastAsWellAsTheBestUniformQ) {
  const double s1 = 0.5, s2 = 0.2, target = 0.45;  // uniform Q reaches (s1 - s2)/(s1 + s2) = 0.43 at best
  const AugmentedSystem s = system_with(s1, s2);
  // sigma_max^2 I misses the target: (s1^2 - s2^2)/(s1^2 + s2^2) = 0.724 > 0.45.
  ASSERT_GT(uniform_contraction(s1 * s1, s1, s2), target);
  // Best uniform q meeting the target: the channel with s1 binds at q = s1^2 (1 - t)/(1 + t), the one
  // with s2 at q = s2^2 (1 + t)/(1 - t); both hold on the interval between them, and the alpha factor
  // (s1^2 + q)^2/(4 q) falls with q up to s1^2, so the best uniform q is the upper end.
  const double q_low = s1 * s1 * (1 - target) / (1 + target), q_high = s2 * s2 * (1 + target) / (1 - target);
  ASSERT_LT(q_low, q_high);
  const double best_uniform_factor = std::pow(s1 * s1 + q_high, 2) / (4 * q_high);
  const auto r = search_q(s, target);
  EXPECT_FALSE(r.unconstrained_optimum);
  EXPECT_TRUE(r.target_met);
  EXPECT_LE(r.contraction, target);
  EXPECT_LE(r.alpha_factor, best_uniform_factor * (1 + 1e-6));
  // Diagonal and positive, and the reported numbers are those of the returned Q, in closed form:
  // Phi_a's rows 2, 3 are D R (D = diag(s1, s2), R a rotation), so Phi_a Phi_a^T + Q is diagonal on
  // them (D^2 + diag(q2, q3)) and Phi_a^T Xi Phi_a = R^T diag(2 s_i^2 / (s_i^2 + q_i)) R: channel i
  // contracts by |q_i - s_i^2| / (q_i + s_i^2), and the factor is (s1^2 + max q)^2 / (4 min q).
  EXPECT_TRUE(r.Q.isDiagonal());
  EXPECT_GT(r.Q.diagonal().minCoeff(), 0.0);
  const double q2 = r.Q(2, 2), q3 = r.Q(3, 3);
  const double contraction =
      std::max(std::abs(q2 - s1 * s1) / (q2 + s1 * s1), std::abs(q3 - s2 * s2) / (q3 + s2 * s2));
  EXPECT_NEAR(r.contraction, contraction, 1e-13);
  const double factor = std::pow(s1 * s1 + r.Q.diagonal().maxCoeff(), 2) / (4 * r.Q.diagonal().minCoeff());
  EXPECT_NEAR(r.alpha_factor, factor, 1e-13 * factor);
}

TEST(SearchQ, ReportsAnUnreachableTarget) {
  // An attack direction Phi_a does not see: I - Phi_a^T Xi Phi_a keeps eigenvalue 1 for every Q.
  AugmentedSystem s = system_with(0.5, 0.2);
  s.Phi_a.col(1).setZero();
  const auto r = search_q(s, 0.5);
  EXPECT_FALSE(r.target_met);
  EXPECT_NEAR(r.contraction, 1.0, 1e-9);
}

TEST(SearchQ, RejectsATargetOutsideZeroOne) {
  const AugmentedSystem s = system_with(0.5, 0.2);
  EXPECT_THROW(search_q(s, 1.0), spoofguard::common::InternalError);
  EXPECT_THROW(search_q(s, -0.1), spoofguard::common::InternalError);
}

TEST(AttackContraction, RejectsASingularPhiPhiTPlusQ) {
  const AugmentedSystem s = system_with(0.5, 0.2);
  EXPECT_THROW(attack_contraction(s, Eigen::MatrixXd::Zero(4, 4)), spoofguard::common::NumericalError);
}

}  // namespace
