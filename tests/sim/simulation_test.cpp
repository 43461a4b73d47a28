// The closed loop on the paper scenarios: the acceptance figures, and a replay of every
// logged step through an independent dense Eigen implementation of (4)-(6), (15)-(16), (21), (22).
#include "spoofguard/sim/simulation.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <string>

#include "spoofguard/models/scenario.hpp"
#include "spoofguard/common/error.hpp"
#include "spoofguard/models/gains_record.hpp"

namespace sm = spoofguard::models;

namespace {

std::string scenario_path(const std::string& name) {
  return std::string(SPOOFGUARD_SOURCE_DIR) + "/models/scenarios/" + name + ".toml";
}

/// Each paper scenario is simulated once per test binary.
const spoofguard::sim::SimulationResult& run(const std::string& name) {
  static std::map<std::string, spoofguard::sim::SimulationResult> cache;
  auto found = cache.find(name);
  if (found == cache.end()) {
    const sm::Scenario scenario = sm::load_scenario(scenario_path(name));
    const spoofguard::models::GainsRecord gains = spoofguard::models::load_gains_record(scenario.gains_file, scenario.model);
    found = cache.emplace(name, spoofguard::sim::simulate(scenario, gains)).first;
  }
  return found->second;
}

double max_abs(const std::vector<double>& values) {
  double result = 0;
  for (double v : values) result = std::max(result, std::abs(v));
  return result;
}

}  // namespace

TEST(PaperScenarios, ObserverFeedbackEstimatesTheAttackAtLeastAsWellAsThePaper) {
  const auto& m = run("paper_observer_feedback").metrics;
  ASSERT_EQ(m.rmse_theta.size(), 2u);
  EXPECT_LE(m.rmse_theta[0], 0.06);  // the paper reports 0.04 m / 0.06 m
  EXPECT_LE(m.rmse_theta[1], 0.06);
}

TEST(PaperScenarios, ObserverFeedbackKeepsThePathErrorOfTheAttackFreeRun) {
  const double attacked = run("paper_observer_feedback").metrics.rmse_d;
  const double clean = run("paper_no_attack").metrics.rmse_d;
  EXPECT_GT(clean, 0.0);  // the vehicle starts off the path
  EXPECT_LE(std::abs(attacked - clean), 0.10 * clean);
}

TEST(PaperScenarios, AlarmFiresWithinFiveSecondsAndNeverBefore) {
  const auto& m = run("paper_observer_feedback").metrics;
  ASSERT_TRUE(m.alarm_delay_s.has_value());
  EXPECT_GE(*m.alarm_delay_s, 0.0);
  EXPECT_LE(*m.alarm_delay_s, 5.0);
  EXPECT_EQ(m.false_alarm_steps, 0);
  const auto& clean = run("paper_no_attack").metrics;
  EXPECT_FALSE(clean.alarm_delay_s.has_value());
  EXPECT_EQ(clean.false_alarm_steps, 0);
  EXPECT_EQ(max_abs(run("paper_no_attack").column("alarm")), 0.0);
}

TEST(PaperScenarios, SpoofedFeedbackIsDraggedOffThePath) {
  const auto& spoofed = run("paper_spoofed_feedback").metrics;
  EXPECT_GE(spoofed.max_abs_d_after_onset, 5.0);
  // ... while the observer feedback run stays near the path after the onset.
  EXPECT_LT(run("paper_observer_feedback").metrics.max_abs_d_after_onset, 2.0);
}

TEST(PaperScenarios, RunsAtLeast150SecondsAndSaturatesTheSteering) {
  for (const char* name : {"paper_no_attack", "paper_spoofed_feedback", "paper_observer_feedback",
                           "paper_step_attack"}) {
    const auto& result = run(name);
    EXPECT_GE(result.column("t").back(), 150.0) << name;
    EXPECT_FALSE(result.metrics.path_end_reached) << name;
    const sm::Scenario scenario = sm::load_scenario(scenario_path(name));
    const double delta_max = scenario.model.vehicle.delta_max;
    const auto& delta = result.column("delta");
    const auto saturated = std::count_if(delta.begin(), delta.end(), [&](double value) {
      return std::abs(value) >= delta_max * (1 - 1e-12);
    });
    EXPECT_GT(saturated, 0) << name << ": the path's turns should saturate the steering";
    EXPECT_LE(max_abs(delta), delta_max) << name;
    // Starts off the path.
    EXPECT_GT(std::abs(result.column("d").front()), 0.5) << name;
  }
}

TEST(PaperScenarios, StepAttackEstimateSettlesAtTheContractionRateOf26) {
  // Paper gains: theta~_{k+1} = (I - Phi_a^T Xi Phi_a) theta~_k with Phi_a^T Xi Phi_a = 10/7 I,
  // i.e. |theta~| shrinks by 3/7 per step once the state estimate is exact (docs/math.md).
  const auto& result = run("paper_step_attack");
  const auto& t = result.column("t");
  for (const char* channel : {"1", "2"}) {
    const auto& theta = result.column(std::string("theta") + channel);
    const auto& estimate = result.column(std::string("theta") + channel + "_hat");
    // The attack's own motion between steps adds a lag of at most its largest smooth increment.
    double smooth_increment = 0;
    for (std::size_t k = 1; k < theta.size(); ++k) {
      const double increment = std::abs(theta[k] - theta[k - 1]);
      if (increment < 1.0) smooth_increment = std::max(smooth_increment, increment);
    }
    for (std::size_t k = 1; k + 30 < theta.size(); ++k) {
      const double jump = std::abs(theta[k] - theta[k - 1]);
      if (jump < 1.0) continue;  // a step of the attack
      // 30 steps later the error is at most jump (3/7)^29, plus the attack's own motion.
      const double bound = jump * std::pow(3.0 / 7.0, 29) + smooth_increment + 1e-9;
      EXPECT_LE(std::abs(theta[k + 30] - estimate[k + 30]), bound) << "t = " << t[k];
      EXPECT_GT(std::abs(theta[k] - estimate[k]), 0.5 * jump) << "the step is a transient at t = " << t[k];
    }
  }
  EXPECT_GT(max_abs(result.column("theta1")), 4.99);
}

// Independent route: every logged row is re-derived from the previous one with dense Eigen
// formulas written here from the paper (errata applied), not from the runtime's code.
TEST(SimulationReplay, EveryStepFollowsTheEquations) {
  const sm::Scenario scenario = sm::load_scenario(scenario_path("paper_observer_feedback"));
  const sm::Model& model = scenario.model;
  const spoofguard::models::GainsRecord gains = spoofguard::models::load_gains_record(scenario.gains_file, model);
  const auto& r = run("paper_observer_feedback");
  const int n = 3, m = 2, q = 2, p = n + m;
  const double dt = model.dt, l = model.vehicle.wheelbase;

  Eigen::MatrixXd A_ft = dt * model.A_f;
  Eigen::MatrixXd Phi_a = Eigen::MatrixXd::Zero(p, q);
  Phi_a.bottomRows(m) = A_ft * model.Phi;
  const Eigen::MatrixXd correction = gains.K.inverse() * gains.L.transpose();                        // (21)
  const Eigen::MatrixXd Xi = 2.0 * (Phi_a * Phi_a.transpose() + gains.Q).inverse();                 // (24)
  const Eigen::MatrixXd gamma_w = (Phi_a.transpose() * Xi).rightCols(m);                             // (22)

  auto col = [&](const char* name, std::size_t k) { return r.column(name)[k]; };
  for (std::size_t k = 0; k + 1 < r.rows(); ++k) {
    const double v = col("v", k), delta = col("delta", k);
    // Plant (4)-(6).
    EXPECT_NEAR(col("x", k + 1), col("x", k) + dt * v * std::cos(col("phi", k)), 1e-12);
    EXPECT_NEAR(col("y", k + 1), col("y", k) + dt * v * std::sin(col("phi", k)), 1e-12);
    EXPECT_NEAR(col("phi", k + 1), col("phi", k) + dt * v / l * std::tan(delta), 1e-12);
    // Measurement (8).
    EXPECT_NEAR(col("y1", k), col("x", k) + col("theta1", k), 1e-12);
    EXPECT_NEAR(col("y2", k), col("y", k) + col("theta2", k), 1e-12);
    // Controller (15)-(16) on the fed-back errors.
    const double d = col("d_fb", k), psi = col("psi_fb", k);
    const double v_expected = model.vehicle.v_max / (1 + model.vehicle.k_d * std::abs(d) + model.vehicle.k_psi * std::abs(psi));
    EXPECT_NEAR(v, v_expected, 1e-12);
    const double sinc = psi == 0 ? 1.0 : std::sin(psi) / psi;
    const double unsaturated = -std::atan(l / v * (model.vehicle.k_psi * psi + v * d * sinc));
    EXPECT_NEAR(delta, std::clamp(unsaturated, -model.vehicle.delta_max, model.vehicle.delta_max), 1e-12);
    // Observer (21) and realizable (22).
    Eigen::VectorXd x_hat(n), w(m), w_hat(m), theta_hat(q), y(m);
    x_hat << col("x_hat", k), col("y_hat", k), col("phi_hat", k);
    w << col("w1", k), col("w2", k);
    w_hat << col("w1_hat", k), col("w2_hat", k);
    theta_hat << col("theta1_hat", k), col("theta2_hat", k);
    y << col("y1", k), col("y2", k);
    Eigen::VectorXd z_hat(p);
    z_hat << x_hat, w_hat;
    Eigen::VectorXd f(p);
    f << dt * v * std::cos(x_hat(2)), dt * v * std::sin(x_hat(2)), dt * v / l * std::tan(delta), 0, 0;
    Eigen::MatrixXd Aa = Eigen::MatrixXd::Zero(p, p);
    Aa.topLeftCorner(n, n) = model.A;
    Aa.bottomLeftCorner(m, n) = A_ft * model.C;
    Aa.bottomRightCorner(m, m) = Eigen::MatrixXd::Identity(m, m) - A_ft;
    const Eigen::VectorXd z_next = Aa * z_hat + f + Phi_a * theta_hat + correction * (w - w_hat);
    const Eigen::VectorXd theta_next = theta_hat + gamma_w * (A_ft * (y - model.C * x_hat - model.Phi * theta_hat));
    const Eigen::VectorXd w_next = (Eigen::MatrixXd::Identity(m, m) - A_ft) * w + A_ft * y;
    EXPECT_NEAR(col("x_hat", k + 1), z_next(0), 1e-9);
    EXPECT_NEAR(col("y_hat", k + 1), z_next(1), 1e-9);
    EXPECT_NEAR(col("phi_hat", k + 1), z_next(2), 1e-12);
    EXPECT_NEAR(col("w1_hat", k + 1), z_next(3), 1e-9);
    EXPECT_NEAR(col("w2_hat", k + 1), z_next(4), 1e-9);
    EXPECT_NEAR(col("theta1_hat", k + 1), theta_next(0), 1e-9);
    EXPECT_NEAR(col("theta2_hat", k + 1), theta_next(1), 1e-9);
    EXPECT_NEAR(col("w1", k + 1), w_next(0), 1e-9);
    EXPECT_NEAR(col("w2", k + 1), w_next(1), 1e-9);
    if (::testing::Test::HasFailure()) FAIL() << "first mismatch at step " << k;
  }
}

TEST(SimulationReplay, MeasurementFeedbackUsesTheSpoofedPosition) {
  const auto& r = run("paper_spoofed_feedback");
  const auto& t = r.column("t");
  std::size_t differing = 0;
  for (std::size_t k = 0; k < r.rows(); ++k) {
    if (std::abs(r.column("d_fb")[k] - r.column("d")[k]) > 1.0) ++differing;
    if (t[k] < 70.0) {
      EXPECT_NEAR(r.column("d_fb")[k], r.column("d")[k], 1e-9) << "before the onset y = C x";
    }
  }
  EXPECT_GT(differing, 100u);
}

// docs/math.md 4.3: the realizable (22) equals the printed (22) whenever C x~ = 0. With the paper's gains
// and an exact model x^ is exact dead reckoning, so the oracle run must reproduce the realizable run.
TEST(OracleAttackUpdate, EqualsTheRealizableUpdateWhenTheStateEstimateIsExact) {
  sm::Scenario scenario = sm::load_scenario(scenario_path("paper_observer_feedback"));
  const spoofguard::models::GainsRecord gains = spoofguard::models::load_gains_record(scenario.gains_file, scenario.model);
  scenario.attack_update = sm::AttackUpdate::kOracle;
  const spoofguard::sim::SimulationResult oracle = spoofguard::sim::simulate(scenario, gains);
  const auto& realizable = run("paper_observer_feedback");
  ASSERT_EQ(oracle.rows(), realizable.rows());
  for (const char* name : {"theta1_hat", "theta2_hat", "x_hat", "y_hat", "x", "y"}) {
    for (std::size_t k = 0; k < oracle.rows(); ++k) {
      ASSERT_NEAR(oracle.column(name)[k], realizable.column(name)[k], 1e-9) << name << " step " << k;
    }
  }
}

// With model mismatch (the plant integrates (1) by RK4, the observer predicts with (4)-(6)) the
// state estimate drifts, C x~ != 0, and the realizable update carries the coupling term instead.
TEST(OracleAttackUpdate, DiffersFromTheRealizableUpdateUnderModelMismatch) {
  sm::Scenario scenario = sm::load_scenario(scenario_path("paper_observer_feedback"));
  const spoofguard::models::GainsRecord gains = spoofguard::models::load_gains_record(scenario.gains_file, scenario.model);
  scenario.integration = sm::Integration::kRk4;
  const spoofguard::sim::SimulationResult realizable = spoofguard::sim::simulate(scenario, gains);
  scenario.attack_update = sm::AttackUpdate::kOracle;
  const spoofguard::sim::SimulationResult oracle = spoofguard::sim::simulate(scenario, gains);
  double largest_difference = 0;
  for (std::size_t k = 0; k < std::min(oracle.rows(), realizable.rows()); ++k) {
    largest_difference = std::max(largest_difference,
                                  std::abs(oracle.column("theta1_hat")[k] - realizable.column("theta1_hat")[k]));
  }
  EXPECT_GT(largest_difference, 1e-3);
  // The realizable estimate reads the dead-reckoning drift as attack (docs/math.md 4.5): before the onset
  // its attack estimate is no longer zero.
  const auto& t = realizable.column("t");
  double before_onset = 0;
  for (std::size_t k = 0; k < realizable.rows() && t[k] < 70.0; ++k) {
    before_onset = std::max(before_onset, std::abs(realizable.column("theta1_hat")[k]));
  }
  EXPECT_GT(before_onset, 1e-4);
}

// Measurement noise: seeded and reproducible, with the declared standard deviation per channel.
TEST(SimulationNoise, IsSeededAndHasTheDeclaredStandardDeviation) {
  sm::Scenario scenario = sm::load_scenario(scenario_path("paper_no_attack"));
  const spoofguard::models::GainsRecord gains = spoofguard::models::load_gains_record(scenario.gains_file, scenario.model);
  scenario.noise_std = Eigen::Vector2d(0.1, 0.3);
  scenario.noise_seed = 7;
  const spoofguard::sim::SimulationResult first = spoofguard::sim::simulate(scenario, gains);
  const spoofguard::sim::SimulationResult again = spoofguard::sim::simulate(scenario, gains);
  scenario.noise_seed = 8;
  const spoofguard::sim::SimulationResult other = spoofguard::sim::simulate(scenario, gains);
  ASSERT_EQ(first.rows(), again.rows());
  EXPECT_EQ(first.column("y1"), again.column("y1"));
  EXPECT_NE(first.column("y1"), other.column("y1"));
  const char* positions[] = {"x", "y"};
  for (int channel = 0; channel < 2; ++channel) {
    const auto& measured = first.column("y" + std::to_string(channel + 1));
    const auto& truth = first.column(positions[channel]);
    double sum = 0, sum2 = 0;
    for (std::size_t k = 0; k < first.rows(); ++k) {
      const double noise = measured[k] - truth[k];  // no attack in this scenario
      sum += noise;
      sum2 += noise * noise;
    }
    const double count = static_cast<double>(first.rows());
    const double mean = sum / count, std_dev = std::sqrt(sum2 / count - mean * mean);
    const double declared = scenario.noise_std(channel);
    // 3601 samples: the sample standard deviation is within 5 % of sigma with overwhelming
    // probability (its relative standard error is 1/sqrt(2 N) = 1.2 %), the mean within 5 sigma/sqrt(N).
    EXPECT_NEAR(std_dev, declared, 0.05 * declared) << channel;
    EXPECT_NEAR(mean, 0.0, 5 * declared / std::sqrt(count)) << channel;
  }
}

// The true d is the distance to the nearest point of the whole path, even when the spoofed vehicle
// is far off it: checked against a brute-force distance to the polyline computed here.
TEST(SimulationReplay, TrueCrossTrackErrorIsTheDistanceToTheWholePath) {
  const auto& r = run("paper_spoofed_feedback");
  const auto& px = r.path_x;
  const auto& py = r.path_y;
  ASSERT_GT(px.size(), 2u);
  double largest = 0;
  for (std::size_t k = 0; k < r.rows(); ++k) {
    const double x = r.column("x")[k], y = r.column("y")[k];
    double nearest = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < px.size(); ++i) {  // closed path: the last segment returns to the first point
      const std::size_t j = (i + 1) % px.size();
      const double ux = px[j] - px[i], uy = py[j] - py[i];
      const double length2 = ux * ux + uy * uy;
      const double s = length2 > 0 ? std::clamp(((x - px[i]) * ux + (y - py[i]) * uy) / length2, 0.0, 1.0) : 0.0;
      nearest = std::min(nearest, std::hypot(x - px[i] - s * ux, y - py[i] - s * uy));
    }
    ASSERT_NEAR(std::abs(r.column("d")[k]), nearest, 1e-9) << "step " << k;
    largest = std::max(largest, nearest);
  }
  EXPECT_GE(largest, 5.0);  // the spoofed run does leave the path
}

TEST(SimulationOptions, ValidateNamesTheFieldBeforeAnyWork) {
  const sm::Scenario scenario = sm::load_scenario(scenario_path("paper_no_attack"));
  const sm::GainsRecord gains = sm::load_gains_record(scenario.gains_file, scenario.model);
  struct Case {
    const char* field;
    void (*spoil)(spoofguard::sim::SimulationOptions&);
  };
  const Case cases[] = {
      {"SimulationOptions::record_detector_trace", [](spoofguard::sim::SimulationOptions& o) { o.record_detector_trace = true; }},
      {"SimulationOptions::chi_square.window", [](spoofguard::sim::SimulationOptions& o) { o.chi_square.window = 0; }},
      {"SimulationOptions::chi_square.false_alarm_probability",
       [](spoofguard::sim::SimulationOptions& o) { o.chi_square.false_alarm_probability = 1.0; }},
      {"SimulationOptions::chi_square.process_noise_heading",
       [](spoofguard::sim::SimulationOptions& o) { o.chi_square.process_noise_heading = -0.1; }},
      {"SimulationOptions::chi_square.measurement_noise_floor",
       [](spoofguard::sim::SimulationOptions& o) { o.chi_square.measurement_noise_floor = 0.0; }},
      {"SimulationOptions::chi_square.cusum_drift",
       [](spoofguard::sim::SimulationOptions& o) { o.chi_square.cusum_drift = std::numeric_limits<double>::infinity(); }},
      {"SimulationOptions::chi_square.cusum_drift", [](spoofguard::sim::SimulationOptions& o) { o.chi_square.cusum_drift = -1.0; }},
  };
  for (const Case& c : cases) {
    spoofguard::sim::SimulationOptions options;
    c.spoil(options);
    try {
      spoofguard::sim::simulate(scenario, gains, options);
      ADD_FAILURE() << c.field << ": accepted";
    } catch (const spoofguard::common::InvalidOption& e) {
      EXPECT_EQ(e.field(), c.field);
      EXPECT_THAT(e.what(), ::testing::Not(::testing::HasSubstr("--")));  // a field, never a flag
      if (std::string(c.field) == "SimulationOptions::chi_square.cusum_drift") {
        EXPECT_THAT(e.what(), ::testing::HasSubstr("a finite drift >= 0"));
      }
    }
  }
  spoofguard::sim::SimulationOptions anchored;
  anchored.record_detector_trace = true;
  anchored.run_chi_square = true;
  EXPECT_NO_THROW(anchored.validate());
  EXPECT_NO_THROW(spoofguard::sim::SimulationOptions{}.validate());
}

TEST(SimulationResult, AnUnknownColumnIsAnInternalError) {
  const auto& result = run("paper_no_attack");
  EXPECT_THROW(result.column("no_such_column"), spoofguard::common::InternalError);
  EXPECT_EQ(result.column("t").size(), result.rows());
}
