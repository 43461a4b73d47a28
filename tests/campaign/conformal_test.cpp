// The conformal threshold and the Kaplan-Meier mean time to a false alarm (docs/robustness.md,
// "The conformal threshold"), and --calibrate's calibration on the default campaign's realistic
// disturbances (noise, odometry error, model mismatch, unknown start, dropouts).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "spoofguard/campaign/calibration.hpp"
#include "spoofguard/common/error.hpp"
#include "spoofguard/models/campaign.hpp"

namespace sc = spoofguard::campaign;

// The rank on a hand example: 5 levels, ceil((1 - target) 6).
TEST(Conformal, TakesTheExactRankOnAHandExample) {
  const std::vector<double> levels{5, 1, 4, 2, 3};
  EXPECT_EQ(sc::conformal_rank(5, 0.2), 5u);                  // ceil(4.8)
  EXPECT_EQ(sc::conformal_threshold(levels, 0.2).value(), 5);
  EXPECT_EQ(sc::conformal_rank(5, 0.34), 4u);                 // ceil(3.96)
  EXPECT_EQ(sc::conformal_threshold(levels, 0.34).value(), 4);
  EXPECT_EQ(sc::conformal_rank(5, 0.5), 3u);                  // ceil(3.0): exact products do not round up
  EXPECT_EQ(sc::conformal_threshold(levels, 0.5).value(), 3);
  EXPECT_EQ(sc::conformal_rank(5, 0.1), 6u);                  // ceil(5.4) > 5: no finite threshold
  EXPECT_FALSE(sc::conformal_threshold(levels, 0.1).has_value());
  // The smallest n with ceil((1 - t)(n + 1)) <= n, i.e. n >= (1 - t) / t.
  EXPECT_EQ(sc::smallest_conformal_sample(0.1), 9u);
  EXPECT_EQ(sc::smallest_conformal_sample(0.01), 99u);
  EXPECT_EQ(sc::smallest_conformal_sample(0.3), 3u);          // (1 - 0.3) / 0.3 = 2.33
  EXPECT_EQ(sc::smallest_conformal_sample(0.5), 1u);
}

// The rank against exact integer arithmetic: for target = k / 1000, ceil((1000 - k)(n + 1) / 1000);
// a target above 1 is clamped (rank 0), and on levels with many ties the threshold is the rank-th
// smallest of the sorted levels, so at most n - rank levels lie above it.
TEST(Conformal, RankAgreesWithIntegerArithmeticAndHandlesTiesAndTargetsAboveOne) {
  for (std::size_t n : {1u, 9u, 10u, 99u, 120u, 999u, 4095u}) {
    for (long long k = 1; k < 1000; k += 7) {
      const long long numerator = (1000 - k) * static_cast<long long>(n + 1);
      const auto expected = static_cast<std::size_t>((numerator + 999) / 1000);
      EXPECT_EQ(sc::conformal_rank(n, static_cast<double>(k) / 1000.0), expected) << n << " " << k;
    }
  }
  EXPECT_EQ(sc::conformal_rank(10, 1.0), 0u);
  EXPECT_EQ(sc::conformal_rank(10, 1.5), 0u);
  EXPECT_EQ(sc::conformal_threshold({1, 2, 3}, 1.5).value(), -std::numeric_limits<double>::infinity());
  EXPECT_EQ(sc::conformal_rank(10, -0.5), 11u);
  // 300 levels in {0, 1, 2, 3} (ties everywhere).
  std::vector<double> levels;
  for (int i = 0; i < 300; ++i) levels.push_back(static_cast<double>((i * 7) % 4));
  std::vector<double> sorted = levels;
  std::sort(sorted.begin(), sorted.end());
  for (double target : {0.01, 0.1, 0.25, 0.5, 0.75, 0.9}) {
    const std::size_t rank = sc::conformal_rank(levels.size(), target);
    ASSERT_GE(rank, 1u);
    ASSERT_LE(rank, levels.size());
    const double threshold = sc::conformal_threshold(levels, target).value();
    EXPECT_EQ(threshold, sorted[rank - 1]) << target;
    const auto above = std::count_if(levels.begin(), levels.end(), [&](double l) { return l > threshold; });
    EXPECT_LE(static_cast<std::size_t>(above), levels.size() - rank) << target;
  }
}

// A fresh exchangeable level exceeds the threshold with probability (n + 1 - r) / (n + 1) <= target
// (continuous levels: no ties). Many independent repetitions with fixed seeds, each with its own
// calibration sample and one fresh level: the exceedance rate is within 3 binomial standard
// deviations of that value, so at most target + 3 sigma, and not trivially below it.
TEST(Conformal, MeetsItsTargetOnHeldOutDrawsWithinBinomialSlack) {
  struct Case {
    std::size_t n;
    double target;
    bool exponential;
  };
  for (const Case c : {Case{19, 0.1, false}, Case{60, 0.05, true}, Case{120, 0.01, true}, Case{33, 0.2, false}}) {
    std::mt19937_64 generator(1000 + c.n);
    std::exponential_distribution<double> exponential(2.0);
    std::normal_distribution<double> normal(3.0, 1.5);
    auto draw = [&] { return c.exponential ? exponential(generator) : normal(generator); };
    constexpr int kRepetitions = 8000;
    int exceeded = 0;
    std::vector<double> levels(c.n);
    for (int rep = 0; rep < kRepetitions; ++rep) {
      for (double& level : levels) level = draw();
      const double threshold = sc::conformal_threshold(levels, c.target).value();
      exceeded += draw() > threshold;
    }
    const double rate = static_cast<double>(exceeded) / kRepetitions;
    const double r = static_cast<double>(sc::conformal_rank(c.n, c.target));  // the integer route: the test above
    const double exact = (static_cast<double>(c.n) + 1 - r) / static_cast<double>(c.n + 1);
    ASSERT_LE(exact, c.target + 1e-12);
    const double sigma = std::sqrt(c.target * (1 - c.target) / kRepetitions);
    EXPECT_LE(rate, c.target + 3 * sigma) << c.n << " " << c.target;
    EXPECT_NEAR(rate, exact, 3 * std::sqrt(exact * (1 - exact) / kRepetitions) + 1e-12) << c.n << " " << c.target;
  }
}

// Kaplan-Meier by hand: alarms at 2 and 5, censored at 3 and at the end 10 (tau = 10), 4 runs.
// S = 1 on [0, 2), 1 - 1/4 = 3/4 on [2, 5) (4 at risk at 2; the censoring at 3 leaves 2 at risk
// at 5), 3/4 (1 - 1/2) = 3/8 on [5, 10]: the area is 2 + 3 (3/4) + 5 (3/8) = 6.125.
TEST(KaplanMeier, RestrictedMeanWithCensoringByHand) {
  const std::vector<sc::AlarmTime> runs{{2, true}, {3, false}, {5, true}, {10, false}};
  EXPECT_DOUBLE_EQ(sc::kaplan_meier_restricted_mean(runs, 10), 6.125);
  // Restricted to tau = 4: 2 + 2 (3/4) = 3.5.
  EXPECT_DOUBLE_EQ(sc::kaplan_meier_restricted_mean(runs, 4), 3.5);
  // A tie: alarm and censoring at 4 (the alarm first: both at risk), then an alarm at 6, tau 8.
  // S = 1 on [0, 4), 1 - 1/3 = 2/3 on [4, 6), 0 on [6, 8]: 4 + 2 (2/3).
  const std::vector<sc::AlarmTime> tied{{4, false}, {4, true}, {6, true}};
  EXPECT_DOUBLE_EQ(sc::kaplan_meier_restricted_mean(tied, 8), 4 + 4.0 / 3.0);
  // No alarm at all: tau (a lower bound on the mean).
  EXPECT_DOUBLE_EQ(sc::kaplan_meier_restricted_mean({{7, false}, {7, false}}, 7), 7);
}

// Without censoring before tau the restricted mean is the plain mean of min(T, tau).
TEST(KaplanMeier, WithoutCensoringIsThePlainMeanOfTheTruncatedTimes) {
  std::mt19937_64 generator(7);
  std::exponential_distribution<double> exponential(0.02);
  const double tau = 60;
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<sc::AlarmTime> runs;
    double sum = 0;
    for (int i = 0; i < 30 + trial; ++i) {
      const double t = std::round(exponential(generator) * 4) / 4;  // some ties
      sum += std::min(t, tau);
      runs.push_back(t < tau ? sc::AlarmTime{t, true} : sc::AlarmTime{tau, false});  // censored at the run's end
    }
    EXPECT_NEAR(sc::kaplan_meier_restricted_mean(runs, tau), sum / static_cast<double>(runs.size()), 1e-9) << trial;
  }
}

namespace {

spoofguard::models::Campaign short_default_campaign(int runs, double target) {
  spoofguard::models::Campaign campaign =
      spoofguard::models::load_campaign(std::string(SPOOFGUARD_SOURCE_DIR) + "/models/campaigns/default.toml");
  campaign.runs = runs;
  campaign.base.duration = 12.0;
  for (auto& family : campaign.families) family.start = {4.0, 6.0};
  campaign.calibration.target_false_alarm_rate = target;
  campaign.calibration.persistence = {1, 10};
  return campaign;
}

}  // namespace

// --calibrate on the realistic disturbances of models/campaigns/default.toml (few short runs).
TEST(Calibrate, WorksOnTheDefaultCampaignsRealisticDisturbances) {
  const spoofguard::models::Campaign campaign = short_default_campaign(64, 0.25);
  const auto& d = campaign.disturbances;
  ASSERT_GT(d.noise_std.high, 0);
  ASSERT_GT(d.speed_scale_error.high, 0);
  ASSERT_GT(d.wheelbase_error.high, 0);
  ASSERT_GT(d.initial_error.high, 0);
  ASSERT_GT(d.dropout_rate.high, 0);
  const spoofguard::models::GainsRecord gains =
      spoofguard::models::load_gains_record(campaign.base.gains_file, campaign.base.model);
  std::vector<int> indices(static_cast<std::size_t>(campaign.runs));
  for (int i = 0; i < campaign.runs; ++i) indices[static_cast<std::size_t>(i)] = i;
  std::vector<spoofguard::sim::DetectorTrace> traces;
  const auto records = sc::run_campaign(campaign, gains, indices, 0, {}, &traces);
  const sc::CalibrationResult result = sc::calibrate(campaign, records, traces);
  ASSERT_GE(result.calibration_runs, 3);
  EXPECT_EQ(result.conformal_rank, sc::conformal_rank(static_cast<std::size_t>(result.calibration_runs), 0.25));
  for (const sc::DetectorEvaluation* e : {&result.alarm, &result.chi_square_calibrated, &result.cusum}) {
    EXPECT_TRUE(std::isfinite(e->threshold));
    EXPECT_GT(e->threshold, 0);
    // The conformal rank of n leaves at most n + 1 - r calibration runs above the threshold.
    EXPECT_LE(e->calibration_rate * result.calibration_runs,
              result.calibration_runs - static_cast<double>(result.conformal_rank) + 1e-9);
    const sc::MeanTimeToFalseAlarm& m = e->mean_time_to_false_alarm;
    EXPECT_EQ(m.runs, result.held_out_runs);
    EXPECT_NEAR(m.restricted_to_s, 12.0, 1e-9);
    EXPECT_GE(m.restricted_mean_s, 0);
    EXPECT_LE(m.restricted_mean_s, m.restricted_to_s + 1e-9);
    if (m.alarms == 0) {
      EXPECT_EQ(m.restricted_mean_s, m.restricted_to_s);  // (an alarm at tau leaves it tau too)
    }
    EXPECT_FALSE(e->families.empty());
  }
  EXPECT_NE(sc::calibration_json(result).find("\"kaplan_meier_restricted_mean_s\""), std::string::npos);

  // Too few calibration runs for the target: bad input naming the campaign file and "campaign.runs".
  spoofguard::models::Campaign strict = campaign;
  strict.calibration.target_false_alarm_rate = 0.01;
  try {
    sc::calibrate(strict, records, traces);
    FAIL() << "expected an InputError";
  } catch (const spoofguard::common::InputError& e) {
    EXPECT_EQ(e.key(), "campaign.runs");
    EXPECT_EQ(e.file(), campaign.source.string());
    EXPECT_NE(std::string(e.what()).find("at least 99 attack-free calibration runs"), std::string::npos) << e.what();
  }
}
