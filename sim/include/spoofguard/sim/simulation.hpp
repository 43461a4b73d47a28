#pragma once
// Closed-loop simulation of a scenario: plant, attacked measurements, the runtime observer (21) with
// the realizable attack update (22), the path-following controller (15)-(16) and the attack alarm.
#include <optional>
#include <string>
#include <vector>

#include "spoofguard/models/scenario.hpp"
#include "spoofguard/runtime/gains.hpp"
#include "spoofguard/sim/chi_square_detector.hpp"
#include "spoofguard/models/gains_record.hpp"

namespace spoofguard::sim {

/// Whole-run figures (docs/simulation.md defines each one).
struct SimulationMetrics {
  double rmse_d = 0;                   ///< true cross-track error, whole run [m]
  double rmse_psi = 0;                 ///< true heading error, whole run [rad]
  std::vector<double> rmse_theta;      ///< per attack channel, theta - theta^, whole run [m]
  double max_abs_d_after_onset = 0;    ///< max |d| from the attack onset on (0 without attack) [m]
  std::optional<double> alarm_delay_s; ///< first alarm at or after onset, minus onset; none if never
  int false_alarm_steps = 0;           ///< steps with the alarm raised before the onset
  std::optional<double> first_false_alarm_s;  ///< time of the first step raised before the onset; none if never
  std::optional<double> chi_square_delay_s;   ///< the anchor detector (chi_square_detector.hpp): first alarm at or after onset, minus onset
  std::optional<double> chi_square_first_false_alarm_s;  ///< the anchor's first alarm before the onset
  int steps = 0;
  int measurement_rejected_steps = 0;  ///< steps whose measurement was not finite (prediction only)
  bool path_end_reached = false;       ///< an open path ended before the scenario's duration
  double sim_wall_s = 0;               ///< wall time of the whole loop (plant + runtime + logging)
  double mean_step_ns = 0;             ///< mean wall time of one runtime step (project + control + observer + alarm)
};

/// What a run records beside its metrics.
struct SimulationOptions {
  bool record_trajectory = true;        ///< false: metrics only (campaigns; the columns stay empty)
  bool record_detector_trace = false;   ///< per-step |theta^| and the anchor's statistic (calibration; needs the anchor)
  bool run_chi_square = false;          ///< run the chi-square anchor beside the observer (campaigns; an EKF per step)
  ChiSquareSettings chi_square;         ///< its settings

  /// Throws common::InvalidOption naming the field: a detector trace without the anchor, a
  /// chi_square window < 1, a false-alarm probability outside (0, 1), a negative or
  /// non-finite process noise or CUSUM drift, a measurement noise floor not > 0.
  /// simulate() calls it before any work.
  void validate() const;
};

/// Per-step detector inputs, for choosing thresholds after the fact (spoofguard-sim --calibrate).
struct DetectorTrace {
  std::vector<double> theta_hat_norm;   ///< |theta^_k|, the alarm's input (Euclidean norm)
  std::vector<double> chi_square;       ///< the anchor's windowed NIS after sample k (NaN while undefined)
  double chi_square_threshold = 0;      ///< the anchor's threshold from its settings
  std::vector<double> cusum;            ///< the CUSUM anchor's statistic after sample k
};

/// The trajectory as columns of equal length; names follow the CSV header of docs/simulation.md.
struct SimulationResult {
  std::vector<std::string> column_names;
  std::vector<std::vector<double>> columns;
  std::vector<double> path_x, path_y;  ///< the path's waypoints, for figures
  SimulationMetrics metrics;
  DetectorTrace trace;  ///< filled only with SimulationOptions::record_detector_trace

  const std::vector<double>& column(const std::string& name) const;
  std::size_t rows() const { return columns.empty() ? 0 : columns.front().size(); }
};

/// Runs the scenario with the given candidate gains. Throws common::InvalidOption for options that
/// fail SimulationOptions::validate(), common::InputError for what the
/// simulator cannot run (a model kind other than car_like, unsupported sizes) and
/// common::NumericalError when the gains cannot be turned into observer matrices.
SimulationResult simulate(const models::Scenario& scenario, const models::GainsRecord& gains,
                          const SimulationOptions& options = {});

/// Runs the scenario with gains that are ready for the runtime, e.g. the kGains<double> of a
/// generated gains header (spoofguard::gains::<model name>), exactly as firmware holds them. The
/// record overload above builds the same aggregate from K, L, Q, so both give the same run for the
/// same gains. Instantiated for M, Q in 1..3 (a car-like vehicle, N = 3). Throws common::InputError
/// when the scenario's model is not car_like, its outputs or attack channels are not M and Q, or
/// the model data the gains carry (dt, A, C, Phi, A_ft, vehicle, controller, alarm) differ from the
/// scenario's model (gains generated from another model); the caller checks provenance (the
/// model's SHA-256) if it wants the stronger guarantee.
template <int M, int Q>
SimulationResult simulate(const models::Scenario& scenario, const runtime::Gains<double, 3, M, Q>& gains,
                          const SimulationOptions& options = {});

}  // namespace spoofguard::sim
