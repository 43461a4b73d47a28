// augment() against hand-written block matrices of (10)-(12); the car-like f of (7).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "spoofguard/common/error.hpp"
#include "spoofguard/models/model.hpp"

namespace sm = spoofguard::models;

namespace {
const std::filesystem::path kSource = SPOOFGUARD_SOURCE_DIR;
}

TEST(Augment, PaperModelBlocksByHand) {
  const sm::Model m = sm::load_model(kSource / "models/car_like_paper.toml");
  const sm::AugmentedSystem s = sm::augment(m);
  // dt = 0.05, A_f = 10 I_2 -> A_ft = 0.5 I_2; C = [I_2 0].
  Eigen::MatrixXd A_ft(2, 2);
  A_ft << 0.5, 0, 0, 0.5;
  Eigen::MatrixXd Aa(5, 5);
  Aa << 1, 0, 0, 0, 0,        //
      0, 1, 0, 0, 0,          //
      0, 0, 1, 0, 0,          //
      0.5, 0, 0, 0.5, 0,      // A_ft C | I - A_ft
      0, 0.5, 0, 0, 0.5;
  Eigen::MatrixXd Phi_a(5, 2);
  Phi_a << 0, 0, 0, 0, 0, 0, 0.5, 0, 0, 0.5;
  Eigen::MatrixXd Ca(2, 5);
  Ca << 0, 0, 0, 1, 0, 0, 0, 0, 0, 1;
  EXPECT_TRUE(s.A_ft.isApprox(A_ft, 1e-15));
  EXPECT_TRUE(s.Aa.isApprox(Aa, 1e-15)) << s.Aa;
  EXPECT_TRUE(s.Phi_a.isApprox(Phi_a, 1e-15)) << s.Phi_a;
  EXPECT_EQ(s.Ca, Ca);
}

TEST(Augment, GenericNonDiagonalBlocks) {
  sm::Model m;
  m.name = "g";
  m.kind = sm::ModelKind::kGeneric;
  m.dt = 0.1;
  m.A.resize(2, 2);
  m.A << 1, 0.1, 0, 0.9;
  m.C.resize(1, 2);
  m.C << 2, 3;
  m.Phi.resize(1, 2);
  m.Phi << 1, -1;
  m.A_f.resize(1, 1);
  m.A_f << 4;
  const sm::AugmentedSystem s = sm::augment(m);
  // A_ft = 0.4; Aa = [1 0.1 0; 0 0.9 0; 0.8 1.2 0.6]; Phi_a = [0 0; 0 0; 0.4 -0.4]; Ca = [0 0 1].
  Eigen::MatrixXd Aa(3, 3);
  Aa << 1, 0.1, 0, 0, 0.9, 0, 0.8, 1.2, 0.6;
  Eigen::MatrixXd Phi_a(3, 2);
  Phi_a << 0, 0, 0, 0, 0.4, -0.4;
  Eigen::MatrixXd Ca(1, 3);
  Ca << 0, 0, 1;
  EXPECT_TRUE(s.Aa.isApprox(Aa, 1e-14)) << s.Aa;
  EXPECT_TRUE(s.Phi_a.isApprox(Phi_a, 1e-14)) << s.Phi_a;
  EXPECT_EQ(s.Ca, Ca);
  EXPECT_THROW(sm::nonlinearity(m, Eigen::Vector2d(0, 0), Eigen::Vector2d(1, 0)), spoofguard::common::InternalError);
}

TEST(Augment, WrongShapesAreRejected) {
  sm::Model m = sm::load_model(kSource / "models/car_like_paper.toml");
  m.Phi = Eigen::MatrixXd::Identity(3, 2);
  EXPECT_THROW(sm::augment(m), spoofguard::common::InputError);
}

TEST(Nonlinearity, CarLikeIsEquations4To6MinusIdentity) {
  const sm::Model m = sm::load_model(kSource / "models/car_like_paper.toml");
  Eigen::VectorXd x(3);
  x << 1.0, -2.0, 0.7;
  const Eigen::Vector2d u(1.5, -0.3);
  const Eigen::VectorXd f = sm::nonlinearity(m, x, u);
  ASSERT_EQ(f.size(), 3);
  EXPECT_DOUBLE_EQ(f(0), 0.05 * 1.5 * std::cos(0.7));
  EXPECT_DOUBLE_EQ(f(1), 0.05 * 1.5 * std::sin(0.7));
  EXPECT_DOUBLE_EQ(f(2), 0.05 * 1.5 / 3.0 * std::tan(-0.3));  // errata (6): v / l
}
