// plant_step: discrete (4)-(6) and RK4 of (1) against the exact arc solution.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "spoofguard/common/error.hpp"
#include "spoofguard/models/plant.hpp"

namespace sm = spoofguard::models;

namespace {

const std::filesystem::path kSource = SPOOFGUARD_SOURCE_DIR;

// Exact solution of (1) for constant v, delta over time t (a circular arc, or a line if delta = 0).
Eigen::Vector3d exact(const Eigen::Vector3d& x0, double v, double delta, double l, double t) {
  const double w = v * std::tan(delta) / l;
  if (w == 0.0) return x0 + Eigen::Vector3d(v * t * std::cos(x0(2)), v * t * std::sin(x0(2)), 0);
  const double phi = x0(2) + w * t;
  return Eigen::Vector3d(x0(0) + v / w * (std::sin(phi) - std::sin(x0(2))),
                         x0(1) - v / w * (std::cos(phi) - std::cos(x0(2))), phi);
}

}  // namespace

TEST(Plant, DiscreteIsEquations4To6) {
  const sm::Model m = sm::load_model(kSource / "models/car_like_paper.toml");
  Eigen::VectorXd x(3);
  x << 2.0, -1.0, 0.4;
  const Eigen::Vector2d u(1.7, 0.5);
  const Eigen::VectorXd next = sm::plant_step(m, sm::Integration::kDiscrete, 1, x, u);
  EXPECT_DOUBLE_EQ(next(0), 2.0 + 0.05 * 1.7 * std::cos(0.4));          // (4)
  EXPECT_DOUBLE_EQ(next(1), -1.0 + 0.05 * 1.7 * std::sin(0.4));         // (5)
  EXPECT_DOUBLE_EQ(next(2), 0.4 + 0.05 * 1.7 / 3.0 * std::tan(0.5));    // (6), errata v/l
  // and equals A x + f(x, u) of (7)
  const Eigen::VectorXd via7 = m.A * x + sm::nonlinearity(m, x, u);
  EXPECT_TRUE(next.isApprox(via7, 1e-15));
}

TEST(Plant, Rk4ConvergesToTheExactArc) {
  const sm::Model m = sm::load_model(kSource / "models/car_like_paper.toml");
  const Eigen::Vector3d x0(1.0, 2.0, -0.3);
  const double v = 2.0;
  const double delta = 0.6283185307179586;  // saturated steering: radius l / tan(pi/5) = 4.13 m
  const Eigen::Vector3d truth = exact(x0, v, delta, 3.0, 0.05);
  double previous = 0;
  for (int substeps : {1, 2, 4, 8}) {
    const Eigen::VectorXd x = sm::plant_step(m, sm::Integration::kRk4, substeps, Eigen::VectorXd(x0), {v, delta});
    const double err = (x - truth).norm();
    EXPECT_LT(err, 1e-8) << substeps;
    if (substeps > 1) {
      // fourth order: halving h cuts the error by about 16
      EXPECT_LT(err, previous / 10.0) << substeps;
    }
    previous = err;
  }
  // over a long horizon (10 s, 200 steps) RK4 stays on the arc, the discrete model drifts
  Eigen::VectorXd rk = x0, eu = x0;
  for (int k = 0; k < 200; ++k) {
    rk = sm::plant_step(m, sm::Integration::kRk4, 10, rk, {v, delta});
    eu = sm::plant_step(m, sm::Integration::kDiscrete, 1, eu, {v, delta});
  }
  const Eigen::Vector3d end = exact(x0, v, delta, 3.0, 10.0);
  EXPECT_LT((rk - end).norm(), 1e-9);
  EXPECT_GT((eu - end).norm(), 1e-2);  // model mismatch the rk4 option exposes
}

TEST(Plant, StraightLineIsExactForBoth) {
  const sm::Model m = sm::load_model(kSource / "models/car_like_paper.toml");
  const Eigen::Vector3d x0(0.0, 0.0, 0.25);
  const Eigen::Vector3d truth = exact(x0, 1.5, 0.0, 3.0, 0.05);
  EXPECT_TRUE(sm::plant_step(m, sm::Integration::kRk4, 3, Eigen::VectorXd(x0), {1.5, 0.0}).isApprox(truth, 1e-14));
  EXPECT_TRUE(sm::plant_step(m, sm::Integration::kDiscrete, 1, Eigen::VectorXd(x0), {1.5, 0.0}).isApprox(truth, 1e-14));
}

TEST(Plant, GenericIsItsLinearPart) {
  sm::Model g;
  g.name = "g";
  g.kind = sm::ModelKind::kGeneric;
  g.dt = 0.1;
  g.A = (Eigen::MatrixXd(2, 2) << 1, 0.1, 0, 1).finished();
  g.C = Eigen::MatrixXd::Identity(1, 2);
  const Eigen::VectorXd x = Eigen::Vector2d(1, 2);
  EXPECT_TRUE(sm::plant_step(g, sm::Integration::kDiscrete, 1, x, {1, 0}).isApprox(Eigen::Vector2d(1.2, 2)));
  EXPECT_THROW(sm::plant_step(g, sm::Integration::kRk4, 4, x, {1, 0}), spoofguard::common::InternalError);
}

TEST(Plant, BadArgumentsThrow) {
  const sm::Model m = sm::load_model(kSource / "models/car_like_paper.toml");
  EXPECT_THROW(sm::plant_step(m, sm::Integration::kDiscrete, 1, Eigen::VectorXd::Zero(2), {1, 0}),
               spoofguard::common::InternalError);
  EXPECT_THROW(sm::plant_step(m, sm::Integration::kRk4, 0, Eigen::VectorXd::Zero(3), {1, 0}),
               spoofguard::common::InternalError);
}

// Model mismatch: the plant's own wheelbase changes only the turn rate, as (1) and (6) say; the
// exact arc of radius l' / tan(delta) is the independent route.
TEST(Plant, OwnWheelbaseTurnsWithThatWheelbase) {
  const sm::Model m = sm::load_model(kSource / "models/car_like_paper.toml");
  const Eigen::Vector3d x0(1.0, 2.0, -0.3);
  const double v = 1.5, delta = 0.4, l = 3.3;
  const Eigen::VectorXd rk = sm::plant_step(m, sm::Integration::kRk4, 8, l, Eigen::VectorXd(x0), {v, delta});
  EXPECT_LT((rk - exact(x0, v, delta, l, 0.05)).norm(), 1e-8);
  const Eigen::VectorXd discrete = sm::plant_step(m, sm::Integration::kDiscrete, 1, l, Eigen::VectorXd(x0), {v, delta});
  EXPECT_DOUBLE_EQ(discrete(2), -0.3 + 0.05 * v / l * std::tan(delta));
  EXPECT_THROW(sm::plant_step(m, sm::Integration::kRk4, 8, 0.0, Eigen::VectorXd(x0), {v, delta}), spoofguard::common::InternalError);
}
