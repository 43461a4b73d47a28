#pragma once
// The firmware's call sequence around a simulated car, written here as the second route to
// spoofguard-sim's numbers (tests/sim/control_loop_equivalence_test.cpp) and as the measurement of
// what the old, lagged sequence costs (tests/sim/lagged_odometry_measurement.cpp). It calls
// runtime::ControlLoop, the plant models::plant_step and the disturbance draws sim::Disturbances,
// never the simulator's step code. Realizable (22), no replay of outputs.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "spoofguard/models/gains_record.hpp"
#include "spoofguard/models/plant.hpp"
#include "spoofguard/models/runtime_gains.hpp"
#include "spoofguard/models/scenario.hpp"
#include "spoofguard/runtime/control_loop.hpp"
#include "spoofguard/sim/disturbances.hpp"

namespace spoofguard::test_support {

/// When the firmware's observer step gets its odometry.
enum class OdometryTiming {
  kInterval,  ///< the odometry tick: the step over [k-1, k] at tick k, with y_{k-1} and that interval's odometry
  kLagged,    ///< the old sequence: decide, then step at once with y_k and the odometry of [k-1, k]
};

/// The trajectory columns in the simulator's order (docs/simulation.md).
struct FirmwareLog {
  std::vector<std::string> names;
  std::vector<std::vector<double>> columns;
  std::size_t next = 0;
  void push(double value) { columns[next++].push_back(value); }
  void end_row() { next = 0; }
  std::size_t rows() const { return columns.empty() ? 0 : columns.front().size(); }
  const std::vector<double>& column(const std::string& name) const {
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (names[i] == name) return columns[i];
    }
    static const std::vector<double> none;
    return none;
  }
};

inline std::vector<std::string> trajectory_column_names(int outputs, int attacks) {
  std::vector<std::string> names{"t", "x", "y", "phi"};
  for (int i = 1; i <= outputs; ++i) names.push_back("y" + std::to_string(i));
  for (const char* name : {"x_hat", "y_hat", "phi_hat"}) names.emplace_back(name);
  for (int i = 1; i <= outputs; ++i) names.push_back("w" + std::to_string(i));
  for (int i = 1; i <= outputs; ++i) names.push_back("w" + std::to_string(i) + "_hat");
  for (int i = 1; i <= attacks; ++i) names.push_back("theta" + std::to_string(i));
  for (int i = 1; i <= attacks; ++i) names.push_back("theta" + std::to_string(i) + "_hat");
  for (const char* name : {"d", "psi", "d_fb", "psi_fb", "v", "delta", "alarm"}) names.emplace_back(name);
  return names;
}

constexpr std::size_t kFirmwareLoopPathCapacity = 1 << 15;  // the simulator's

/// Runs scenario s (realizable (22), no replay) with the gains of `record` as a firmware runs
/// ControlLoop, the odometry at `timing`; the log is in the simulator's column order. Returns an
/// empty log when start() refuses y_0.
template <int M, int Q>
FirmwareLog firmware_loop(const models::Scenario& s, const models::GainsRecord& record, OdometryTiming timing) {
  namespace rt = spoofguard::runtime;
  constexpr std::size_t kCapacity = kFirmwareLoopPathCapacity;
  const models::Model& model = s.model;
  const auto gains = models::make_runtime_gains<double, 3, M, Q>(
      model, models::derive_observer_matrices(model, record.K, record.L, record.Q));
  auto path = std::make_unique<rt::Path<double, kCapacity>>(s.path.closed);
  for (const auto& p : s.path.waypoints) path->push_back(p.x(), p.y());
  rt::ControlLoop<double, 3, M, Q, kCapacity> loop(gains, *path);
  rt::PathTracker<double, kCapacity> truth_tracker(*path);
  sim::Disturbances disturbances(s);
  Eigen::MatrixXd c_plus(3, M);  // C^+ of the runtime gains, for measurement feedback
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < M; ++j) c_plus(i, j) = gains.initial_state_map[i][j];
  }

  const std::vector<std::string> names = trajectory_column_names(M, Q);
  FirmwareLog log{names, std::vector<std::vector<double>>(names.size()), 0};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Eigen::VectorXd x = s.initial_state;
  // The odometry of [k-1, k]. Before the first interval: never read by the odometry tick (a read
  // NaN would be rejected, which ends the run with an empty log), and for the lagged sequence the
  // wheels at rest.
  std::array<double, 2> odometry{nan, nan};
  if (timing == OdometryTiming::kLagged) odometry = {0.0, 0.0};
  const int steps = static_cast<int>(std::floor(s.duration / model.dt + 1e-9)) + 1;
  for (int k = 0; k < steps; ++k) {
    const double t = k * model.dt;
    const Eigen::VectorXd theta = s.attack_at(t);
    Eigen::VectorXd y = model.C * x + model.Phi * theta;  // (8)
    disturbances.add_measurement_noise(y);
    if (disturbances.dropped(k)) y.setConstant(nan);
    disturbances.remove_unsampled(k, y);
    std::array<double, M> y_k{};
    for (int i = 0; i < M; ++i) y_k[static_cast<std::size_t>(i)] = y(i);

    if (k == 0) {
      std::array<double, 3> prior{};
      for (int i = 0; i < 3; ++i) prior[static_cast<std::size_t>(i)] = s.initial_prior(i);
      if (loop.start(y_k, prior) != rt::StepStatus::kOk) return {};
      if (!s.initial_estimate_error.isZero(0)) {  // unknown start: x^_0 off, w^_0 = C x^_0
        auto start = loop.observer().state_estimate();
        for (int i = 0; i < 3; ++i) start[static_cast<std::size_t>(i)] += s.initial_estimate_error(i);
        const Eigen::VectorXd c_start = model.C * Eigen::Vector3d(start[0], start[1], start[2]);
        std::array<double, M> w_hat{};
        for (int i = 0; i < M; ++i) w_hat[static_cast<std::size_t>(i)] = c_start(i);
        loop.observer().set_state(start, loop.observer().filter_state(), w_hat, loop.observer().attack_estimate());
      }
    }
    const bool observer_feedback = s.feedback == models::Feedback::kObserver;
    std::array<double, 3> steering_pose{};  // measurement feedback: x + C^+ (y - C x)
    if (!observer_feedback) {
      const Eigen::VectorXd pose = x + c_plus * (y - model.C * x);
      steering_pose = {pose(0), pose(1), pose(2)};
    }
    rt::TickResult<double> tick;
    if (timing == OdometryTiming::kInterval) {
      // The firmware's odometry tick: the step over [k-1, k] with y_{k-1}, then decide on x^_k (or on
      // the measured pose).
      tick = observer_feedback ? loop.tick(y_k, odometry) : loop.tick(y_k, odometry, steering_pose);
      const bool stepped = rt::observer_stepped(tick.observer);
      if (!stepped || tick.odometry_rejected) return {};  // a failed step would go unseen in the log
    } else {
      tick = observer_feedback ? loop.decide() : loop.decide(steering_pose);
    }

    rt::PathProjection<double> truth;
    truth_tracker.reset();
    truth_tracker.project(x(0), x(1), x(2), truth);
    const auto& observer = loop.observer();
    log.push(t);
    for (int i = 0; i < 3; ++i) log.push(x(i));
    for (int i = 0; i < M; ++i) log.push(y(i));
    for (const double value : observer.state_estimate()) log.push(value);
    for (const double value : observer.filter_state()) log.push(value);
    for (const double value : observer.filter_estimate()) log.push(value);
    for (int i = 0; i < Q; ++i) log.push(theta(i));
    for (const double value : observer.attack_estimate()) log.push(value);
    for (const double value : {truth.d, truth.psi, tick.projection.d, tick.projection.psi, tick.command.v,
                               tick.command.delta, tick.alarm ? 1.0 : 0.0}) {
      log.push(value);
    }
    log.end_row();
    if (timing == OdometryTiming::kLagged && loop.observe(y_k, odometry) == rt::StepStatus::kInputNotFinite) {
      return {};  // at once, with last interval's odometry
    }
    if (tick.follower == rt::StepStatus::kPathEnd) break;

    const Eigen::Vector2d u(tick.command.v, tick.command.delta);
    x = models::plant_step(model, s.integration, s.rk4_substeps, s.plant_wheelbase, x, u);
    const Eigen::Vector2d measured = disturbances.measured_input(u);  // the odometry of [k, k+1]
    odometry = {measured(0), measured(1)};
  }
  return log;
}

/// models/scenarios/**/*.toml of this source tree (the paper's and heading scenarios, and the
/// vehicles' in models/scenarios/vehicles/), sorted (a test globs the folder, never lists names).
inline std::vector<std::filesystem::path> shipped_scenarios() {
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(std::filesystem::path(SPOOFGUARD_SOURCE_DIR) /
                                                                         "models" / "scenarios")) {
    if (entry.is_regular_file() && entry.path().extension() == ".toml") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

/// The scenario's gains record. A scenario that names none runs with a record synthesized at build
/// time: the vehicles' (SPOOFGUARD_VEHICLE_GAINS_RECORDS, '|'-separated, one <model name>_gains.json
/// per models/vehicles/*.toml) when one was generated for its model, else the heading model's
/// (SPOOFGUARD_HEADING_GAINS_RECORD).
inline models::GainsRecord scenario_gains(const models::Scenario& scenario) {
  std::filesystem::path file = scenario.gains_file;
  if (file.empty()) {
    file = SPOOFGUARD_HEADING_GAINS_RECORD;
    const std::string records = SPOOFGUARD_VEHICLE_GAINS_RECORDS;
    for (std::size_t begin = 0; begin <= records.size();) {
      const std::size_t end = std::min(records.find('|', begin), records.size());
      const std::filesystem::path record = records.substr(begin, end - begin);
      if (record.filename() == scenario.model.name + "_gains.json") file = record;
      begin = end + 1;
    }
  }
  return models::load_gains_record(file, scenario.model);
}

/// firmware_loop for the simulator's sizes of the shipped models (m = 2 or 3 outputs, q = 2).
inline FirmwareLog firmware_loop(const models::Scenario& s, const models::GainsRecord& record, OdometryTiming timing) {
  if (s.model.m() == 2 && s.model.q() == 2) return firmware_loop<2, 2>(s, record, timing);
  if (s.model.m() == 3 && s.model.q() == 2) return firmware_loop<3, 2>(s, record, timing);
  return {};
}

}  // namespace spoofguard::test_support
