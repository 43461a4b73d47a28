// Disturbances in the closed loop (docs/scenarios.md): dropouts, odometry error, wheelbase mismatch,
// unknown start, replay, and the chi-square anchor; each checked from the logged trajectory against
// an independent computation here, not against numbers the simulator printed.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "spoofguard/models/scenario.hpp"
#include "spoofguard/sim/chi_square_detector.hpp"
#include "spoofguard/models/gains_record.hpp"
#include "spoofguard/sim/disturbances.hpp"
#include "spoofguard/sim/simulation.hpp"

namespace sm = spoofguard::models;

namespace {

sm::Scenario paper(const std::string& name) {
  return sm::load_scenario(std::string(SPOOFGUARD_SOURCE_DIR) + "/models/scenarios/" + name + ".toml");
}

spoofguard::sim::SimulationResult simulate(const sm::Scenario& scenario) {
  return spoofguard::sim::simulate(scenario, spoofguard::models::load_gains_record(scenario.gains_file, scenario.model));
}

/// Dead reckoning with (4)-(6) from x0 with the given inputs, as the paper-structure observer
/// (M_x = 0) must compute x^ (docs/math.md 4.4); l is the wheelbase of the observer's model.
std::vector<Eigen::Vector3d> dead_reckoning(const Eigen::Vector3d& x0, const std::vector<double>& v,
                                            const std::vector<double>& delta, double dt, double l) {
  std::vector<Eigen::Vector3d> out{x0};
  for (std::size_t k = 0; k + 1 < v.size(); ++k) {
    const Eigen::Vector3d& x = out.back();
    out.emplace_back(x(0) + dt * v[k] * std::cos(x(2)), x(1) + dt * v[k] * std::sin(x(2)),
                     x(2) + dt * v[k] / l * std::tan(delta[k]));
  }
  return out;
}

/// A step (size = amplitude [m]) or a drift (size = rate [m/s]) from t = 60 s.
sm::AttackComponent component(sm::AttackComponent::Kind kind, double size) {
  sm::AttackComponent c;
  c.kind = kind;
  c.start = 60.0;
  (kind == sm::AttackComponent::Kind::kDrift ? c.rate : c.amplitude) = size;
  return c;
}

}  // namespace

TEST(Dropouts, AreNanBurstsOfTheDeclaredLengthAndSeeded) {
  sm::Scenario s = paper("paper_no_attack");
  s.dropouts.rate = 0.01;
  s.dropouts.burst_steps = 6;
  const spoofguard::sim::SimulationResult r = simulate(s);
  const auto& y1 = r.column("y1");
  ASSERT_FALSE(std::isnan(y1.front()));  // the observer initializes from y_0
  int nan_rows = 0, bursts = 0, run = 0;
  for (std::size_t k = 0; k <= y1.size(); ++k) {
    const bool nan = k < y1.size() && std::isnan(y1[k]);
    if (nan) {
      ++nan_rows, ++run;
      EXPECT_TRUE(std::isnan(r.column("y2")[k]));
    } else if (run > 0) {
      ++bursts;
      if (k < y1.size()) {
        EXPECT_EQ(run % 6, 0) << "burst ending at row " << k;  // back-to-back bursts join
      }
      run = 0;
    }
  }
  EXPECT_EQ(r.metrics.measurement_rejected_steps, nan_rows);
  // about 3600 * 0.01 / (1 + 0.05) = 34 bursts expected; far from 0 and from every step
  EXPECT_GT(bursts, 10);
  EXPECT_LT(bursts, 80);
  const spoofguard::sim::SimulationResult again = simulate(s);
  EXPECT_EQ(again.metrics.measurement_rejected_steps, nan_rows);
  s.noise_seed = 2;
  EXPECT_NE(simulate(s).metrics.measurement_rejected_steps, nan_rows);
}

// A slower channel: y2 with period 0.2 s at dt 0.05 (phase 0) is NaN on exactly 3 of every 4 steps,
// y1 never; the observer reports those steps as partial (not rejected) and its estimate stays finite.
TEST(ChannelSampling, ASlowChannelIsNanOnThreeOfEveryFourSteps) {
  sm::Scenario s = paper("paper_no_attack");
  s.channels.assign(2, sm::ChannelSampling{});
  s.channels[1].period_steps = 4;
  const spoofguard::sim::SimulationResult r = simulate(s);
  const auto& y1 = r.column("y1");
  const auto& y2 = r.column("y2");
  ASSERT_GT(y2.size(), 100u);
  for (std::size_t k = 0; k < y2.size(); ++k) {
    ASSERT_FALSE(std::isnan(y1[k])) << k;
    ASSERT_EQ(std::isnan(y2[k]), k % 4 != 0) << k;
  }
  EXPECT_EQ(r.metrics.measurement_rejected_steps, 0);
  for (const char* column : {"x_hat", "y_hat", "theta1_hat", "theta2_hat"}) {
    for (double v : r.column(column)) ASSERT_TRUE(std::isfinite(v)) << column;
  }
}

// Per-channel dropouts: bursts of the declared length on their channel alone, the other channel
// untouched; the all-output dropouts of the same scenario draw the same samples as without them.
TEST(ChannelSampling, PerChannelDropoutsAreBurstsOnTheirChannelOnly) {
  sm::Scenario s = paper("paper_no_attack");
  s.channels.assign(2, sm::ChannelSampling{});
  s.channels[0].dropouts = {0.01, 5};
  const spoofguard::sim::SimulationResult r = simulate(s);
  const auto& y1 = r.column("y1");
  const auto& y2 = r.column("y2");
  int nan_rows = 0, run = 0, bursts = 0;
  for (std::size_t k = 0; k <= y1.size(); ++k) {
    const bool nan = k < y1.size() && std::isnan(y1[k]);
    if (k < y1.size()) {
      ASSERT_FALSE(std::isnan(y2[k])) << k;
    }
    if (nan) {
      ++nan_rows, ++run;
    } else if (run > 0) {
      ++bursts;
      if (k < y1.size()) {
        EXPECT_EQ(run % 5, 0) << "burst ending at row " << k;
      }
      run = 0;
    }
  }
  EXPECT_GT(bursts, 10);
  EXPECT_LT(bursts, 80);
  EXPECT_EQ(r.metrics.measurement_rejected_steps, 0);
  s.dropouts = {0.01, 6};  // the all-output dropouts: their own stream, the channel's bursts unchanged
  const spoofguard::sim::SimulationResult both = simulate(s);
  for (std::size_t k = 0; k < y1.size(); ++k) {
    if (std::isnan(y1[k])) {
      ASSERT_TRUE(std::isnan(both.column("y1")[k])) << k;
    }
  }
  EXPECT_GT(both.metrics.measurement_rejected_steps, 0);
}

// Each channel draws its dropouts from its own stream: switching on channel 1's dropouts leaves
// channel 2's bursts where they were.
TEST(ChannelSampling, OneChannelsDropoutsDoNotMoveAnothers) {
  sm::Scenario s = paper("paper_no_attack");
  s.channels.assign(2, sm::ChannelSampling{});
  s.channels[1].dropouts = {0.05, 3};
  const auto lost = [](const sm::Scenario& scenario, Eigen::Index channel) {
    spoofguard::sim::Disturbances d(scenario);
    std::vector<bool> out;
    for (int k = 0; k < 2000; ++k) {
      Eigen::VectorXd y = Eigen::VectorXd::Ones(2);
      d.remove_unsampled(k, y);
      out.push_back(std::isnan(y(channel)));
    }
    return out;
  };
  const std::vector<bool> alone = lost(s, 1), first_kept = lost(s, 0);
  EXPECT_GT(std::count(alone.begin(), alone.end(), true), 50);
  EXPECT_EQ(std::count(first_kept.begin(), first_kept.end(), true), 0);
  s.channels[0].dropouts = {0.2, 2};
  const std::vector<bool> first_lost = lost(s, 0);
  EXPECT_GT(std::count(first_lost.begin(), first_lost.end(), true), 50);
  EXPECT_EQ(lost(s, 1), alone);
}

// The plant gets the applied inputs, the observer the measured ones: with the paper's gains x^ is
// dead reckoning, so it must equal (4)-(6) driven by (1 + s) v and delta + b from the logged inputs.
TEST(OdometryError, TheObserverDeadReckonsWithTheMeasuredInputs) {
  sm::Scenario s = paper("paper_no_attack");
  s.odometry.speed_scale_error = 0.01;
  s.odometry.steering_bias = 0.002;
  const spoofguard::sim::SimulationResult r = simulate(s);
  std::vector<double> v = r.column("v"), delta = r.column("delta");
  for (auto& value : v) value *= 1.01;
  for (auto& value : delta) value += 0.002;
  const Eigen::Vector3d x0(r.column("x_hat")[0], r.column("y_hat")[0], r.column("phi_hat")[0]);
  const auto expected = dead_reckoning(x0, v, delta, s.model.dt, s.model.vehicle.wheelbase);
  double worst = 0;
  for (std::size_t k = 0; k < r.rows(); ++k) {
    worst = std::max(worst, std::abs(r.column("x_hat")[k] - expected[k](0)));
    worst = std::max(worst, std::abs(r.column("phi_hat")[k] - expected[k](2)));
  }
  EXPECT_LT(worst, 1e-9);
  // and the true state follows the applied inputs, so the estimate drifts away from it
  const double drift = std::hypot(r.column("x").back() - r.column("x_hat").back(), r.column("y").back() - r.column("y_hat").back());
  EXPECT_GT(drift, 0.5);
}

TEST(ModelMismatch, ThePlantTurnsWithItsOwnWheelbase) {
  sm::Scenario s = paper("paper_no_attack");
  s.plant_wheelbase = 3.3;
  const spoofguard::sim::SimulationResult r = simulate(s);
  const auto truth = dead_reckoning(s.initial_state, r.column("v"), r.column("delta"), s.model.dt, 3.3);
  for (std::size_t k = 0; k < r.rows(); k += 97) {
    EXPECT_NEAR(r.column("phi")[k], truth[k](2), 1e-9) << k;
    EXPECT_NEAR(r.column("x")[k], truth[k](0), 1e-9) << k;
  }
}

TEST(UnknownStart, TheEstimateStartsOffByTheDeclaredErrorAndKeepsIt) {
  sm::Scenario s = paper("paper_no_attack");
  s.initial_estimate_error = Eigen::Vector3d(0.6, -0.8, 0.0);
  const spoofguard::sim::SimulationResult r = simulate(s);
  EXPECT_NEAR(r.column("x_hat")[0] - r.column("x")[0], 0.6, 1e-12);
  EXPECT_NEAR(r.column("y_hat")[0] - r.column("y")[0], -0.8, 1e-12);
  // A position offset is indistinguishable from an attack (docs/math.md 9.2): the estimator reads it as
  // theta^ = -Phi^+ C x~ = (0.6, -0.8) with the sign of y - C x^, i.e. |theta^| -> 1 m.
  const double theta_norm = std::hypot(r.column("theta1_hat").back(), r.column("theta2_hat").back());
  EXPECT_NEAR(theta_norm, 1.0, 0.05);
  EXPECT_GT(r.metrics.false_alarm_steps, 0);  // 1 m > the 0.3 m threshold: an alarm with no attack
}

TEST(Replay, TheAttackedOutputsRepeatTheSampleAtTheStart) {
  sm::Scenario s = paper("paper_no_attack");
  s.replay_start = 60.0;
  const spoofguard::sim::SimulationResult r = simulate(s);
  const std::size_t start = 1200;  // t = 60 s at dt = 0.05
  ASSERT_DOUBLE_EQ(r.column("t")[start], 60.0);
  for (std::size_t k = start; k < r.rows(); ++k) {
    EXPECT_EQ(r.column("y1")[k], r.column("y1")[start]);
    // theta is what the replay amounts to: y - C x
    EXPECT_NEAR(r.column("theta1")[k], r.column("y1")[k] - r.column("x")[k], 1e-12);
  }
  EXPECT_NE(r.column("y1")[start - 1], r.column("y1")[start]);
  ASSERT_TRUE(r.metrics.alarm_delay_s.has_value());  // the vehicle moves on, the frozen position does not
}

// Wilson-Hilferty against printed chi-square tables (e.g. NIST/SEMATECH e-Handbook 1.3.6.7.4).
TEST(ChiSquare, UpperQuantileMatchesPrintedTables) {
  EXPECT_NEAR(spoofguard::sim::chi_square_upper_quantile(20, 0.01), 37.566, 0.03);
  EXPECT_NEAR(spoofguard::sim::chi_square_upper_quantile(40, 0.001), 73.402, 0.1);
  EXPECT_NEAR(spoofguard::sim::chi_square_upper_quantile(10, 0.05), 18.307, 0.03);
  EXPECT_NEAR(spoofguard::sim::chi_square_upper_quantile(100, 0.05), 124.342, 0.05);
}

namespace {

// The mean over steps first..end-1 of the windowed statistic S_k (the sum of the last W NIS values)
// and its standard deviation if the per-step NIS were independent chi2(m) (variance 2m): the mean is
// (1/n) sum_j c_j NIS_j, c_j the number of windows that hold sample j, so Var = 2m sum_j c_j^2 / n^2
// (about 2m W^2 / n: overlapping windows, not n independent ones).
struct WindowedMean {
  double mean = 0;
  double sd = 0;
};
WindowedMean windowed_mean(const std::vector<double>& statistic, std::size_t first, int window, int m) {
  double sum = 0, c2 = 0;
  const long end = static_cast<long>(statistic.size()), k0 = static_cast<long>(first), W = window;
  for (long k = k0; k < end; ++k) sum += statistic[static_cast<std::size_t>(k)];
  for (long j = k0 - W + 1; j < end; ++j) {
    const double c = static_cast<double>(std::min(end - 1, j + W - 1) - std::max(k0, j) + 1);
    c2 += c * c;
  }
  const double n = static_cast<double>(end - k0);
  return {sum / n, std::sqrt(2.0 * m * c2) / n};
}

// The anchor replayed on a run's logged measurements and inputs, with the noise model it is told.
std::vector<double> replay_chi_square(const sm::Scenario& s, const spoofguard::sim::SimulationResult& r,
                                      const Eigen::VectorXd& assumed_noise_std,
                                      const spoofguard::sim::ChiSquareSettings& settings) {
  spoofguard::sim::ChiSquareDetector detector(s.model, assumed_noise_std, settings);
  detector.initialize(Eigen::Vector3d(r.column("x_hat")[0], r.column("y_hat")[0], r.column("phi_hat")[0]));
  std::vector<double> out;
  for (std::size_t k = 0; k < r.rows(); ++k) {
    out.push_back(detector.step(Eigen::Vector2d(r.column("y1")[k], r.column("y2")[k]),
                                Eigen::Vector2d(r.column("v")[k], r.column("delta")[k])));
  }
  return out;
}

// E[NIS_k] of the anchor on a run whose plant has no process noise (exact model and odometry), to
// first order in the estimation error: the filter's own P_k, S_k = C P_k C^T + R and gain G_k (its
// recursion written again here, linearized at the logged true state), and the true error
// covariance propagated through the same gains, Sigma+ = (I - G C) Sigma- (I - G C)^T + G R_true G^T,
// Sigma-_{k+1} = F_k Sigma+ F_k^T (no process noise), E[NIS_k] = tr(S_k^-1 (C Sigma-_k C^T + R_true)).
// The filter's fictitious process noise makes it conservative: E[NIS] is below m.
std::vector<double> expected_nis(const sm::Scenario& s, const spoofguard::sim::SimulationResult& r,
                                 const spoofguard::sim::ChiSquareSettings& settings, double assumed_std,
                                 double true_std) {
  const Eigen::MatrixXd C = s.model.C;
  const Eigen::Matrix2d R = assumed_std * assumed_std * Eigen::Matrix2d::Identity();
  const Eigen::Matrix2d R_true = true_std * true_std * Eigen::Matrix2d::Identity();
  const double qp = settings.process_noise_position, qh = settings.process_noise_heading;
  const Eigen::Matrix3d process = Eigen::Vector3d(qp * qp, qp * qp, qh * qh).asDiagonal();
  Eigen::Matrix3d P = process;
  P(0, 0) = std::max(P(0, 0), R(0, 0));
  P(1, 1) = std::max(P(1, 1), R(1, 1));
  Eigen::Matrix3d Sigma = P;
  std::vector<double> out;
  for (std::size_t k = 0; k < r.rows(); ++k) {
    const Eigen::Matrix2d S = C * P * C.transpose() + R;
    const Eigen::Matrix2d S_inv = S.inverse();
    out.push_back((S_inv * (C * Sigma * C.transpose() + R_true)).trace());
    const Eigen::Matrix<double, 3, 2> G = P * C.transpose() * S_inv;
    const Eigen::Matrix3d J = Eigen::Matrix3d::Identity() - G * C;
    P = J * P;
    Sigma = J * Sigma * J.transpose() + G * R_true * G.transpose();
    Eigen::Matrix3d F = Eigen::Matrix3d::Identity();
    const double dt = s.model.dt, v = r.column("v")[k], phi = r.column("phi")[k];
    F(0, 2) = -dt * v * std::sin(phi);
    F(1, 2) = dt * v * std::cos(phi);
    P = F * P * F.transpose() + process;
    Sigma = F * Sigma * F.transpose();
  }
  return out;
}

// The expectation of windowed_mean's mean from the per-step expectations.
double windowed_expectation(const std::vector<double>& nis, std::size_t first, int window) {
  double sum = 0;
  for (std::size_t k = first; k < nis.size(); ++k) {
    for (std::size_t j = k + 1 - static_cast<std::size_t>(window); j <= k; ++j) sum += nis[j];
  }
  return sum / static_cast<double>(nis.size() - first);
}

}  // namespace

// Under its own measurement-noise model (no attack, exact model, known start) the windowed NIS has
// the mean the covariance analysis predicts (expected_nis: below W m = 40 because the plant lacks
// the filter's process noise), to within 4 standard deviations of the windowed mean
// (2m per step is an upper estimate of Var NIS: S^-1 Cov(innovation) has eigenvalues near 0.9, and
// the lag correlations of the innovations, below 0.1, add a few percent); a 10 % error in the noise
// covariance lies outside that bound.
TEST(ChiSquare, WindowedNisHasItsChiSquareMeanWithoutAttack) {
  sm::Scenario s = paper("paper_no_attack");
  s.noise_std = Eigen::Vector2d(0.1, 0.1);
  spoofguard::sim::SimulationOptions options;
  options.record_detector_trace = true;
  options.run_chi_square = true;
  const spoofguard::models::GainsRecord gains = spoofguard::models::load_gains_record(s.gains_file, s.model);
  const spoofguard::sim::SimulationResult r = spoofguard::sim::simulate(s, gains, options);
  const int m = 2, W = options.chi_square.window;
  const std::size_t first = 200;
  const WindowedMean nominal = windowed_mean(r.trace.chi_square, first, W, m);
  const double dof = W * m;
  const double expected = windowed_expectation(expected_nis(s, r, options.chi_square, 0.1, 0.1), first, W);
  EXPECT_NEAR(nominal.mean, expected, 4 * nominal.sd);
  EXPECT_FALSE(r.metrics.chi_square_first_false_alarm_s.has_value());
  // The replay of the same run reproduces the simulator's trace once the start is forgotten.
  const std::vector<double> replayed = replay_chi_square(s, r, s.noise_std, options.chi_square);
  double gap = 0;
  for (std::size_t k = first; k < replayed.size(); ++k) gap = std::max(gap, std::abs(replayed[k] - r.trace.chi_square[k]));
  EXPECT_LT(gap, 1e-6 * dof);
  // Negative control: the noise std scaled by sqrt(1.1) (its covariance by 1.1) with the anchor
  // still told 0.1: the same bound must fail.
  sm::Scenario louder = s;
  louder.noise_std *= std::sqrt(1.1);
  const spoofguard::sim::SimulationResult loud = spoofguard::sim::simulate(louder, gains, options);
  const WindowedMean mismatched = windowed_mean(replay_chi_square(louder, loud, s.noise_std, options.chi_square), first, W, m);
  EXPECT_GT(std::abs(mismatched.mean - expected), 4 * nominal.sd) << mismatched.mean;
}

// The anchor's known profile (docs/robustness.md): a step shows in the next innovations; with a
// loose process noise (0.02 m, 0.005 rad per step, the earlier hand tuning) a slow drift is
// followed by the EKF as if it were motion and never shows.
TEST(ChiSquare, DetectsAStepAtOnceAndMissesASlowDrift) {
  sm::Scenario s = paper("paper_no_attack");
  s.noise_std = Eigen::Vector2d(0.1, 0.1);
  spoofguard::sim::SimulationOptions options;
  options.run_chi_square = true;
  options.chi_square.process_noise_position = 0.02;
  options.chi_square.process_noise_heading = 0.005;
  const spoofguard::models::GainsRecord gains = spoofguard::models::load_gains_record(s.gains_file, s.model);
  s.attack[0].components = {component(sm::AttackComponent::Kind::kStep, 3.0)};
  const spoofguard::sim::SimulationResult stepped = spoofguard::sim::simulate(s, gains, options);
  ASSERT_TRUE(stepped.metrics.chi_square_delay_s.has_value());
  EXPECT_LT(*stepped.metrics.chi_square_delay_s, 0.2);
  EXPECT_FALSE(stepped.metrics.chi_square_first_false_alarm_s.has_value());

  s.attack[0].components = {component(sm::AttackComponent::Kind::kDrift, 0.05)};
  const spoofguard::sim::SimulationResult drifted = spoofguard::sim::simulate(s, gains, options);
  EXPECT_FALSE(drifted.metrics.chi_square_delay_s.has_value());
  ASSERT_TRUE(drifted.metrics.alarm_delay_s.has_value());  // the attack estimator does see it (6 m by the end)
}

// The default process noise, derived from the declared odometry error (docs/robustness.md, "The
// anchors' process noise"), no longer lets the EKF follow a 0.2 m/s drift as motion: the nominal
// chi-square detects it, where the earlier loose hand tuning (0.02 m, 5 mrad per step) misses it;
// neither raises before the onset.
TEST(ChiSquare, DefaultProcessNoiseDetectsADriftTheLooseTuningMisses) {
  sm::Scenario s = paper("paper_no_attack");
  s.noise_std = Eigen::Vector2d(0.1, 0.1);
  s.odometry.speed_scale_error = 0.01;  // the default campaign's bounds
  s.odometry.speed_noise_std = 0.01;
  s.odometry.steering_bias = 0.001;
  s.odometry.steering_noise_std = 0.002;
  s.attack[0].components = {component(sm::AttackComponent::Kind::kDrift, 0.2)};
  const spoofguard::models::GainsRecord gains = spoofguard::models::load_gains_record(s.gains_file, s.model);
  spoofguard::sim::SimulationOptions derived;
  derived.run_chi_square = true;
  const spoofguard::sim::SimulationResult found = spoofguard::sim::simulate(s, gains, derived);
  ASSERT_TRUE(found.metrics.chi_square_delay_s.has_value());
  EXPECT_FALSE(found.metrics.chi_square_first_false_alarm_s.has_value());
  spoofguard::sim::SimulationOptions loose = derived;
  loose.chi_square.process_noise_position = 0.02;
  loose.chi_square.process_noise_heading = 0.005;
  loose.chi_square.declared = spoofguard::sim::AnchorErrors{};  // the hand tuning alone
  const spoofguard::sim::SimulationResult missed = spoofguard::sim::simulate(s, gains, loose);
  EXPECT_FALSE(missed.metrics.chi_square_delay_s.has_value());
  EXPECT_FALSE(missed.metrics.chi_square_first_false_alarm_s.has_value());
}

// Each disturbance has its own stream: switching odometry noise on must leave the measurement-noise
// samples y - C x exactly as they were (a normal distribution shared by both streams hands its cached
// second value of a pair from one stream to the other).
TEST(OdometryError, OdometryNoiseLeavesTheMeasurementNoiseSamplesUnchanged) {
  sm::Scenario s = paper("paper_no_attack");
  s.noise_std = Eigen::VectorXd::Constant(s.model.m(), 0.1);
  s.noise_seed = 7;
  auto noise_samples = [](const spoofguard::sim::SimulationResult& r) {
    std::vector<double> samples;
    for (std::size_t k = 0; k < r.rows(); ++k) {
      samples.push_back(r.column("y1")[k] - r.column("x")[k]);
      samples.push_back(r.column("y2")[k] - r.column("y")[k]);
    }
    return samples;
  };
  const std::vector<double> quiet = noise_samples(simulate(s));
  s.odometry.speed_noise_std = 0.01;  // one odometry draw per step: an odd count shows the leak
  const std::vector<double> with_odometry = noise_samples(simulate(s));
  ASSERT_EQ(with_odometry.size(), quiet.size());
  int differing = 0;
  for (std::size_t i = 0; i < quiet.size(); ++i) differing += std::abs(with_odometry[i] - quiet[i]) > 1e-9;
  EXPECT_EQ(differing, 0) << "of " << quiet.size() << " samples";
  double sum = 0;
  for (double value : quiet) sum += value * value;
  EXPECT_NEAR(std::sqrt(sum / static_cast<double>(quiet.size())), 0.1, 0.01);  // the noise is there
}
