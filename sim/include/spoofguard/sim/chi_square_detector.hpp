#pragma once
// The standard anchor for the attack alarm (docs/robustness.md): a chi-square detector on the
// measurement residual of an extended Kalman filter that corrects the position from the
// measurement, as a GNSS/odometry fusion filter does. It knows nothing of theta.
#include <Eigen/Dense>
#include <deque>

#include "spoofguard/models/model.hpp"

namespace spoofguard::sim {

/// Settings of the anchor detector (campaign file [chi_square], docs/robustness.md).
struct ChiSquareSettings {
  int window = 20;                           ///< W samples summed: S_k = sum of the last W NIS values
  double false_alarm_probability = 1e-6;     ///< per test, under the noise model: threshold = chi2 quantile(W m, 1 - p)
  double process_noise_position = 0.02;      ///< [m] per step, std of the EKF's position process noise
  double process_noise_heading = 0.005;      ///< [rad] per step
  double measurement_noise_floor = 0.01;     ///< [m] smallest std used in R (a noise-free scenario still needs R > 0)
};

/// Upper quantile of the chi-square distribution: x with P(X > x) = p for X ~ chi2(dof).
/// Wilson-Hilferty cube-root normal approximation (relative error < 1e-3 for dof >= 10 and the
/// p of interest here; tests/verify/chi_square_detector_test.cpp checks it against printed tables).
double chi_square_upper_quantile(int dof, double p);

/// EKF on the discrete car-like model (4)-(6) with the measured inputs; each finite measurement
/// gives the normalized innovation squared NIS = nu^T S^-1 nu, nu = y - C x^-, S = C P C^T + R;
/// the detector statistic is the sum of the last W NIS values (samples without a finite measurement
/// are skipped), and the alarm is raised while it is above the threshold (no persistence: the
/// window already integrates).
class ChiSquareDetector {
 public:
  /// noise_std: per output (the scenario's), floored at settings.measurement_noise_floor.
  ChiSquareDetector(const models::Model& model, const Eigen::VectorXd& noise_std, const ChiSquareSettings& settings);

  void initialize(const Eigen::VectorXd& x0);
  /// One step with y_k (may hold NaN) and the measured input u_k; returns the windowed statistic
  /// after this sample (NaN until the window has W samples).
  double step(const Eigen::VectorXd& y, const Eigen::Vector2d& u);
  double threshold() const { return threshold_; }
  const Eigen::Vector3d& state() const { return x_; }

 private:
  const models::Model& model_;
  ChiSquareSettings settings_;
  Eigen::MatrixXd R_;
  Eigen::Matrix3d process_noise_;
  Eigen::Vector3d x_;
  Eigen::Matrix3d P_;
  std::deque<double> window_;
  double sum_ = 0;
  double threshold_ = 0;
};

}  // namespace spoofguard::sim
