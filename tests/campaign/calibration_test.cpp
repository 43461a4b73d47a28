// Alarm calibration (docs/robustness.md): the rule on traces is the runtime alarm's, the chosen
// alarm reaches its target on held-out runs, and the written model, run through the simulator's own
// alarm, raises on exactly the runs the calibration predicted.
#include "spoofguard/campaign/calibration.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>

#include "spoofguard/models/campaign.hpp"
#include "spoofguard/common/input_file.hpp"
#include "spoofguard/common/number_text.hpp"
#include "spoofguard/runtime/alarm.hpp"
#include "spoofguard/sim/simulation.hpp"

namespace fs = std::filesystem;
namespace sm = spoofguard::models;

namespace {

std::string campaign_text(double target) {
  return "[campaign]\nname = \"calibration\"\nscenario = \"" + std::string(SPOOFGUARD_SOURCE_DIR) +
         "/models/scenarios/paper_observer_feedback.toml\"\nruns = 160\nseed = 21\nduration = 12.0\n"
         "[disturbances]\nnoise_std = 0.1\n"
         "[[family]]\nname = \"none\"\nkind = \"none\"\nweight = 3\n"
         "[[family]]\nname = \"drift\"\nkind = \"drift\"\nrate = 0.2\nstart = [2.0, 6.0]\n"
         "[calibration]\ntarget_false_alarm_rate = " + std::to_string(target) + "\npersistence = [1, 5, 20]\n";
}

sm::Campaign load(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / "spoofguard_calibration_test";
  fs::create_directories(dir);
  std::ofstream(dir / name) << text;
  return sm::load_campaign(dir / name);
}

std::vector<int> all_runs(int runs) {
  std::vector<int> indices;
  for (int i = 0; i < runs; ++i) indices.push_back(i);
  return indices;
}

}  // namespace

// first_raise is the runtime AttackAlarm's raising rule, checked step by step on random traces.
TEST(Calibration, FirstRaiseIsTheRuntimeAlarmRule) {
  std::mt19937_64 generator(3);
  std::uniform_real_distribution<double> value(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<double> trace(60);
    for (double& v : trace) v = value(generator);
    const int persistence = 1 + trial % 6;
    const double threshold = 0.3 + 0.1 * (trial % 5);
    const spoofguard::runtime::AlarmParameters<double> parameters{threshold, 0.0, persistence, 1000000};
    spoofguard::runtime::AttackAlarm<double> alarm(parameters);
    std::optional<std::size_t> expected;
    for (std::size_t k = 0; k < trace.size() && !expected; ++k) {
      if (alarm.update_norm(trace[k])) expected = k;
    }
    EXPECT_EQ(spoofguard::campaign::first_raise(trace, threshold, persistence), expected) << trial;
    // the sustained level is the threshold below which this persistence raises
    const double level = spoofguard::campaign::sustained_level(trace, persistence);
    EXPECT_TRUE(spoofguard::campaign::first_raise(trace, level - 1e-12, persistence).has_value());
    EXPECT_FALSE(spoofguard::campaign::first_raise(trace, level, persistence).has_value());
  }
}

TEST(Calibration, ReachesItsTargetOnHeldOutRunsAndTheWrittenModelAgrees) {
  const double target = 0.05;
  const sm::Campaign campaign = load("calibration.toml", campaign_text(target));
  const spoofguard::models::GainsRecord gains = spoofguard::models::load_gains_record(campaign.base.gains_file, campaign.base.model);
  std::vector<spoofguard::sim::DetectorTrace> traces;
  const auto records = spoofguard::campaign::run_campaign(campaign, gains, all_runs(campaign.runs), 0, {}, &traces);
  const spoofguard::campaign::CalibrationResult result = spoofguard::campaign::calibrate(campaign, records, traces);
  ASSERT_GT(result.held_out_runs, 40);
  EXPECT_LE(result.alarm.calibration_rate, target);
  // Held out: binomial with n ~ 60 and p <= 0.05 stays below 0.05 + 4 standard deviations.
  const double slack = 4 * std::sqrt(target * (1 - target) / result.held_out_runs);
  EXPECT_LE(result.alarm.held_out_rate, target + slack);
  // Not trivially safe: the model's own 0.3 m / 5 steps raises on far more of these noisy runs.
  EXPECT_GT(result.alarm.threshold, 0.1);
  sm::Campaign calibrated = campaign;

  // The model file written with the calibrated [alarm], run through the simulator's runtime alarm.
  const std::string text = spoofguard::campaign::calibrated_model_text(spoofguard::common::read_input_file(campaign.base.model_file),
                                                     campaign.base.model_file.string(), campaign.base.model,
                                                     result.alarm.threshold, result.alarm.persistence);
  // Each calibrated value says where it came from, in words that name no tool's flag.
  EXPECT_THAT(text, ::testing::HasSubstr(spoofguard::common::text::exact(result.alarm.threshold) +
                                         "  # alarm calibration (calibration.json)"));
  const fs::path model_file = fs::temp_directory_path() / "spoofguard_calibration_test" / "car_like_paper.toml";
  std::ofstream(model_file) << text;
  sm::replace_model(calibrated, model_file, model_file.string(), "model");
  EXPECT_EQ(calibrated.base.model.alarm.threshold, result.alarm.threshold);
  EXPECT_EQ(calibrated.base.model.alarm.on_steps, result.alarm.persistence);
  const auto rerun = spoofguard::campaign::run_campaign(calibrated, gains, all_runs(campaign.runs), 0, {});
  int held_out = 0, raised = 0, raised_by_default = 0;
  for (const auto& r : records) raised_by_default += !r.setup.attack_start && r.setup.run % 2 == 1 && r.first_false_alarm_s;
  for (const auto& r : rerun) {
    if (r.setup.attack_start || r.setup.run % 2 == 0) continue;
    ++held_out;
    raised += r.first_false_alarm_s.has_value();
  }
  EXPECT_EQ(held_out, result.held_out_runs);
  EXPECT_DOUBLE_EQ(static_cast<double>(raised) / held_out, result.alarm.held_out_rate);
  EXPECT_GT(raised_by_default, 2 * raised);
  // and the delays the calibration reports are the simulator's
  std::vector<double> delays;
  for (const auto& r : rerun) {
    if (r.setup.attack_start && r.alarm_delay_s && !r.first_false_alarm_s) delays.push_back(*r.alarm_delay_s);
  }
  std::sort(delays.begin(), delays.end());
  ASSERT_EQ(result.alarm.families.size(), 1u);
  EXPECT_EQ(result.alarm.families[0].delays.size(), delays.size());
  for (std::size_t i = 0; i < delays.size(); ++i) EXPECT_NEAR(result.alarm.families[0].delays[i], delays[i], 1e-9);
}

TEST(Calibration, RewritesOnlyTheAlarmTableOfTheModelFile) {
  const sm::Campaign campaign = load("rewrite.toml", campaign_text(0.0));
  const std::string out = spoofguard::campaign::calibrated_model_text(spoofguard::common::read_input_file(campaign.base.model_file), "m.toml",
                                                    campaign.base.model, 0.75, 12);
  const sm::Model model = sm::parse_model(out, "m.toml");
  EXPECT_EQ(model.alarm.threshold, 0.75);
  EXPECT_EQ(model.alarm.clear_threshold, 0.375);  // the model's ratio 0.15 / 0.3
  EXPECT_EQ(model.alarm.on_steps, 12);
  EXPECT_EQ(model.alarm.off_steps, campaign.base.model.alarm.off_steps);
  EXPECT_EQ(model.C, campaign.base.model.C);
  EXPECT_EQ(model.name, campaign.base.model.name);
}

// The line matching by hand: spacing, trailing comments (kept as "was:"), a table header with a
// comment after it, and keys that only start like the ones rewritten are left alone.
TEST(Calibration, RewritesKeysWithSpacingAndCommentsAndLeavesLookAlikesAlone) {
  const sm::Campaign campaign = load("rewrite_comments.toml", campaign_text(0.0));
  const std::string original = spoofguard::common::read_input_file(campaign.base.model_file);
  const std::size_t table = original.find("[alarm]");
  ASSERT_NE(table, std::string::npos);
  const std::size_t end = original.find("\n[", table + 1);
  std::string alarm_table =
      "  [ alarm ]   # the detector\n"
      "threshold\t=  0.3   # hand-tuned\n"
      "   on_steps=5\n"
      "clear_threshold = 0.15\n"
      "off_steps = 7\n";
  const std::string text = original.substr(0, table) + alarm_table + (end == std::string::npos ? "" : original.substr(end + 1));
  const sm::Model before = sm::parse_model(text, "m.toml");
  const std::string out = spoofguard::campaign::calibrated_model_text(text, "m.toml", before, 0.5, 9);
  EXPECT_THAT(out, ::testing::HasSubstr("threshold\t=  0.5  # alarm calibration (calibration.json) (was:  hand-tuned)\n"));
  EXPECT_THAT(out, ::testing::HasSubstr("   on_steps=9  # alarm calibration (calibration.json)\n"));
  EXPECT_THAT(out, ::testing::HasSubstr("clear_threshold = 0.25  # alarm calibration (calibration.json)\n"));
  EXPECT_THAT(out, ::testing::HasSubstr("off_steps = 7\n"));
  const sm::Model model = sm::parse_model(out, "m.toml");
  EXPECT_EQ(model.alarm.threshold, 0.5);
  EXPECT_EQ(model.alarm.clear_threshold, 0.25);
  EXPECT_EQ(model.alarm.on_steps, 9);
  EXPECT_EQ(model.alarm.off_steps, 7);
}
