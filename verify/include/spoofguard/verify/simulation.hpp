#pragma once
// Closed-loop simulation of a scenario: plant, attacked measurements, the runtime observer (21) with
// the realizable attack update (22), the path-following controller (15)-(16) and the attack alarm.
#include <optional>
#include <string>
#include <vector>

#include "spoofguard/models/scenario.hpp"
#include "spoofguard/verify/gains_record.hpp"

namespace spoofguard::verify {

/// Whole-run figures (docs/simulation.md defines each one).
struct SimulationMetrics {
  double rmse_d = 0;                   ///< true cross-track error, whole run [m]
  double rmse_psi = 0;                 ///< true heading error, whole run [rad]
  std::vector<double> rmse_theta;      ///< per attack channel, theta - theta^, whole run [m]
  double max_abs_d_after_onset = 0;    ///< max |d| from the attack onset on (0 without attack) [m]
  std::optional<double> alarm_delay_s; ///< first alarm at or after onset, minus onset; none if never
  int false_alarm_steps = 0;           ///< steps with the alarm raised before the onset
  int steps = 0;
  int measurement_rejected_steps = 0;  ///< steps whose measurement was not finite (prediction only)
  bool path_end_reached = false;       ///< an open path ended before the scenario's duration
  double sim_wall_s = 0;               ///< wall time of the whole loop (plant + runtime + logging)
  double mean_step_ns = 0;             ///< mean wall time of one runtime step (project + control + observer + alarm)
};

/// The trajectory as columns of equal length; names follow the CSV header of docs/simulation.md.
struct SimulationResult {
  std::vector<std::string> column_names;
  std::vector<std::vector<double>> columns;
  std::vector<double> path_x, path_y;  ///< the path's waypoints, for figures
  SimulationMetrics metrics;

  const std::vector<double>& column(const std::string& name) const;
  std::size_t rows() const { return columns.empty() ? 0 : columns.front().size(); }
};

/// Runs the scenario with the given candidate gains. Throws models::InputError for what the
/// simulator cannot run (a model kind other than car_like, unsupported sizes) and
/// models::NumericalError when the gains cannot be turned into observer matrices.
SimulationResult simulate(const models::Scenario& scenario, const GainsRecord& gains);

}  // namespace spoofguard::verify
