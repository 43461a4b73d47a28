// derive_observer_matrices for the paper's gains against hand-computed values; bad K and Q.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "spoofguard/common/error.hpp"
#include "spoofguard/models/model.hpp"

namespace sm = spoofguard::models;
using ::testing::HasSubstr;

namespace {

const std::filesystem::path kSource = SPOOFGUARD_SOURCE_DIR;

struct PaperGains {  // section IV, (39)-(40)
  Eigen::MatrixXd K = 10.0 * Eigen::MatrixXd::Identity(5, 5);
  Eigen::MatrixXd L = (Eigen::MatrixXd(2, 5) << 0, 0, 0, 1, 0, 0, 0, 0, 0, 1).finished();
  Eigen::MatrixXd Q = 0.1 * Eigen::MatrixXd::Identity(5, 5);
};

std::string numerical_error(const sm::Model& m, const Eigen::MatrixXd& K, const Eigen::MatrixXd& L,
                            const Eigen::MatrixXd& Q) {
  try {
    sm::derive_observer_matrices(m, K, L, Q);
  } catch (const spoofguard::common::NumericalError& e) {
    return e.what();
  }
  return "NO ERROR";
}

}  // namespace

TEST(ObserverMatrices, PaperGainsByHand) {
  const sm::Model m = sm::load_model(kSource / "models/car_like_paper.toml");
  const PaperGains g;
  const sm::ObserverMatrices o = sm::derive_observer_matrices(m, g.K, g.L, g.Q);

  // K^-1 L^T = 0.1 L^T: rows 4 and 5 carry 0.1, the x-block is zero (dead reckoning, docs/math.md 4.4).
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(5, 2);
  M(3, 0) = 0.1;
  M(4, 1) = 0.1;
  EXPECT_TRUE(o.correction_gain.isApprox(M, 1e-15)) << o.correction_gain;

  // Phi_a Phi_a^T = diag(0, 0, 0, 0.25, 0.25): Xi = 2 diag(1/0.1, 1/0.1, 1/0.1, 1/0.35, 1/0.35).
  Eigen::VectorXd xi_diag(5);
  xi_diag << 20.0, 20.0, 20.0, 2.0 / 0.35, 2.0 / 0.35;
  EXPECT_TRUE(o.xi.isApprox(Eigen::MatrixXd(xi_diag.asDiagonal()), 1e-14)) << o.xi;

  // Phi_a^T Xi = [0 0 0 0.5 0; 0 0 0 0 0.5] * Xi -> 0.5 * 2 / 0.35 = 1 / 0.35 on the w-block.
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(2, 5);
  G(0, 3) = 1.0 / 0.35;
  G(1, 4) = 1.0 / 0.35;
  EXPECT_TRUE(o.attack_gain.isApprox(G, 1e-14)) << o.attack_gain;

  // C^+ of C = [I_2 0] is [I_2; 0].
  Eigen::MatrixXd Cp = Eigen::MatrixXd::Zero(3, 2);
  Cp(0, 0) = 1;
  Cp(1, 1) = 1;
  EXPECT_TRUE(o.initial_state_map.isApprox(Cp, 1e-14)) << o.initial_state_map;
}

TEST(ObserverMatrices, DenseKAgainstTextbookInverse) {
  const sm::Model m = sm::load_model(kSource / "models/car_like_heading.toml");  // p = 6, m = 3
  Eigen::MatrixXd B = Eigen::MatrixXd::Random(6, 6);
  const Eigen::MatrixXd K = B * B.transpose() + 6.0 * Eigen::MatrixXd::Identity(6, 6);
  const Eigen::MatrixXd L = Eigen::MatrixXd::Random(3, 6);
  const Eigen::MatrixXd Q = 0.2 * Eigen::MatrixXd::Identity(6, 6);
  const sm::ObserverMatrices o = sm::derive_observer_matrices(m, K, L, Q);
  EXPECT_TRUE(o.correction_gain.isApprox(K.inverse() * L.transpose(), 1e-12));
  const sm::AugmentedSystem s = sm::augment(m);
  const Eigen::MatrixXd xi = 2.0 * (s.Phi_a * s.Phi_a.transpose() + Q).inverse();
  EXPECT_TRUE(o.xi.isApprox(xi, 1e-12));
  EXPECT_TRUE(o.attack_gain.isApprox(s.Phi_a.transpose() * xi, 1e-12));
  EXPECT_TRUE(o.initial_state_map.isApprox(Eigen::MatrixXd::Identity(3, 3), 1e-14));  // C = I_3
}

TEST(ObserverMatrices, SingularKIsANumericalError) {
  const sm::Model m = sm::load_model(kSource / "models/car_like_paper.toml");
  PaperGains g;
  g.K(2, 2) = 0.0;
  const std::string msg = numerical_error(m, g.K, g.L, g.Q);
  EXPECT_THAT(msg, HasSubstr("K: expected positive definite"));
  EXPECT_THAT(msg, HasSubstr("singular"));
}

TEST(ObserverMatrices, IndefiniteKIsANumericalError) {
  const sm::Model m = sm::load_model(kSource / "models/car_like_paper.toml");
  PaperGains g;
  g.K(0, 0) = -1.0;
  EXPECT_THAT(numerical_error(m, g.K, g.L, g.Q), HasSubstr("K: expected positive definite (Theorem 2 needs K = K^T > 0), got smallest eigenvalue -1"));
}

TEST(ObserverMatrices, NonSymmetricKIsANumericalError) {
  const sm::Model m = sm::load_model(kSource / "models/car_like_paper.toml");
  PaperGains g;
  g.K(0, 1) = 1.0;
  EXPECT_THAT(numerical_error(m, g.K, g.L, g.Q), HasSubstr("K: expected a symmetric matrix"));
}

TEST(ObserverMatrices, IllConditionedKIsANumericalError) {
  const sm::Model m = sm::load_model(kSource / "models/car_like_paper.toml");
  PaperGains g;
  g.K(4, 4) = 1e-13;
  EXPECT_THAT(numerical_error(m, g.K, g.L, g.Q), HasSubstr("ill-conditioned"));
}

TEST(ObserverMatrices, NonFiniteInputsAreNumericalErrors) {
  const sm::Model m = sm::load_model(kSource / "models/car_like_paper.toml");
  PaperGains g;
  g.L(0, 3) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(numerical_error(m, g.K, g.L, g.Q), HasSubstr("L: expected finite entries"));
  PaperGains h;
  h.K(1, 1) = std::numeric_limits<double>::infinity();
  EXPECT_THAT(numerical_error(m, h.K, h.L, h.Q), HasSubstr("K: expected finite entries"));
}

TEST(ObserverMatrices, NonPositiveQIsANumericalError) {
  const sm::Model m = sm::load_model(kSource / "models/car_like_paper.toml");
  PaperGains g;
  g.Q(0, 0) = 0.0;  // Phi_a Phi_a^T + Q would be singular in the x-block
  EXPECT_THAT(numerical_error(m, g.K, g.L, g.Q), HasSubstr("Q: expected positive definite"));
}

TEST(ObserverMatrices, WrongShapesAreInputErrors) {
  const sm::Model m = sm::load_model(kSource / "models/car_like_paper.toml");
  const PaperGains g;
  try {
    sm::derive_observer_matrices(m, Eigen::MatrixXd::Identity(4, 4), g.L, g.Q);
    FAIL() << "no error";
  } catch (const spoofguard::common::InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("K: expected 5 x 5"));
  }
  EXPECT_THROW(sm::derive_observer_matrices(m, g.K, Eigen::MatrixXd::Zero(3, 5), g.Q), spoofguard::common::InputError);
  EXPECT_THROW(sm::derive_observer_matrices(m, g.K, g.L, Eigen::MatrixXd::Identity(5, 4)), spoofguard::common::InputError);
}
