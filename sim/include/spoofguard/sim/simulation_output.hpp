#pragma once
// What spoofguard-sim writes: trajectory.csv, metrics.json, path.png, attack.png.
#include <filesystem>
#include <string>

#include "spoofguard/sim/simulation.hpp"

namespace spoofguard::sim {

/// CSV with the header of docs/simulation.md, one row per step, 17 significant digits.
std::string trajectory_csv(const SimulationResult& result);
/// path.csv: the path's waypoints "x,y", 17 significant digits (a replay rebuilds the very path).
std::string path_csv(const SimulationResult& result);
/// metrics.json: the SimulationMetrics fields (rmse_theta1, rmse_theta2, ...), plus scenario name.
std::string metrics_json(const SimulationResult& result, const std::string& scenario_name);

struct FigureOutcome {
  bool drawn = false;
  std::string reason;  ///< why there are no figures, when drawn is false
};
/// path.png (path, true and measured trajectory: Fig. 2/3) and attack.png (theta and theta^ per
/// channel: Fig. 4) with gnuplot's pngcairo terminal, from dir/trajectory.csv and dir/path.csv.
/// Draws nothing when gnuplot is missing or fails (the outcome says why) and then leaves no
/// figure files behind; figures of an earlier run into the same folder are removed first.
FigureOutcome draw_figures(const SimulationResult& result, const std::filesystem::path& dir,
                           const std::string& title);
/// Removes path.png, attack.png and their inputs (path.csv, figures.gp) from dir, if present.
void remove_figures(const std::filesystem::path& dir);

}  // namespace spoofguard::sim
