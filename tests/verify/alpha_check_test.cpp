// Tests for verify/src/alpha_check.cpp against the closed forms of docs/math.md 8.2 (derived by
// hand there) and the hand-built heading gains (models/gains/heading_hand_gains.json).
#include "spoofguard/verify/alpha_check.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "spoofguard/models/gains_record.hpp"

namespace spoofguard::verify {
namespace {

using ::testing::HasSubstr;

TEST(AlphaCheck, PaperGainsMatchTheClosedForms) {
  const models::Model model = models::load_model(SPOOFGUARD_SOURCE_DIR "/models/car_like_paper.toml");
  const models::GainsRecord g = models::load_gains_record(SPOOFGUARD_SOURCE_DIR "/models/gains/paper_gains.json", model);
  const AlphaCheck a = check_alpha(models::augment(model), g.K, g.L, g.Q, 0.01, 0.1);
  EXPECT_NEAR(a.sigma_max_phi_a, 0.5, 1e-15);
  EXPECT_NEAR(a.q_min, 0.1, 1e-15);
  EXPECT_NEAR(a.q_max, 0.1, 1e-15);
  EXPECT_NEAR(a.k_max, 10.0, 1e-13);
  // ||G||^2 = (1.41 + sqrt(1.41^2 - 0.64)) / 2, ||G + 0.1 I||^2 = (1.71 + sqrt(1.71^2 - 4 * 0.3025)) / 2.
  const double norm_G = std::sqrt((1.41 + std::sqrt(1.41 * 1.41 - 0.64)) / 2.0);
  const double norm_G_cI = std::sqrt((1.71 + std::sqrt(1.71 * 1.71 - 4.0 * 0.3025)) / 2.0);
  EXPECT_NEAR(a.norm_G, norm_G, 1e-12);
  EXPECT_NEAR(a.mu, norm_G + 0.1, 1e-12);
  EXPECT_NEAR(a.mu_paper, norm_G_cI, 1e-12);
  EXPECT_NEAR(a.mu, 1.23382, 1e-5);
  EXPECT_NEAR(a.mu_paper, 1.22867, 1e-5);
  // (32): 0.35^2 / 0.4 * (10 + 100 mu^2 / 0.01)
  EXPECT_NEAR(a.alpha_min, 0.30625 * (10.0 + 100.0 * a.mu * a.mu / 0.01), 1e-9);
  EXPECT_NEAR(a.alpha_min, 4665.1, 0.1);
  EXPECT_NEAR(a.alpha_min_paper, 4626.3, 0.1);
  EXPECT_GE(a.mu, a.mu_paper);
  // The heading is never corrected: G has the eigenvalue 1 (docs/math.md 7.1); (26) contracts by -3/7.
  EXPECT_NEAR(a.rho_G, 1.0, 1e-12);
  EXPECT_NEAR(a.rho_theta, 3.0 / 7.0, 1e-12);
  EXPECT_EQ(a.verdict, Verdict::kFail);
  EXPECT_THAT(a.reason, HasSubstr("rho(G) = 1 >= 1"));
}

TEST(AlphaCheck, HandBuiltHeadingGainsContract) {
  const models::Model model = models::load_model(SPOOFGUARD_SOURCE_DIR "/models/car_like_heading.toml");
  const models::GainsRecord g = models::load_gains_record(SPOOFGUARD_SOURCE_DIR "/models/gains/heading_hand_gains.json", model);
  const AlphaCheck a = check_alpha(models::augment(model), g.K, g.L, g.Q, 0.01, 0.1);
  EXPECT_EQ(a.verdict, Verdict::kPass) << a.reason;
  // G blocks [1 -0.5; 0.5 0]: double eigenvalue 0.5 (computed to about sqrt(u) for a defective pair).
  EXPECT_NEAR(a.rho_G, 0.5, 1e-6);
  EXPECT_NEAR(a.rho_theta, 3.0 / 7.0, 1e-12);
  // K blocks [100 -40; -40 52]: eigenvalues (152 +- sqrt(48^2 + 80^2)) / 2.
  EXPECT_NEAR(a.k_max, (152.0 + std::sqrt(48.0 * 48.0 + 6400.0)) / 2.0, 1e-11);
  EXPECT_NEAR(a.k_min, (152.0 - std::sqrt(48.0 * 48.0 + 6400.0)) / 2.0, 1e-11);
  // ||G||^2: Gram matrix [1.25 -0.5; -0.5 0.25], trace 1.5, determinant 0.0625.
  EXPECT_NEAR(a.norm_G, std::sqrt((1.5 + std::sqrt(1.5 * 1.5 - 0.25)) / 2.0), 1e-12);
  EXPECT_THAT(a.reason, HasSubstr("any alpha >"));
}

TEST(AlphaCheck, NonPositiveNuAndUnattackedPhiAreFailures) {
  const models::Model model = models::load_model(SPOOFGUARD_SOURCE_DIR "/models/car_like_paper.toml");
  const models::GainsRecord g = models::load_gains_record(SPOOFGUARD_SOURCE_DIR "/models/gains/paper_gains.json", model);
  const AlphaCheck a = check_alpha(models::augment(model), g.K, g.L, g.Q, 0.0, 0.1);
  EXPECT_EQ(a.verdict, Verdict::kFail);
  EXPECT_TRUE(std::isinf(a.alpha_min));
  EXPECT_THAT(a.reason, HasSubstr("nu = 0 <= 0"));
}

}  // namespace
}  // namespace spoofguard::verify
