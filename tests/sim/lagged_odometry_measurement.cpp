// What the old firmware call sequence cost (docs/robustness.md, "Causal odometry: what changed"):
// the old sequence tick(y_k, u^meas over [k-1, k]) stepped the observer at once with y_k and the
// odometry of the interval before, a tick late; the odometry tick steps over [k-1, k] with y_{k-1}
// and that interval's odometry, deferred by a tick. Both run here as firmware runs ControlLoop
// (tests/sim/firmware_loop.hpp), beside spoofguard-sim; the odometry tick must equal the simulator
// bit for bit on every run (exit 1 otherwise), the lagged one is the measurement.
//
//   sim_lagged_odometry_measurement --campaign FILE [--runs N]   runs 0..N-1 of a campaign (no replay family)
//   sim_lagged_odometry_measurement --scenarios                  every shipped scenario with 1 % odometry error
//
// Prints a markdown table; exit 0, 1 (the simulator and the odometry tick differ), 2 (usage, bad input).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "firmware_loop.hpp"
#include "spoofguard/campaign/campaign.hpp"
#include "spoofguard/models/campaign.hpp"
#include "spoofguard/sim/simulation.hpp"

namespace {

namespace fs = std::filesystem;
namespace sm = spoofguard::models;
namespace ts = spoofguard::test_support;

/// The alarm figures of one run, from its logged columns (docs/robustness.md definitions).
struct RunFigures {
  std::optional<double> first_false_alarm_s, alarm_delay_s;
  double exposure_s = 0;  ///< attack-free time watched before the first false alarm (or the onset, or the end)
  double rmse_theta = 0;  ///< RMS over the run of |theta - theta^|
  double rmse_d = 0;
};

template <typename Log>
RunFigures figures_of(const Log& log, const std::vector<std::string>& names, const sm::Scenario& s) {
  auto column = [&](const std::string& name) -> const std::vector<double>& {
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (names[i] == name) return log.columns[i];
    }
    throw std::runtime_error("no column " + name);
  };
  RunFigures f;
  const double onset = s.attack_onset();
  const std::vector<double>& t = column("t");
  const std::vector<double>& alarm = column("alarm");
  const std::vector<double>& d = column("d");
  double sum_theta2 = 0, sum_d2 = 0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (alarm[k] != 0) {
      if (t[k] < onset && !f.first_false_alarm_s) f.first_false_alarm_s = t[k];
      if (t[k] >= onset && !f.alarm_delay_s) f.alarm_delay_s = t[k] - onset;
    }
    for (int j = 1; j <= s.model.q(); ++j) {
      const double error = column("theta" + std::to_string(j))[k] - column("theta" + std::to_string(j) + "_hat")[k];
      sum_theta2 += error * error;
    }
    sum_d2 += d[k] * d[k];
  }
  const double steps = static_cast<double>(t.size());
  f.rmse_theta = std::sqrt(sum_theta2 / steps);
  f.rmse_d = std::sqrt(sum_d2 / steps);
  const double watched = std::min(onset, (steps - 1) * s.model.dt);
  f.exposure_s = f.first_false_alarm_s ? *f.first_false_alarm_s : watched;
  return f;
}

double median(std::vector<double> values) {
  if (values.empty()) return std::nan("");
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

struct Summary {
  std::vector<RunFigures> runs;
  void print_row(const char* label) const {
    int false_alarms = 0;
    double exposure = 0;
    std::vector<double> first, rmse_theta, rmse_d;
    for (const RunFigures& f : runs) {
      exposure += f.exposure_s;
      if (f.first_false_alarm_s) ++false_alarms, first.push_back(*f.first_false_alarm_s);
      rmse_theta.push_back(f.rmse_theta);
      rmse_d.push_back(f.rmse_d);
    }
    std::printf("| %s | %d of %zu | %.1f | %.2f | %.4f | %.4f |\n", label, false_alarms, runs.size(),
                false_alarms ? exposure / false_alarms : std::nan(""), median(first), median(rmse_theta), median(rmse_d));
  }
};

bool same_bits(const std::vector<std::vector<double>>& a, const std::vector<std::vector<double>>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t c = 0; c < a.size(); ++c) {
    if (a[c].size() != b[c].size()) return false;
    if (!a[c].empty() && std::memcmp(a[c].data(), b[c].data(), a[c].size() * sizeof(double)) != 0) return false;
  }
  return true;
}

/// Runs s three ways; false when the simulator and the odometry tick differ.
bool measure(const sm::Scenario& s, const sm::GainsRecord& gains, Summary& shipping, Summary& lagged) {
  if (std::isfinite(s.replay_start) || s.attack_update != sm::AttackUpdate::kRealizable) {
    throw std::runtime_error(s.name + ": the firmware loop runs the realizable (22) without replay");
  }
  const spoofguard::sim::SimulationResult sim = spoofguard::sim::simulate(s, gains);
  const ts::FirmwareLog interval = ts::firmware_loop(s, gains, ts::OdometryTiming::kInterval);
  const ts::FirmwareLog late = ts::firmware_loop(s, gains, ts::OdometryTiming::kLagged);
  if (interval.names != sim.column_names || !same_bits(interval.columns, sim.columns)) {
    std::fprintf(stderr, "sim_lagged_odometry_measurement: %s: the odometry tick differs from the simulator\n",
                 s.name.c_str());
    return false;
  }
  shipping.runs.push_back(figures_of(sim, sim.column_names, s));
  lagged.runs.push_back(figures_of(late, late.names, s));
  return true;
}

void print_header(const std::string& what) {
  std::printf("%s\n\n", what.c_str());
  std::printf("| observer step | runs with a false alarm | mean time to a false alarm [s] | median first false alarm [s] "
              "| median rmse theta [m] | median rmse d [m] |\n|---|---|---|---|---|---|\n");
}

int run_campaign(const fs::path& file, int runs) {
  const sm::Campaign campaign = sm::load_campaign(file);
  const sm::GainsRecord base = sm::load_gains_record(campaign.base.gains_file, campaign.base.model);
  Summary shipping, lagged;
  const int count = runs > 0 ? std::min(runs, campaign.runs) : campaign.runs;
  bool equal = true;
  for (int index = 0; index < count; ++index) {
    const spoofguard::campaign::RunSetup setup = spoofguard::campaign::draw_run(campaign, index);
    const sm::Scenario scenario = spoofguard::campaign::scenario_for(campaign, setup);
    equal = measure(scenario, spoofguard::campaign::gains_for(base, setup.q), shipping, lagged) && equal;
  }
  print_header(file.filename().string() + ", runs 0.." + std::to_string(count - 1) + ", the model's alarm");
  shipping.print_row("odometry tick: deferred, interval [k, k+1] (= spoofguard-sim)");
  lagged.print_row("old sequence: at once, odometry of [k-1, k]");
  return equal ? 0 : 1;
}

int run_scenarios() {
  const std::vector<fs::path> files = ts::shipped_scenarios();
  bool equal = true;
  std::printf("| scenario + 1 %% odometry error | observer step | rmse d [m] | rmse theta [m] | alarm delay [s] | first false alarm [s] |\n"
              "|---|---|---|---|---|---|\n");
  for (const fs::path& file : files) {
    sm::Scenario s = sm::load_scenario(file);
    s.odometry.speed_scale_error = 0.01;
    s.odometry.speed_noise_std = 0.01;
    s.odometry.steering_bias = 0.001;
    s.odometry.steering_noise_std = 0.002;
    Summary shipping, lagged;
    equal = measure(s, ts::scenario_gains(s), shipping, lagged) && equal;
    auto cell = [](const std::optional<double>& value) { return value ? std::to_string(*value).substr(0, 6) : std::string("none"); };
    for (const auto& [label, summary] : {std::pair{"odometry tick", &shipping}, std::pair{"old, lagged", &lagged}}) {
      const RunFigures& f = summary->runs.front();
      std::printf("| %s | %s | %.4f | %.4f | %s | %s |\n", s.name.c_str(), label, f.rmse_d, f.rmse_theta,
                  cell(f.alarm_delay_s).c_str(), cell(f.first_false_alarm_s).c_str());
    }
  }
  return equal ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    if (argc == 2 && std::strcmp(argv[1], "--scenarios") == 0) return run_scenarios();
    const bool with_runs = argc == 5 && std::strcmp(argv[3], "--runs") == 0;
    if ((argc == 3 || with_runs) && std::strcmp(argv[1], "--campaign") == 0) {
      return run_campaign(argv[2], with_runs ? std::stoi(argv[4]) : 0);
    }
    std::fprintf(stderr, "usage: sim_lagged_odometry_measurement --campaign FILE [--runs N] | --scenarios\n");
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sim_lagged_odometry_measurement: %s\n", e.what());
    return 2;
  }
}
