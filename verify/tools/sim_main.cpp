// spoofguard-sim: closed-loop simulation of a scenario file (docs/simulation.md).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>
#include <string>

#include "spoofguard/models/input_error.hpp"
#include "spoofguard/models/scenario.hpp"
#include "spoofguard/verify/gains_record.hpp"
#include "spoofguard/verify/simulation.hpp"
#include "spoofguard/verify/atomic_write.hpp"
#include "spoofguard/verify/simulation_output.hpp"

namespace {

constexpr const char* kVersion = "spoofguard-sim 0.1.0";

void print_metrics(const spoofguard::verify::SimulationResult& result, const std::string& name) {
  const auto& m = result.metrics;
  std::printf("%-28s %s\n", "scenario", name.c_str());
  std::printf("%-28s %.4f m\n", "rmse_d", m.rmse_d);
  std::printf("%-28s %.4f rad\n", "rmse_psi", m.rmse_psi);
  for (std::size_t i = 0; i < m.rmse_theta.size(); ++i) {
    std::printf("%-28s %.4f m\n", ("rmse_theta" + std::to_string(i + 1)).c_str(), m.rmse_theta[i]);
  }
  std::printf("%-28s %.3f m\n", "max_abs_d_after_onset", m.max_abs_d_after_onset);
  if (m.alarm_delay_s) {
    std::printf("%-28s %.2f s\n", "alarm_delay_s", *m.alarm_delay_s);
  } else {
    std::printf("%-28s %s\n", "alarm_delay_s", "never raised");
  }
  std::printf("%-28s %d\n", "false_alarm_steps", m.false_alarm_steps);
  std::printf("%-28s %d%s\n", "steps", m.steps, m.path_end_reached ? " (path end reached)" : "");
  std::printf("%-28s %.3f s\n", "sim_wall_s", m.sim_wall_s);
  std::printf("%-28s %.0f ns\n", "mean_step_ns", m.mean_step_ns);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "spoofguard-sim: closed-loop simulation of the observer (21) with the realizable attack "
      "update (22) and the path-following controller (15)-(16).\nWrites DIR/trajectory.csv, "
      "DIR/metrics.json, DIR/path.png and DIR/attack.png.\nExit 0: done; 2: bad input."};
  std::string scenario_file;
  std::string gains_file;
  std::string out_dir;
  bool quiet = false;
  bool no_figures = false;
  app.add_option("scenario", scenario_file, "scenario file (TOML)")->required();
  app.add_option("--gains", gains_file, "gains record (JSON); default: the one the scenario names");
  app.add_option("--out", out_dir, "output directory")->required();
  app.add_flag("--quiet", quiet, "print nothing but errors");
  app.add_flag("--no-figures", no_figures, "skip path.png and attack.png");
  app.set_version_flag("--version", kVersion);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    const int code = app.exit(error);
    return code == 0 ? 0 : 2;
  }

  namespace sv = spoofguard::verify;
  try {
    const spoofguard::models::Scenario scenario = spoofguard::models::load_scenario(scenario_file);
    const std::filesystem::path record_file = gains_file.empty() ? scenario.gains_file : std::filesystem::path(gains_file);
    if (record_file.empty()) {
      throw spoofguard::models::InputError(scenario_file, "scenario.gains",
                                           "expected a gains record (here or with --gains)");
    }
    const sv::GainsRecord gains = sv::load_gains_record(record_file, scenario.model);
    const sv::SimulationResult result = sv::simulate(scenario, gains);

    // Everything is validated and computed: only now touch the output directory.
    const std::filesystem::path dir(out_dir);
    std::filesystem::create_directories(dir);
    sv::write_file_atomically(dir / "trajectory.csv", sv::trajectory_csv(result));
    sv::write_file_atomically(dir / "metrics.json", sv::metrics_json(result, scenario.name));
    std::string figures_note;
    if (!no_figures) {
      const sv::FigureOutcome figures = sv::draw_figures(result, dir, scenario.name);
      figures_note = figures.drawn ? "path.png, attack.png" : "no figures: " + figures.reason;
    }
    if (!quiet) {
      print_metrics(result, scenario.name);
      std::printf("wrote %s: trajectory.csv, metrics.json%s%s\n", dir.string().c_str(),
                  figures_note.empty() ? "" : "; ", figures_note.c_str());
    }
    return 0;
  } catch (const spoofguard::models::InputError& error) {
    std::fprintf(stderr, "spoofguard-sim: %s\n", error.what());
  } catch (const spoofguard::models::NumericalError& error) {
    std::fprintf(stderr, "spoofguard-sim: numerical error: %s\n", error.what());
  } catch (const std::filesystem::filesystem_error& error) {
    std::fprintf(stderr, "spoofguard-sim: %s\n", error.what());
  }
  return 2;
}
