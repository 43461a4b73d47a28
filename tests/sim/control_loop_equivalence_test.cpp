// The simulator runs the shipping tick: for every shipped scenario (models/scenarios/*.toml), as
// shipped and with odometry error, dropouts, measurement feedback and an unknown start switched on,
// spoofguard-sim's run and a loop written here over runtime::ControlLoop log the same numbers bit
// for bit. The loop here is the firmware's call sequence: the odometry tick tick(y_k, u^meas over
// [k-1, k]), which defers the observer step until the interval's odometry is measured, on the same
// plant (models::plant_step) and the same disturbance draws (sim::Disturbances); the simulator calls
// decide() and observe() with the plant step in between. Equal numbers show the simulator's
// odometry is the causal one of the interval, not a measurement it could not have had yet.
#include <gtest/gtest.h>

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
#include "spoofguard/sim/simulation.hpp"

namespace {

namespace fs = std::filesystem;
namespace rt = spoofguard::runtime;
namespace sm = spoofguard::models;
namespace ss = spoofguard::sim;

constexpr std::size_t kCapacity = 1 << 15;  // the simulator's path capacity

std::vector<fs::path> shipped_scenarios() {
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(fs::path(SPOOFGUARD_SOURCE_DIR) / "models" / "scenarios")) {
    if (entry.path().extension() == ".toml") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

/// The scenario's gains record; a scenario that names none (the heading model's) runs with the
/// record synthesized at build time beside the compiled header.
sm::GainsRecord gains_of(const sm::Scenario& scenario) {
  const fs::path file = scenario.gains_file.empty() ? fs::path(SPOOFGUARD_HEADING_GAINS_RECORD) : scenario.gains_file;
  return sm::load_gains_record(file, scenario.model);
}

/// The trajectory columns the simulator logs (docs/simulation.md), filled by the loop below.
struct Log {
  std::vector<std::string> names;
  std::vector<std::vector<double>> columns;
  std::size_t next = 0;
  void push(double value) { columns[next++].push_back(value); }
  void end_row() { next = 0; }
};

/// The firmware's loop around a simulated car: returns the rows in the simulator's column order.
template <int M, int Q>
Log firmware_loop(const sm::Scenario& s, const sm::GainsRecord& record, const std::vector<std::string>& names) {
  const sm::Model& model = s.model;
  const auto gains = sm::make_runtime_gains<double, 3, M, Q>(
      model, sm::derive_observer_matrices(model, record.K, record.L, record.Q));
  auto path = std::make_unique<rt::Path<double, kCapacity>>(s.path.closed);
  for (const auto& p : s.path.waypoints) EXPECT_TRUE(path->push_back(p.x(), p.y()));
  rt::ControlLoop<double, 3, M, Q, kCapacity> loop(gains, *path);
  rt::PathTracker<double, kCapacity> truth_tracker(*path);
  ss::Disturbances disturbances(s);
  Eigen::MatrixXd c_plus(3, M);  // C^+ of the runtime gains, for measurement feedback
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < M; ++j) c_plus(i, j) = gains.initial_state_map[i][j];
  }

  Log log{names, std::vector<std::vector<double>>(names.size()), 0};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Eigen::VectorXd x = s.initial_state;
  std::array<double, 2> odometry{nan, nan};  // before the first interval: never read
  std::array<double, M> y_previous{};
  const int steps = static_cast<int>(std::floor(s.duration / model.dt + 1e-9)) + 1;
  for (int k = 0; k < steps; ++k) {
    const double t = k * model.dt;
    const Eigen::VectorXd theta = s.attack_at(t);
    Eigen::VectorXd y = model.C * x + model.Phi * theta;  // (8)
    disturbances.add_measurement_noise(y);
    if (disturbances.dropped(k)) y.setConstant(nan);
    std::array<double, M> y_k{};
    for (int i = 0; i < M; ++i) y_k[static_cast<std::size_t>(i)] = y(i);

    if (k == 0) {
      std::array<double, 3> prior{};
      for (int i = 0; i < 3; ++i) prior[static_cast<std::size_t>(i)] = s.initial_prior(i);
      EXPECT_EQ(loop.start(y_k, prior), rt::StepStatus::kOk);
      if (!s.initial_estimate_error.isZero(0)) {
        auto start = loop.observer().state_estimate();
        for (int i = 0; i < 3; ++i) start[static_cast<std::size_t>(i)] += s.initial_estimate_error(i);
        const Eigen::VectorXd c_start = model.C * Eigen::Vector3d(start[0], start[1], start[2]);
        std::array<double, M> w_hat{};
        for (int i = 0; i < M; ++i) w_hat[static_cast<std::size_t>(i)] = c_start(i);
        EXPECT_EQ(loop.observer().set_state(start, loop.observer().filter_state(), w_hat,
                                            loop.observer().attack_estimate()),
                  rt::StepStatus::kOk);
      }
    }
    rt::TickResult<double> tick;
    if (s.feedback == sm::Feedback::kObserver) {
      tick = loop.tick(y_k, odometry);  // the step over [k-1, k] with y_{k-1}, then decide on x^_k
    } else {
      if (k > 0) loop.observe(y_previous, odometry);
      const Eigen::VectorXd pose = x + c_plus * (y - model.C * x);
      tick = loop.decide({pose(0), pose(1), pose(2)});
      y_previous = y_k;
    }

    rt::PathProjection<double> truth;
    truth_tracker.reset();
    EXPECT_EQ(truth_tracker.project(x(0), x(1), x(2), truth), rt::StepStatus::kOk);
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
    if (tick.follower == rt::StepStatus::kPathEnd) break;

    const Eigen::Vector2d u(tick.command.v, tick.command.delta);
    x = sm::plant_step(model, s.integration, s.rk4_substeps, s.plant_wheelbase, x, u);
    const Eigen::Vector2d measured = disturbances.measured_input(u);  // the odometry of [k, k+1]
    odometry = {measured(0), measured(1)};
  }
  return log;
}

Log firmware_loop(const sm::Scenario& s, const sm::GainsRecord& record, const std::vector<std::string>& names) {
  if (s.model.m() == 2 && s.model.q() == 2) return firmware_loop<2, 2>(s, record, names);
  if (s.model.m() == 3 && s.model.q() == 2) return firmware_loop<3, 2>(s, record, names);
  ADD_FAILURE() << s.name << ": no loop instantiated for m = " << s.model.m() << ", q = " << s.model.q();
  return {};
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

/// Simulates the scenario and runs the firmware loop on it; every logged value must agree bit for bit.
void expect_simulator_runs_the_firmware_loop(const sm::Scenario& s, const std::string& variant) {
  SCOPED_TRACE(s.name + " (" + variant + ")");
  ASSERT_TRUE(std::isinf(s.replay_start)) << "the loop here does not replay outputs";
  ASSERT_EQ(s.attack_update, sm::AttackUpdate::kRealizable) << "the loop here runs the realizable (22)";
  const sm::GainsRecord gains = gains_of(s);
  const ss::SimulationResult sim = ss::simulate(s, gains);
  const Log firmware = firmware_loop(s, gains, sim.column_names);
  ASSERT_EQ(firmware.columns.size(), sim.columns.size());
  ASSERT_GT(sim.rows(), 100u);
  for (std::size_t c = 0; c < sim.columns.size(); ++c) {
    const std::vector<double>& expected = sim.columns[c];
    const std::vector<double>& got = firmware.columns[c];
    ASSERT_EQ(got.size(), expected.size()) << sim.column_names[c];
    for (std::size_t r = 0; r < expected.size(); ++r) {
      ASSERT_TRUE(same_bits(got[r], expected[r]))
          << sim.column_names[c] << " at row " << r << ": firmware loop " << got[r] << ", simulator " << expected[r];
    }
  }
}

/// Every shipped scenario, changed by `change`; at least the five that ship today.
template <typename Change>
void for_every_shipped_scenario(const std::string& variant, Change change) {
  const std::vector<fs::path> files = shipped_scenarios();
  ASSERT_GE(files.size(), 5u);
  for (const fs::path& file : files) {
    sm::Scenario s = sm::load_scenario(file);
    change(s);
    expect_simulator_runs_the_firmware_loop(s, variant);
  }
}

void add_odometry_error(sm::Scenario& s) {
  s.odometry.speed_scale_error = 0.01;
  s.odometry.speed_noise_std = 0.01;
  s.odometry.steering_bias = 0.001;
  s.odometry.steering_noise_std = 0.002;
}

void add_dropouts_and_noise(sm::Scenario& s) {
  s.noise_std = Eigen::VectorXd::Constant(s.model.m(), 0.1);
  s.dropouts.rate = 0.01;
  s.dropouts.burst_steps = 5;
}

TEST(ControlLoopEquivalence, EveryShippedScenarioAsShipped) {
  for_every_shipped_scenario("as shipped", [](sm::Scenario&) {});
}

TEST(ControlLoopEquivalence, EveryShippedScenarioWithOdometryError) {
  for_every_shipped_scenario("odometry error", add_odometry_error);
}

TEST(ControlLoopEquivalence, EveryShippedScenarioWithDropoutsAndNoise) {
  for_every_shipped_scenario("dropouts", [](sm::Scenario& s) {
    add_dropouts_and_noise(s);
    s.duration = 60.0;
  });
}

TEST(ControlLoopEquivalence, EveryShippedScenarioWithMeasurementFeedback) {
  for_every_shipped_scenario("measurement feedback", [](sm::Scenario& s) {
    s.feedback = sm::Feedback::kMeasurement;
    add_odometry_error(s);
  });
}

TEST(ControlLoopEquivalence, EveryShippedScenarioWithEverythingAndAnUnknownStart) {
  for (const sm::Feedback feedback : {sm::Feedback::kObserver, sm::Feedback::kMeasurement}) {
    for_every_shipped_scenario("everything", [feedback](sm::Scenario& s) {
      add_odometry_error(s);
      add_dropouts_and_noise(s);
      s.feedback = feedback;
      s.initial_estimate_error = Eigen::Vector3d(0.6, -0.4, 0.02);
      s.duration = 60.0;
    });
  }
}

// The comparison can fail: a loop that steps the observer at once with the lagged odometry (the
// old firmware sequence, tick(y_k, u^meas_[k-1,k]) stepping with y_k) is not the simulator.
TEST(ControlLoopEquivalence, TheLaggedSequenceIsNotTheSimulator) {
  sm::Scenario s = sm::load_scenario(shipped_scenarios().front());
  add_odometry_error(s);
  s.duration = 20.0;
  const sm::GainsRecord gains = gains_of(s);
  const ss::SimulationResult sim = ss::simulate(s, gains);
  ASSERT_EQ(s.model.m(), 3) << "heading_observer_feedback sorts first";
  const auto runtime_gains = sm::make_runtime_gains<double, 3, 3, 2>(
      s.model, sm::derive_observer_matrices(s.model, gains.K, gains.L, gains.Q));
  auto path = std::make_unique<rt::Path<double, kCapacity>>(s.path.closed);
  for (const auto& p : s.path.waypoints) path->push_back(p.x(), p.y());
  rt::ControlLoop<double, 3, 3, 2, kCapacity> loop(runtime_gains, *path);
  ss::Disturbances disturbances(s);
  Eigen::VectorXd x = s.initial_state;
  std::array<double, 2> lagged{0.0, 0.0};  // the wheels before the first command
  const std::vector<double>& x_hat = sim.column("x_hat");
  double largest = 0;
  for (std::size_t k = 0; k < sim.rows(); ++k) {
    const Eigen::VectorXd y = s.model.C * x + s.model.Phi * s.attack_at(static_cast<double>(k) * s.model.dt);
    const std::array<double, 3> y_k{y(0), y(1), y(2)};
    if (k == 0) ASSERT_EQ(loop.start(y_k, {s.initial_prior(0), s.initial_prior(1), s.initial_prior(2)}), rt::StepStatus::kOk);
    largest = std::max(largest, std::abs(loop.observer().state_estimate()[0] - x_hat[k]));
    const rt::TickResult<double> tick = loop.decide();
    loop.observe(y_k, lagged);
    const Eigen::Vector2d u(tick.command.v, tick.command.delta);
    x = sm::plant_step(s.model, s.integration, s.rk4_substeps, s.plant_wheelbase, x, u);
    const Eigen::Vector2d measured = disturbances.measured_input(u);
    lagged = {measured(0), measured(1)};
  }
  EXPECT_GT(largest, 1e-3) << "a one-tick lag of the odometry must show in x^";
}

}  // namespace
