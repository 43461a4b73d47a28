// Tests for verify/src/structure_check.cpp: sizes, finiteness, symmetry, definiteness of K and Q.
#include "spoofguard/verify/structure_check.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace spoofguard::verify {
namespace {

using ::testing::HasSubstr;

models::Model paper_model() { return models::load_model(SPOOFGUARD_SOURCE_DIR "/models/car_like_paper.toml"); }

struct PaperGains {
  Eigen::MatrixXd K = 10.0 * Eigen::MatrixXd::Identity(5, 5);
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(2, 5);
  Eigen::MatrixXd Q = 0.1 * Eigen::MatrixXd::Identity(5, 5);
  PaperGains() {
    L(0, 3) = 1.0;
    L(1, 4) = 1.0;
  }
};

TEST(StructureCheck, PaperGainsPassWithTheirEigenvalues) {
  const PaperGains g;
  const StructureCheck s = check_structure(paper_model(), g.K, g.L, g.Q);
  EXPECT_EQ(s.verdict, Verdict::kPass);
  EXPECT_TRUE(s.problems.empty());
  EXPECT_TRUE(s.sizes_match);
  EXPECT_TRUE(s.all_finite);
  EXPECT_EQ(s.k_asymmetry, 0.0);
  EXPECT_NEAR(s.k_min_eigenvalue, 10.0, 1e-12);
  EXPECT_NEAR(s.k_max_eigenvalue, 10.0, 1e-12);
  EXPECT_NEAR(s.q_min_eigenvalue, 0.1, 1e-14);
  EXPECT_NEAR(s.k_condition, 1.0, 1e-12);
}

TEST(StructureCheck, AsymmetricKFailsAndReportsTheAsymmetry) {
  PaperGains g;
  g.K(0, 1) = 0.5;  // K(1, 0) stays 0
  const StructureCheck s = check_structure(paper_model(), g.K, g.L, g.Q);
  EXPECT_EQ(s.verdict, Verdict::kFail);
  EXPECT_DOUBLE_EQ(s.k_asymmetry, 0.5);
  EXPECT_DOUBLE_EQ(s.k_relative_asymmetry, 0.05);
  ASSERT_FALSE(s.problems.empty());
  EXPECT_THAT(s.problems.front(), HasSubstr("K is not symmetric"));
}

TEST(StructureCheck, RoundingAsymmetryBelowTheToleranceIsAccepted) {
  PaperGains g;
  g.K(0, 1) = 1e-14;  // relative 1e-15 < 1e-12
  const StructureCheck s = check_structure(paper_model(), g.K, g.L, g.Q);
  EXPECT_EQ(s.verdict, Verdict::kPass);
  EXPECT_DOUBLE_EQ(s.k_asymmetry, 1e-14);
}

TEST(StructureCheck, IndefiniteKAndSingularQFail) {
  PaperGains g;
  g.K(2, 2) = -1.0;
  g.Q(4, 4) = 0.0;
  const StructureCheck s = check_structure(paper_model(), g.K, g.L, g.Q);
  EXPECT_EQ(s.verdict, Verdict::kFail);
  EXPECT_DOUBLE_EQ(s.k_min_eigenvalue, -1.0);
  EXPECT_DOUBLE_EQ(s.q_min_eigenvalue, 0.0);
  EXPECT_TRUE(std::isinf(s.k_condition));
  ASSERT_EQ(s.problems.size(), 2u);
  EXPECT_THAT(s.problems[0], HasSubstr("K is not positive definite: smallest eigenvalue -1"));
  EXPECT_THAT(s.problems[1], HasSubstr("Q is not positive definite"));
}

TEST(StructureCheck, NonFiniteEntryFails) {
  PaperGains g;
  g.L(1, 2) = std::numeric_limits<double>::quiet_NaN();
  const StructureCheck s = check_structure(paper_model(), g.K, g.L, g.Q);
  EXPECT_EQ(s.verdict, Verdict::kFail);
  EXPECT_FALSE(s.all_finite);
  ASSERT_EQ(s.problems.size(), 1u);
  EXPECT_THAT(s.problems[0], HasSubstr("not finite"));
}

TEST(StructureCheck, WrongSizesFailNamingTheExpectedSizes) {
  PaperGains g;
  const StructureCheck s = check_structure(paper_model(), g.K, Eigen::MatrixXd::Zero(3, 5), g.Q);
  EXPECT_EQ(s.verdict, Verdict::kFail);
  EXPECT_FALSE(s.sizes_match);
  ASSERT_EQ(s.problems.size(), 1u);
  EXPECT_THAT(s.problems[0], HasSubstr("L 2 x 5"));
  EXPECT_THAT(s.problems[0], HasSubstr("got K 5 x 5, L 3 x 5"));
}

}  // namespace
}  // namespace spoofguard::verify
