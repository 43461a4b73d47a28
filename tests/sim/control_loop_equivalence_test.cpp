// The simulator runs the shipping tick: for every shipped scenario (models/scenarios/**/*.toml,
// the vehicles' included), as shipped and with odometry error, dropouts, measurement feedback and
// an unknown start switched on, spoofguard-sim's run and a loop over runtime::ControlLoop (tests/sim/firmware_loop.hpp) log the
// same numbers bit for bit. That loop is the firmware's call sequence: the odometry tick
// tick(y_k, u^meas over [k-1, k]), which defers the observer step until the interval's odometry is
// measured, on the same plant (models::plant_step) and the same disturbance draws
// (sim::Disturbances); the simulator calls decide() and observe() with the plant step in between. Equal numbers show the simulator's
// odometry is the causal one of the interval, not a measurement it could not have had yet.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "firmware_loop.hpp"
#include "spoofguard/models/gains_record.hpp"
#include "spoofguard/models/scenario.hpp"
#include "spoofguard/sim/simulation.hpp"

namespace {

namespace fs = std::filesystem;
namespace sm = spoofguard::models;
namespace ss = spoofguard::sim;
using spoofguard::test_support::firmware_loop;
using spoofguard::test_support::FirmwareLog;
using spoofguard::test_support::OdometryTiming;
using spoofguard::test_support::shipped_scenarios;
using spoofguard::test_support::scenario_gains;

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

/// Simulates the scenario and runs the firmware loop on it; every logged value must agree bit for bit.
void expect_simulator_runs_the_firmware_loop(const sm::Scenario& s, const std::string& variant) {
  SCOPED_TRACE(s.name + " (" + variant + ")");
  ASSERT_TRUE(std::isinf(s.replay_start)) << "the loop here does not replay outputs";
  ASSERT_EQ(s.attack_update, sm::AttackUpdate::kRealizable) << "the loop here runs the realizable (22)";
  const sm::GainsRecord gains = scenario_gains(s);
  const ss::SimulationResult sim = ss::simulate(s, gains);
  const FirmwareLog firmware = firmware_loop(s, gains, OdometryTiming::kInterval);
  ASSERT_EQ(firmware.names, sim.column_names);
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

/// Every shipped scenario, changed by `change`; at least the eight that ship today (five of the
/// paper's and heading models, three of the vehicles).
template <typename Change>
void for_every_shipped_scenario(const std::string& variant, Change change) {
  const std::vector<fs::path> files = shipped_scenarios();
  ASSERT_GE(files.size(), 8u);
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

// Multi-rate: the last channel at a quarter of the rate with a phase, the first with dropouts of
// its own (the steps with some channels missing are kMeasurementPartial in both loops).
TEST(ControlLoopEquivalence, EveryShippedScenarioWithPerChannelRatesAndDropouts) {
  for_every_shipped_scenario("per-channel rates", [](sm::Scenario& s) {
    add_dropouts_and_noise(s);
    s.channels.assign(static_cast<std::size_t>(s.model.m()), sm::ChannelSampling{});
    s.channels.back().period_steps = 4;
    s.channels.back().phase_steps = 1;
    s.channels.front().dropouts = {0.02, 3};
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

// The comparison can fail: the old firmware sequence (decide, then step at once with y_k and the
// lagged odometry of [k-1, k]) is not the simulator, and the difference shows in x^ within 20 s.
TEST(ControlLoopEquivalence, TheLaggedSequenceIsNotTheSimulator) {
  for (const fs::path& file : shipped_scenarios()) {
    sm::Scenario s = sm::load_scenario(file);
    add_odometry_error(s);
    s.duration = 20.0;
    const ss::SimulationResult sim = ss::simulate(s, scenario_gains(s));
    const FirmwareLog lagged = firmware_loop(s, scenario_gains(s), OdometryTiming::kLagged);
    ASSERT_EQ(lagged.rows(), sim.rows()) << s.name;
    double largest = 0;
    for (const char* name : {"x_hat", "y_hat"}) {
      for (std::size_t k = 0; k < sim.rows(); ++k) {
        largest = std::max(largest, std::abs(lagged.column(name)[k] - sim.column(name)[k]));
      }
    }
    EXPECT_GT(largest, 1e-4) << s.name << ": a one-tick lag of the odometry must show in x^";
  }
}

}  // namespace
