#pragma once
// The standard anchor for the attack alarm (docs/robustness.md): a chi-square detector on the
// measurement residual of an extended Kalman filter that corrects the position from the
// measurement, as a GNSS/odometry fusion filter does. It knows nothing of theta.
#include <Eigen/Dense>
#include <deque>
#include <optional>

#include "spoofguard/models/model.hpp"
#include "spoofguard/models/scenario.hpp"

namespace spoofguard::sim {

/// The declared errors the anchors' EKF takes its process noise from (docs/robustness.md, "The
/// anchors' process noise"): bounds, treated as standard deviations.
struct AnchorErrors {
  models::OdometryError odometry;  ///< the odometry error (odometry_process_noise)
  double wheelbase_error = 0;      ///< |e_l|, the plant's l = (1 + e_l) l (plant_process_noise)
  double initial_position_error = 0;  ///< [m] distance of the start estimate from the truth: P_0's position floor
  double initial_heading_error = 0;   ///< [rad] the same for the heading
};

/// Settings of the anchor detector (campaign file [chi_square], docs/robustness.md).
struct ChiSquareSettings {
  int window = 20;                           ///< W samples summed: S_k = sum of the last W NIS values
  double false_alarm_probability = 1e-6;     ///< per test, under the noise model: threshold = chi2 quantile(W m, 1 - p)
  /// [m] per step: the hand-set floor of the EKF's position process noise, added to
  /// odometry_process_noise and plant_process_noise; it keeps P positive definite at standstill and
  /// is a few percent of the derived variance in motion (docs/robustness.md).
  double process_noise_position = 1e-4;
  double process_noise_heading = 1e-5;       ///< [rad] per step, the same floor for the heading
  double measurement_noise_floor = 0.01;     ///< [m] smallest std used in R (a noise-free scenario still needs R > 0)
  /// The errors the process noise follows from; absent: the scenario's own. A campaign sets the
  /// bounds it declares (the largest |value| of each range).
  std::optional<AnchorErrors> declared;
  /// [m] the measurement noise std R follows from, every output; absent: the scenario's noise_std.
  /// A campaign sets the bound of its noise_std range (the sensor's specification, not the draw).
  std::optional<double> declared_noise_std;
  /// kappa of the CUSUM anchor, S_k = max(0, S_{k-1} + NIS_k - m_k - kappa), per sample
  /// (docs/robustness.md): its drift below the statistic's mean m_k under the noise model.
  double cusum_drift = 1.0;
};

/// The EKF's process noise per step from the odometry error (docs/robustness.md, "The anchors'
/// process noise"): to first order, x_{k+1} = x_k + f(x_k, u_meas - e_u) with the input error e_u
/// of covariance diag(speed_noise_std^2 + (speed_scale_error v)^2, steering_noise_std^2 +
/// steering_bias^2), so Q = G diag(...) G^T with G = df/du at (x, u_meas) =
/// dt [[cos phi, 0], [sin phi, 0], [tan delta / l, v / (l cos^2 delta)]] plus, in the position
/// rows, the across-track part (dt v / 2) G_3j n of each column (n = (-sin phi, cos phi): the plant
/// turns during the step, Euler's prediction does not).
Eigen::Matrix3d odometry_process_noise(const models::Model& model, const models::OdometryError& odometry,
                                       const Eigen::Vector3d& x, const Eigen::Vector2d& u);

/// The EKF's process noise per step from the plant (docs/robustness.md): the wheelbase error e_l
/// moves the heading by dt v tan(delta) / l * e_l (and the position across the track by dt v / 2
/// times that); a continuous plant (RK4) leaves Euler's straight step by the chord offset
/// (dt v)^2 kappa / 2 across the track, kappa = tan(delta) / l the curvature driven this step.
Eigen::Matrix3d plant_process_noise(const models::Model& model, double wheelbase_error, bool continuous_plant,
                                    const Eigen::Vector3d& x, const Eigen::Vector2d& u);

/// Upper quantile of the chi-square distribution: x with P(X > x) = p for X ~ chi2(dof).
/// Wilson-Hilferty cube-root normal approximation (relative error < 1e-3 for dof >= 10 and the
/// p of interest here; tests/verify/chi_square_detector_test.cpp checks it against printed tables).
double chi_square_upper_quantile(int dof, double p);

/// EKF on the discrete car-like model (4)-(6) with the measured inputs; each finite measurement
/// gives the normalized innovation squared NIS = nu^T S^-1 nu, nu = y - C x^-, S = C P C^T + R,
/// over the finite channels only (the Kalman update on the finite rows of C and R: a channel that
/// is NaN this step is simply not measured); the detector statistic is the sum of the last W NIS
/// values (samples without any finite channel are skipped), and the alarm is raised while it is
/// above the threshold (no persistence: the window already integrates). Beside it, the CUSUM of
/// the same NIS (ChiSquareSettings::cusum_drift).
class ChiSquareDetector {
 public:
  /// noise_std: per output (the scenario's, unless settings.declared_noise_std is set), floored at
  /// settings.measurement_noise_floor;
  /// errors: the scenario's own, used unless settings.declared is set; continuous_plant: the
  /// plant integrates (1) (RK4) rather than stepping (4)-(6).
  ChiSquareDetector(const models::Model& model, const Eigen::VectorXd& noise_std, const ChiSquareSettings& settings,
                    const AnchorErrors& errors = {}, bool continuous_plant = false);

  /// Starts at x0 with P_0 = diag of the larger of the measurement's variance (positions it
  /// measures), the declared start error squared and the process-noise floor.
  void initialize(const Eigen::VectorXd& x0);
  /// One step with y_k (may hold NaN) and the measured input u_k; returns the windowed statistic
  /// after this sample (NaN until the window has W samples).
  double step(const Eigen::VectorXd& y, const Eigen::Vector2d& u);
  double threshold() const { return threshold_; }
  /// The CUSUM statistic after the last step (0 before any finite sample).
  double cusum() const { return cusum_; }
  const Eigen::Vector3d& state() const { return x_; }
  const Eigen::Matrix3d& covariance() const { return P_; }

 private:
  const models::Model& model_;
  ChiSquareSettings settings_;
  Eigen::MatrixXd R_;
  AnchorErrors errors_;
  bool continuous_plant_ = false;
  Eigen::Matrix3d process_noise_floor_;
  Eigen::Vector3d x_;
  Eigen::Matrix3d P_;
  Eigen::VectorXi finite_rows_;  ///< step()'s buffer of the finite channels' indices (m entries)
  std::deque<double> window_;
  double sum_ = 0;
  double cusum_ = 0;
  double threshold_ = 0;
};

}  // namespace spoofguard::sim
