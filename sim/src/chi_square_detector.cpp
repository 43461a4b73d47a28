#include "spoofguard/sim/chi_square_detector.hpp"

#include <cmath>
#include <cstddef>
#include <limits>
#include <string>

#include "spoofguard/common/error.hpp"
#include "spoofguard/common/number_text.hpp"
#include "spoofguard/runtime/car_like.hpp"

namespace spoofguard::sim {

namespace {

/// z with P(Z > z) = p for a standard normal Z, by bisection on erfc (monotone; 200 halvings
/// reach the double resolution on [-40, 40]).
double normal_upper_quantile(double p) {
  double lo = -40, hi = 40;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (0.5 * std::erfc(mid / std::sqrt(2.0)) > p) lo = mid; else hi = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

double chi_square_upper_quantile(int dof, double p) {
  // The campaign file checks the window and the false-alarm probability: anything else is a bug.
  if (dof < 1 || !(p > 0 && p < 1)) {
    throw common::InternalError("sim/chi_square_detector: chi_square_upper_quantile needs dof >= 1 and 0 < p < 1, got dof " +
                                std::to_string(dof) + ", p " + common::text::exact(p));
  }
  // Wilson-Hilferty: (X / k)^(1/3) is close to normal with mean 1 - 2/(9k), variance 2/(9k).
  const double k = dof;
  const double c = 2.0 / (9.0 * k);
  const double cube = 1.0 - c + normal_upper_quantile(p) * std::sqrt(c);
  return k * cube * cube * cube;
}

namespace {

/// The across-track unit vector n = (-sin phi, cos phi) of the heading phi.
Eigen::Vector2d across_track(double phi) { return Eigen::Vector2d(-std::sin(phi), std::cos(phi)); }

/// A column of the input-error sensitivity: an error that moves the heading by h over the step
/// also moves the position across the track by (dt v / 2) h (the plant turns during the step,
/// Euler's prediction does not), besides its along-heading part `along`.
Eigen::Vector3d error_column(double along, double heading_change, double dt, double v, double phi) {
  const Eigen::Vector2d position = along * Eigen::Vector2d(std::cos(phi), std::sin(phi)) +
                                   0.5 * dt * v * heading_change * across_track(phi);
  return Eigen::Vector3d(position(0), position(1), heading_change);
}

}  // namespace

Eigen::Matrix3d odometry_process_noise(const models::Model& model, const models::OdometryError& odometry,
                                       const Eigen::Vector3d& x, const Eigen::Vector2d& u) {
  const double dt = model.dt, l = model.vehicle.wheelbase, v = u(0), delta = u(1);
  const double cos_delta = std::cos(delta);
  Eigen::Matrix<double, 3, 2> G;
  G.col(0) = error_column(dt, dt * std::tan(delta) / l, dt, v, x(2));
  G.col(1) = error_column(0.0, dt * v / (l * cos_delta * cos_delta), dt, v, x(2));
  const double speed_error = odometry.speed_scale_error * v;
  const Eigen::Vector2d input_variance(odometry.speed_noise_std * odometry.speed_noise_std + speed_error * speed_error,
                                       odometry.steering_noise_std * odometry.steering_noise_std +
                                           odometry.steering_bias * odometry.steering_bias);
  return G * input_variance.asDiagonal() * G.transpose();
}

Eigen::Matrix3d plant_process_noise(const models::Model& model, double wheelbase_error, bool continuous_plant,
                                    const Eigen::Vector3d& x, const Eigen::Vector2d& u) {
  const double dt = model.dt, l = model.vehicle.wheelbase, v = u(0), curvature = std::tan(u(1)) / l;
  // The plant's l = (1 + e) l turns at v tan(delta) / ((1 + e) l) = (1 - e) v tan(delta) / l to first order.
  const Eigen::Vector3d wheelbase = error_column(0.0, dt * v * curvature * wheelbase_error, dt, v, x(2));
  Eigen::Matrix3d Q = wheelbase * wheelbase.transpose();
  if (continuous_plant) {
    // Euler against the integrated arc: the chord of an arc of length dt v and curvature kappa
    // leaves the straight step by (dt v)^2 kappa / 2 across the track.
    const Eigen::Vector2d chord = 0.5 * dt * v * dt * v * curvature * across_track(x(2));
    Q.topLeftCorner<2, 2>() += chord * chord.transpose();
  }
  return Q;
}

ChiSquareDetector::ChiSquareDetector(const models::Model& model, const Eigen::VectorXd& noise_std,
                                     const ChiSquareSettings& settings, const AnchorErrors& errors, bool continuous_plant)
    : model_(model), settings_(settings), errors_(settings.declared.value_or(errors)), continuous_plant_(continuous_plant) {
  if (model.n() != 3) {
    throw common::InternalError("sim/chi_square_detector: the EKF runs car_like models (3 states) only, got n = " +
                                std::to_string(model.n()));
  }
  const Eigen::Index m = model.m();
  R_ = Eigen::MatrixXd::Zero(m, m);
  for (Eigen::Index i = 0; i < m; ++i) {
    const double s = std::max(settings.declared_noise_std.value_or(noise_std(i)), settings.measurement_noise_floor);
    R_(i, i) = s * s;
  }
  const double qp = settings.process_noise_position, qh = settings.process_noise_heading;
  process_noise_floor_ = Eigen::Vector3d(qp * qp, qp * qp, qh * qh).asDiagonal();
  finite_rows_ = Eigen::VectorXi::Zero(m);
  threshold_ = chi_square_upper_quantile(settings.window * static_cast<int>(m), settings.false_alarm_probability);
  x_.setZero();
  P_.setZero();
}

void ChiSquareDetector::initialize(const Eigen::VectorXd& x0) {
  x_ = x0;
  // The start is known as well as the observer's (docs/robustness.md): the first measurement's
  // noise, or the declared start error if that is larger.
  P_ = process_noise_floor_;
  for (Eigen::Index i = 0; i < model_.m(); ++i) {
    for (int j = 0; j < 3; ++j) {
      if (model_.C(i, j) != 0) P_(j, j) = std::max(P_(j, j), R_(i, i));
    }
  }
  const double e0 = errors_.initial_position_error, eh = errors_.initial_heading_error;
  for (int j = 0; j < 2; ++j) P_(j, j) = std::max(P_(j, j), e0 * e0);
  P_(2, 2) = std::max(P_(2, 2), eh * eh);
  window_.clear();
  sum_ = 0;
  cusum_ = 0;
}

double ChiSquareDetector::step(const Eigen::VectorXd& y, const Eigen::Vector2d& u) {
  double statistic = std::numeric_limits<double>::quiet_NaN();
  // The finite channels' indices, in a buffer of the model's size (the update's matrices below are
  // still sized per step: this is the simulator's anchor, not firmware).
  if (y.size() != finite_rows_.size()) {
    throw common::InternalError("chi-square anchor: a measurement of " + std::to_string(y.size()) +
                                " channels for a model of " + std::to_string(finite_rows_.size()));
  }
  Eigen::VectorXi& rows = finite_rows_;
  Eigen::Index mk = 0;
  for (Eigen::Index i = 0; i < y.size(); ++i) {
    if (std::isfinite(y(i))) rows(mk++) = static_cast<int>(i);
  }
  if (mk > 0) {
    // The Kalman update on the finite rows only (a NaN channel is not measured this step).
    Eigen::MatrixXd C(mk, 3), R = Eigen::MatrixXd::Zero(mk, mk);
    Eigen::VectorXd innovation(mk);
    for (Eigen::Index r = 0; r < mk; ++r) {
      const Eigen::Index i = rows(r);
      C.row(r) = model_.C.row(i);
      R(r, r) = R_(i, i);
      innovation(r) = y(i) - model_.C.row(i).dot(x_);
    }
    const Eigen::MatrixXd S = C * P_ * C.transpose() + R;
    const Eigen::LDLT<Eigen::MatrixXd> S_factor(S);
    const double nis = innovation.dot(S_factor.solve(innovation));
    const Eigen::MatrixXd gain = P_ * C.transpose() * S_factor.solve(Eigen::MatrixXd::Identity(mk, mk));
    x_ += gain * innovation;
    P_ = (Eigen::Matrix3d::Identity() - gain * C) * P_;
    window_.push_back(nis);
    sum_ += nis;
    if (static_cast<int>(window_.size()) > settings_.window) {
      sum_ -= window_.front();
      window_.pop_front();
    }
    if (static_cast<int>(window_.size()) == settings_.window) statistic = sum_;
    // One-sided CUSUM on NIS - m_k: E[NIS_k] = m_k under the noise model, kappa below that.
    cusum_ = std::max(0.0, cusum_ + nis - static_cast<double>(mk) - settings_.cusum_drift);
  }
  // Prediction with (4)-(6) (errata: v/l) and its Jacobian, both from runtime/car_like.hpp; the
  // process noise of the odometry error, the wheelbase error and Euler's discretization at the
  // prior state and the measured input.
  const Eigen::Matrix3d process_noise = process_noise_floor_ + odometry_process_noise(model_, errors_.odometry, x_, u) +
                                        plant_process_noise(model_, errors_.wheelbase_error, continuous_plant_, x_, u);
  const runtime::CarLikeDynamics<double> car(model_.dt, model_.vehicle.wheelbase);
  const runtime::CarLikeDynamics<double>::State state{x_(0), x_(1), x_(2)};
  const runtime::CarLikeDynamics<double>::Input input{u(0), u(1)};
  const runtime::CarLikeDynamics<double>::Jacobian jacobian = car.jacobian(state, input);
  Eigen::Matrix3d F;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) F(i, j) = jacobian[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
  }
  const runtime::CarLikeDynamics<double>::State next = car.step(state, input);
  x_ = Eigen::Vector3d(next[0], next[1], next[2]);
  P_ = F * P_ * F.transpose() + process_noise;
  return statistic;
}

}  // namespace spoofguard::sim
