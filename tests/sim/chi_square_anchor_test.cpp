// The anchors of docs/robustness.md: the EKF's process noise from the declared odometry error, its
// Kalman update on the finite channels only (per-channel NaN), the windowed chi-square statistic
// and the CUSUM, each against the formula written again here.
#include <gtest/gtest.h>

#include <cmath>
#include <deque>
#include <limits>
#include <string>
#include <vector>

#include "spoofguard/models/scenario.hpp"
#include "spoofguard/sim/chi_square_detector.hpp"

namespace sm = spoofguard::models;

namespace {

sm::Scenario paper() {
  return sm::load_scenario(std::string(SPOOFGUARD_SOURCE_DIR) + "/models/scenarios/paper_observer_feedback.toml");
}

sm::OdometryError odometry() {
  sm::OdometryError o;
  o.speed_scale_error = 0.01;
  o.speed_noise_std = 0.02;
  o.steering_bias = 0.001;
  o.steering_noise_std = 0.003;
  return o;
}

// Q = G diag(a, b) G^T with G = d(x + f(x, u)) / du, written out entry by entry:
// a = speed_noise^2 + (scale v)^2 into the position rows along the heading (and the heading through
// tan delta / l), b = steering_noise^2 + bias^2 into the heading row through v / (l cos^2 delta);
// each heading entry h also moves the position by (dt v / 2) h across the track (-sin phi, cos phi).
Eigen::Matrix3d expected_process_noise(double dt, double l, const sm::OdometryError& o, double phi, double v,
                                       double delta) {
  const double a = o.speed_noise_std * o.speed_noise_std + std::pow(o.speed_scale_error * v, 2);
  const double b = o.steering_noise_std * o.steering_noise_std + o.steering_bias * o.steering_bias;
  const double gv = dt * std::tan(delta) / l, gd = dt * v / (l * std::cos(delta) * std::cos(delta));
  const double half = 0.5 * dt * v;
  const double sx = dt * std::cos(phi) - half * gv * std::sin(phi), sy = dt * std::sin(phi) + half * gv * std::cos(phi);
  const double dx = -half * gd * std::sin(phi), dy = half * gd * std::cos(phi);
  Eigen::Matrix3d Q;
  Q << sx * sx * a + dx * dx * b, sx * sy * a + dx * dy * b, sx * gv * a + dx * gd * b,
       sx * sy * a + dx * dy * b, sy * sy * a + dy * dy * b, sy * gv * a + dy * gd * b,
       sx * gv * a + dx * gd * b, sy * gv * a + dy * gd * b, gv * gv * a + gd * gd * b;
  return Q;
}

// The EKF step written again: the update on the finite rows with an explicit inverse, then the
// Euler prediction of (4)-(6) and its Jacobian, with the floor and the odometry process noise.
struct ReferenceFilter {
  Eigen::Vector3d x;
  Eigen::Matrix3d P;
  double nis = std::numeric_limits<double>::quiet_NaN();
  int channels = 0;

  void step(const Eigen::MatrixXd& C_all, const Eigen::VectorXd& noise_std, const Eigen::VectorXd& y, double v,
            double delta, double dt, double l, const Eigen::Matrix3d& floor, const sm::OdometryError& o) {
    std::vector<int> rows;
    for (int i = 0; i < y.size(); ++i) {
      if (!std::isnan(y(i))) rows.push_back(i);
    }
    channels = static_cast<int>(rows.size());
    nis = std::numeric_limits<double>::quiet_NaN();
    if (!rows.empty()) {
      const int m = channels;
      Eigen::MatrixXd C(m, 3), R = Eigen::MatrixXd::Zero(m, m);
      Eigen::VectorXd nu(m);
      for (int r = 0; r < m; ++r) {
        C.row(r) = C_all.row(rows[r]);
        R(r, r) = noise_std(rows[r]) * noise_std(rows[r]);
        nu(r) = y(rows[r]) - C.row(r).dot(x);
      }
      const Eigen::MatrixXd S_inv = (C * P * C.transpose() + R).inverse();
      const Eigen::MatrixXd K = P * C.transpose() * S_inv;
      nis = nu.dot(S_inv * nu);
      x += K * nu;
      // Joseph form: equal to (I - K C) P for the optimal gain, a second route to the same matrix.
      const Eigen::Matrix3d J = Eigen::Matrix3d::Identity() - K * C;
      P = J * P * J.transpose() + K * R * K.transpose();
    }
    Eigen::Matrix3d F = Eigen::Matrix3d::Identity();
    F(0, 2) = -dt * v * std::sin(x(2));
    F(1, 2) = dt * v * std::cos(x(2));
    const Eigen::Matrix3d Q = expected_process_noise(dt, l, o, x(2), v, delta);
    x += dt * Eigen::Vector3d(v * std::cos(x(2)), v * std::sin(x(2)), v / l * std::tan(delta));
    P = F * P * F.transpose() + floor + Q;
  }
};

}  // namespace

TEST(ChiSquareAnchor, ProcessNoiseFollowsTheDeclaredOdometryError) {
  const sm::Scenario s = paper();
  const sm::OdometryError o = odometry();
  for (const double phi : {0.0, 0.7, -2.1}) {
    for (const double delta : {0.0, 0.15, -0.3}) {
      const double v = 4.0;
      const Eigen::Matrix3d Q = spoofguard::sim::odometry_process_noise(s.model, o, Eigen::Vector3d(1, 2, phi),
                                                                         Eigen::Vector2d(v, delta));
      const Eigen::Matrix3d expected = expected_process_noise(s.model.dt, s.model.vehicle.wheelbase, o, phi, v, delta);
      EXPECT_LT((Q - expected).norm(), 1e-15 + 1e-12 * expected.norm()) << phi << " " << delta;
    }
  }
  // No odometry error: no process noise from it.
  EXPECT_EQ(spoofguard::sim::odometry_process_noise(s.model, {}, Eigen::Vector3d(0, 0, 1), Eigen::Vector2d(5, 0.2)).norm(), 0);
}

// The plant's share against the exact arc of the car-like plant, a second route: the wheelbase
// error's heading std is the heading difference of the two wheelbases over the step, and the
// continuous plant's across-track std is the distance of the arc's end from Euler's straight step
// (to first order in dt v kappa).
TEST(ChiSquareAnchor, PlantProcessNoiseMatchesTheExactArc) {
  const sm::Scenario s = paper();
  const double dt = s.model.dt, l = s.model.vehicle.wheelbase, e = 0.01;
  for (const double phi : {0.0, 0.7, -2.1}) {
    for (const double delta : {0.15, -0.3, 0.6}) {
      const double v = 2.0, kappa = std::tan(delta) / l;
      const Eigen::Vector3d x(1, 2, phi);
      const Eigen::Matrix3d wheelbase =
          spoofguard::sim::plant_process_noise(s.model, e, false, x, Eigen::Vector2d(v, delta));
      const double heading_difference = dt * v * std::tan(delta) / l - dt * v * std::tan(delta) / ((1 + e) * l);
      EXPECT_NEAR(std::sqrt(wheelbase(2, 2)), std::abs(heading_difference), 0.02 * std::abs(heading_difference));
      const Eigen::Matrix3d arc = spoofguard::sim::plant_process_noise(s.model, 0.0, true, x, Eigen::Vector2d(v, delta));
      // The exact arc of curvature kappa over dt v, against Euler's step along phi.
      const double turn = dt * v * kappa;
      const Eigen::Vector2d end((std::sin(phi + turn) - std::sin(phi)) / kappa, (std::cos(phi) - std::cos(phi + turn)) / kappa);
      const Eigen::Vector2d miss = end - dt * v * Eigen::Vector2d(std::cos(phi), std::sin(phi));
      const double along_miss = miss.norm();
      EXPECT_NEAR(std::sqrt(arc.topLeftCorner<2, 2>().trace()), along_miss, 0.05 * along_miss) << phi << " " << delta;
      EXPECT_NEAR(std::abs(miss.dot(Eigen::Vector2d(std::cos(phi), std::sin(phi)))), 0.0, 0.05 * along_miss);
      EXPECT_EQ(arc(2, 2), 0);
    }
  }
  // A discrete plant steps (4)-(6) like the filter: no discretization error; no wheelbase error: none.
  EXPECT_EQ(spoofguard::sim::plant_process_noise(s.model, 0.0, false, Eigen::Vector3d(0, 0, 1), Eigen::Vector2d(2, 0.3)).norm(), 0);
}

// The starting covariance: the measured positions' variance, raised to the declared start error squared.
TEST(ChiSquareAnchor, StartingCovarianceCoversTheDeclaredStartError) {
  const sm::Scenario s = paper();
  spoofguard::sim::ChiSquareSettings settings;
  spoofguard::sim::AnchorErrors errors;
  errors.initial_position_error = 0.8;
  errors.initial_heading_error = 0.05;
  spoofguard::sim::ChiSquareDetector detector(s.model, Eigen::Vector2d(0.1, 0.1), settings, errors);
  detector.initialize(Eigen::Vector3d(1, 2, 0.3));
  EXPECT_DOUBLE_EQ(detector.covariance()(0, 0), 0.64);
  EXPECT_DOUBLE_EQ(detector.covariance()(1, 1), 0.64);
  EXPECT_DOUBLE_EQ(detector.covariance()(2, 2), 0.0025);
  // A start error below the measurement noise leaves the measurement's variance 0.1^2.
  errors.initial_position_error = 0.05;
  spoofguard::sim::ChiSquareDetector small(s.model, Eigen::Vector2d(0.1, 0.1), settings, errors);
  small.initialize(Eigen::Vector3d(1, 2, 0.3));
  EXPECT_DOUBLE_EQ(small.covariance()(0, 0), 0.01 + 0.0);
  // A declared noise std replaces the scenario's in R (and so in P_0's measured positions).
  settings.declared_noise_std = 0.3;
  spoofguard::sim::ChiSquareDetector declared(s.model, Eigen::Vector2d(0.1, 0.1), settings, errors);
  declared.initialize(Eigen::Vector3d(1, 2, 0.3));
  EXPECT_DOUBLE_EQ(declared.covariance()(0, 0), 0.09);
}

// A channel that is NaN is not measured: the update uses the finite rows, equal to the Kalman
// update written in the test; the windowed NIS and the CUSUM follow the reference's NIS.
TEST(ChiSquareAnchor, PerChannelNanUpdatesOnTheFiniteRowsAndTheCusumFollowsItsRecursion) {
  const sm::Scenario s = paper();
  ASSERT_EQ(s.model.m(), 2);
  const sm::OdometryError declared = odometry();
  spoofguard::sim::ChiSquareSettings settings;
  settings.window = 3;
  settings.cusum_drift = 0.4;
  settings.declared = spoofguard::sim::AnchorErrors{declared, 0.0};
  const Eigen::Vector2d noise_std(0.1, 0.3);
  // The scenario's odometry is ignored when the settings declare one.
  sm::OdometryError other;
  other.speed_noise_std = 5;
  spoofguard::sim::ChiSquareDetector detector(s.model, noise_std, settings, spoofguard::sim::AnchorErrors{other, 0.0});
  detector.initialize(Eigen::Vector3d(0.5, -0.2, 0.3));
  ReferenceFilter reference{detector.state(), detector.covariance()};
  const double qp = settings.process_noise_position, qh = settings.process_noise_heading;
  const Eigen::Matrix3d floor = Eigen::Vector3d(qp * qp, qp * qp, qh * qh).asDiagonal();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::deque<double> window;
  double cusum = 0;
  for (int k = 0; k < 40; ++k) {
    // Both channels, x only, y only, none, in turn; measurements off the state so NIS varies.
    Eigen::Vector2d y(0.5 + 0.2 * k + 0.3 * std::sin(k), -0.2 + 0.05 * k + 0.4 * std::cos(1.3 * k));
    if (k % 4 == 1) y(1) = nan;
    if (k % 4 == 2) y(0) = nan;
    if (k % 4 == 3) y = Eigen::Vector2d(nan, nan);
    const double v = 4.0 + 0.5 * std::sin(0.2 * k), delta = 0.1 * std::cos(0.3 * k);
    const double statistic = detector.step(y, Eigen::Vector2d(v, delta));
    reference.step(s.model.C, noise_std, y, v, delta, s.model.dt, s.model.vehicle.wheelbase, floor, declared);
    EXPECT_LT((detector.state() - reference.x).norm(), 1e-9) << k;
    EXPECT_LT((detector.covariance() - reference.P).norm(), 1e-9 * reference.P.norm()) << k;
    if (reference.channels > 0) {
      window.push_back(reference.nis);
      if (window.size() > 3) window.pop_front();
      cusum = std::max(0.0, cusum + reference.nis - reference.channels - settings.cusum_drift);
    }
    if (reference.channels > 0 && window.size() == 3) {
      EXPECT_NEAR(statistic, window[0] + window[1] + window[2], 1e-9 * (1 + statistic)) << k;
    } else {
      EXPECT_TRUE(std::isnan(statistic)) << k;
    }
    EXPECT_NEAR(detector.cusum(), cusum, 1e-9 * (1 + cusum)) << k;
  }
  EXPECT_GT(cusum, 0);  // the measurements run away from the model: the CUSUM is not trivially 0
}
