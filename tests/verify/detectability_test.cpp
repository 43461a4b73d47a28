// Tests for verify/src/detectability.cpp: the PBH test on (Aa, Ca) (docs/math.md 7.2).
#include "spoofguard/verify/detectability.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>

#include "generic_model.hpp"

namespace spoofguard::verify {
namespace {

using ::testing::HasSubstr;

using model_test::generic_model;

std::string exact(double x) {
  std::ostringstream s;
  s.precision(17);
  s << x;
  return s.str();
}

// Independent check of a reported mode: Aa v = lambda v and Ca v = 0, |v| = 1.
void expect_is_undetectable(const models::AugmentedSystem& sys, const UndetectableMode& mode) {
  const Eigen::MatrixXcd Aa = sys.Aa.cast<std::complex<double>>();
  const Eigen::MatrixXcd Ca = sys.Ca.cast<std::complex<double>>();
  EXPECT_NEAR(mode.direction.norm(), 1.0, 1e-12);
  EXPECT_LT((Aa * mode.direction - mode.eigenvalue * mode.direction).norm(), 1e-9);
  EXPECT_LT((Ca * mode.direction).norm(), 1e-9);
  EXPECT_GE(std::abs(mode.eigenvalue), 1.0 - 1e-9);
}

TEST(Detectability, PaperModelHasTheInvisibleHeading) {
  const models::Model model = models::load_model(SPOOFGUARD_SOURCE_DIR "/models/car_like_paper.toml");
  const models::AugmentedSystem sys = models::augment(model);
  const DetectabilityCheck d = check_detectability(model, sys, 1.07);
  EXPECT_EQ(d.verdict, Verdict::kFail);
  ASSERT_EQ(d.modes.size(), 1u);
  const UndetectableMode& mode = d.modes[0];
  EXPECT_NEAR(mode.eigenvalue.real(), 1.0, 1e-12);
  EXPECT_NEAR(mode.eigenvalue.imag(), 0.0, 1e-12);
  // docs/math.md 7.1: v = e_3, the heading error.
  Eigen::VectorXcd e3 = Eigen::VectorXcd::Zero(5);
  e3(2) = 1.0;
  EXPECT_LT((mode.direction - e3).norm(), 1e-12);
  EXPECT_THAT(mode.description, HasSubstr("heading error phi"));
  EXPECT_THAT(d.consequence, HasSubstr("c1 = nu + epsilon1 rho + epsilon2 beta < 0"));
  EXPECT_THAT(d.consequence, HasSubstr("c1 = 1.07 >= 0: (27) is infeasible"));
  expect_is_undetectable(sys, mode);
}

TEST(Detectability, InvalidConstantsAreNamedAsTheOnlyWayOut) {
  const models::Model model = models::load_model(SPOOFGUARD_SOURCE_DIR "/models/car_like_paper.toml");
  const DetectabilityCheck d = check_detectability(model, models::augment(model), -8.99);
  EXPECT_THAT(d.consequence, HasSubstr("c1 = -8.99 < 0: possible only because a constant is invalid"));
}

TEST(Detectability, HeadingMeasuredModelIsDetectable) {
  const models::Model model = models::load_model(SPOOFGUARD_SOURCE_DIR "/models/car_like_heading.toml");
  const DetectabilityCheck d = check_detectability(model, models::augment(model), 1.0);
  EXPECT_EQ(d.verdict, Verdict::kPass);
  EXPECT_TRUE(d.modes.empty());
}

TEST(Detectability, UnstableUnmeasuredModeOfAGenericModel) {
  // x1 grows (1.2) and is not measured; x2 is measured.
  const models::Model model = generic_model("[[1.2, 0], [0, 0.5]]", "[[0, 1]]", "[[1]]", "[[5]]");
  const models::AugmentedSystem sys = models::augment(model);
  const DetectabilityCheck d = check_detectability(model, sys, 0.0);
  EXPECT_EQ(d.verdict, Verdict::kFail);
  ASSERT_EQ(d.modes.size(), 1u);
  EXPECT_NEAR(d.modes[0].eigenvalue.real(), 1.2, 1e-12);
  EXPECT_THAT(d.modes[0].description, HasSubstr("error in x1"));
  expect_is_undetectable(sys, d.modes[0]);
}

TEST(Detectability, StableUnmeasuredModeIsDetectable) {
  const models::Model model = generic_model("[[0.5, 0], [0, 1.2]]", "[[0, 1]]", "[[1]]", "[[5]]");
  EXPECT_EQ(check_detectability(model, models::augment(model), 0.0).verdict, Verdict::kPass);
}

TEST(Detectability, ComplexPairOnTheUnitCircleIsReportedTwice) {
  // A rotation (|lambda| = 1, lambda = e^{+-0.3i}) in x1, x2, invisible to C = [0 0 1].
  const double c = std::cos(0.3), s = std::sin(0.3);
  const std::string A = "[[" + exact(c) + ", " + exact(-s) + ", 0], [" + exact(s) + ", " + exact(c) +
                        ", 0], [0, 0, 0.9]]";
  const models::Model model = generic_model(A, "[[0, 0, 1]]", "[[1]]", "[[5]]");
  const models::AugmentedSystem sys = models::augment(model);
  const DetectabilityCheck d = check_detectability(model, sys, 0.0);
  EXPECT_EQ(d.verdict, Verdict::kFail);
  ASSERT_EQ(d.modes.size(), 2u);
  EXPECT_NEAR(std::abs(d.modes[0].eigenvalue.imag()), std::sin(0.3) * std::hypot(c, s), 1e-6);
  EXPECT_NEAR(d.modes[0].eigenvalue.imag(), -d.modes[1].eigenvalue.imag(), 1e-9);
  for (const auto& mode : d.modes) expect_is_undetectable(sys, mode);
}

TEST(Detectability, StateNames) {
  const models::Model paper = models::load_model(SPOOFGUARD_SOURCE_DIR "/models/car_like_paper.toml");
  EXPECT_EQ(augmented_state_names(paper), (std::vector<std::string>{"x", "y", "phi", "w1", "w2"}));
  const models::Model g = generic_model("[[0.5, 0], [0, 1.2]]", "[[0, 1]]", "[[1]]", "[[5]]");
  EXPECT_EQ(augmented_state_names(g), (std::vector<std::string>{"x1", "x2", "w1"}));
}

}  // namespace
}  // namespace spoofguard::verify

namespace spoofguard::verify {
namespace {

TEST(Detectability, DefectiveEigenvalueOnTheUnitCircleIsFound) {
  // Companion matrix of (s - 1)^3 (a triple, defective eigenvalue 1), C = [[1, -1, 0], [0, 1, -1]]:
  // v = (1, 1, 1) has A v = v and C v = 0 exactly. Computed eigenvalues of A scatter by ~1e-5 around 1,
  // where PBH at each of them is far from singular.
  const models::Model model =
      generic_model("[[0, 1, 0], [0, 0, 1], [1, -3, 3]]", "[[1, -1, 0], [0, 1, -1]]", "[[1], [0]]", "[[5, 0], [0, 5]]");
  const models::AugmentedSystem sys = models::augment(model);
  const DetectabilityCheck d = check_detectability(model, sys, 0.0);
  EXPECT_EQ(d.verdict, Verdict::kFail);
  ASSERT_EQ(d.modes.size(), 1u);
  EXPECT_NEAR(d.modes[0].eigenvalue.real(), 1.0, 1e-9);
  Eigen::VectorXcd expected = Eigen::VectorXcd::Zero(5);
  expected.head(3).setConstant(1.0 / std::sqrt(3.0));
  EXPECT_LT((d.modes[0].direction - expected).norm(), 1e-6);
  expect_is_undetectable(sys, d.modes[0]);
}

TEST(Detectability, UnmeasuredDoubleIntegratorIsOneUndetectableJordanBlock) {
  // x1' = x1 + x2, x2' = x2 (a Jordan block at 1), x3 measured and stable: the unobservable subspace
  // is span(e1, e2), A on it has the eigenvalue 1 twice with the single eigenvector e1.
  const models::Model model = generic_model("[[1, 1, 0], [0, 1, 0], [0, 0, 0.5]]", "[[0, 0, 1]]", "[[1]]", "[[5]]");
  const models::AugmentedSystem sys = models::augment(model);
  const DetectabilityCheck d = check_detectability(model, sys, 0.0);
  EXPECT_EQ(d.verdict, Verdict::kFail);
  ASSERT_EQ(d.modes.size(), 1u);
  EXPECT_NEAR(std::abs(d.modes[0].eigenvalue), 1.0, 1e-9);
  EXPECT_NEAR(std::abs(d.modes[0].direction(0)), 1.0, 1e-6);
  EXPECT_THAT(d.modes[0].description, HasSubstr("algebraic multiplicity 2"));
  expect_is_undetectable(sys, d.modes[0]);
}

TEST(Detectability, NothingMeasuredReportsEveryDirection) {
  // A = I_2, C = [0 0]: every direction is unobservable; eigenvalue 1 with two eigenvectors.
  const models::Model model = generic_model("[[1, 0], [0, 1]]", "[[0, 0]]", "[[1]]", "[[5]]");
  const DetectabilityCheck d = check_detectability(model, models::augment(model), 0.0);
  EXPECT_EQ(d.verdict, Verdict::kFail);
  EXPECT_EQ(d.modes.size(), 2u);
}

TEST(Detectability, CloseEigenvaluesThatAreAllSeenAreDetectable) {
  // A = diag(1, 1.001, 1.002, 1.003), C = [1 1 1 1]: every mode is seen (PBH residual ~ the gap,
  // 1e-3), although the observability matrix is Vandermonde-like with sigma_min ~ 1e-12.
  const models::Model model =
      generic_model("[[1, 0, 0, 0], [0, 1.001, 0, 0], [0, 0, 1.002, 0], [0, 0, 0, 1.003]]", "[[1, 1, 1, 1]]",
                    "[[1]]", "[[1]]");
  const DetectabilityCheck d = check_detectability(model, models::augment(model), 0.0);
  EXPECT_EQ(d.verdict, Verdict::kPass) << (d.modes.empty() ? "" : d.modes[0].description);
}

TEST(Detectability, CloseUnseenEigenvaluesStraddlingTheCircleAreNotAveragedAway) {
  // x1 (0.99996) and x2 (1.00003) both unseen: the cluster's mean is inside the disc, its largest
  // member outside; the mode at 1.00003 is undetectable.
  const models::Model model = generic_model("[[0.99996, 0, 0], [0, 1.00003, 0], [0, 0, 0.5]]", "[[0, 0, 1]]",
                                            "[[1]]", "[[5]]");
  const DetectabilityCheck d = check_detectability(model, models::augment(model), 0.0);
  EXPECT_EQ(d.verdict, Verdict::kFail);
  ASSERT_FALSE(d.modes.empty());
  EXPECT_THAT(d.modes[0].description, HasSubstr("largest |lambda| 1.00003"));
}

}  // namespace
}  // namespace spoofguard::verify
