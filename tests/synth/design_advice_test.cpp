// Tests for synth/src/design_advice.cpp (docs/synth.md, "Advice"): the changes tried on a refusal,
// in a fixed order of preference, each as the model file key a user edits (read back here by the model reader, the
// independent route); the paper's sensors, which no such change can help (the heading is not
// observable); and the bounds of the search.
#include "spoofguard/synth/design_advice.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <regex>
#include <string>

#include "model_settings.hpp"
#include "spoofguard/common/error.hpp"

namespace spoofguard::synth {
namespace {

using ::testing::HasSubstr;
using test_support::sedan_54kmh_model_text;
using test_support::with_setting;

std::string file_text(const std::string& relative) {
  std::ifstream in(std::string(SPOOFGUARD_SOURCE_DIR) + "/" + relative);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// The paper's sensors (C = [I_2 0]) with valid constants: (27) is infeasible for the heading.
models::Model paper_model_with_valid_constants() {
  std::string text = file_text("models/car_like_paper.toml");
  for (const char* key : {"rho", "beta", "eta"}) {
    text = std::regex_replace(text, std::regex(std::string(R"(\n)") + key + R"( = [^\n]*)"),
                              std::string("\n") + key + " = \"auto\"");
  }
  return models::parse_model(text, "paper_auto.toml");
}

TEST(DesignAdvice, ThePaperSensorsNeedAHeadingSensorAndNoTrialRuns) {
  const models::Model model = paper_model_with_valid_constants();
  const SynthesisReport r = synthesize(model);
  ASSERT_EQ(r.outcome, SynthesisOutcome::kInfeasible) << r.summary;
  ASSERT_TRUE(r.advice.has_value());
  EXPECT_TRUE(r.advice->trials.empty());  // nothing to try: (A, C) is the obstacle
  EXPECT_EQ(r.advice->nearest, -1);
  EXPECT_THAT(r.advice->conclusion, HasSubstr("needs a heading sensor"));
  EXPECT_THAT(r.advice->conclusion, HasSubstr("phi"));
  EXPECT_THAT(synthesis_report_table(r), HasSubstr("  advice         no change of A_f, dt"));
  // The heading model measures the heading: nothing stands in the way there.
  EXPECT_EQ(why_no_change_helps(models::load_model(SPOOFGUARD_SOURCE_DIR "/models/car_like_heading.toml")), "");
}

TEST(DesignAdvice, ChangesAreInTheOrderOfPreferenceAndReadBackAsTheModelTheyRun) {
  const models::Model sedan = models::parse_model(sedan_54kmh_model_text(0.05, 10), "sedan.toml");
  SynthesisOptions options;
  const std::vector<DesignChange> changes = design_changes(sedan, options);
  // dt A_f = 0.5: A_f x 4 would give dt A_f = 2, where the filter (9) no longer contracts.
  std::vector<std::string> keys;
  for (const DesignChange& c : changes) {
    std::string k;
    for (const ModelSetting& s : c.trial.settings) k += (k.empty() ? "" : "+") + s.key;
    keys.push_back(k);
  }
  const std::vector<std::string> expected = {"sensors.A_f", "sensors.A_f", "model.dt+sensors.A_f", "model.dt",
                                             "synthesis.certificate", "sensors.Phi", "sensors.Phi"};
  EXPECT_EQ(keys, expected);
  EXPECT_EQ(changes[0].trial.settings[0].value, "[[20, 0, 0], [0, 20, 0], [0, 0, 20]]");
  EXPECT_EQ(changes[2].trial.settings[0].value, "0.025");
  for (const DesignChange& c : changes) {
    std::string text = sedan_54kmh_model_text(0.05, 10);
    for (const ModelSetting& s : c.trial.settings) text = with_setting(text, s.key, s.value);
    const models::Model read_back = models::parse_model(text, "changed.toml");
    EXPECT_EQ(read_back.dt, c.model.dt) << c.trial.change;
    EXPECT_EQ(read_back.A_f, c.model.A_f) << c.trial.change;
    EXPECT_EQ(read_back.Phi, c.model.Phi) << c.trial.change;
    EXPECT_EQ(read_back.synthesis.certificate, c.model.synthesis.certificate) << c.trial.change;
    EXPECT_EQ(read_back.sample_period_steps, c.model.sample_period_steps) << c.trial.change;  // every step
    EXPECT_FALSE(c.options.advice.search) << "a trial must not advise in turn";
    EXPECT_TRUE(c.trial.option.empty()) << "the certificate came from the model file";
  }
  // A fixed dt leaves the sample time alone; an explicit certificate must change as an option too.
  options.advice.sample_time_may_change = false;
  options.certificate = models::SynthesisCertificate::kPaper;
  const std::vector<DesignChange> fixed = design_changes(sedan, options);
  ASSERT_EQ(fixed.size(), expected.size() - 2);
  for (const DesignChange& c : fixed) {
    for (const ModelSetting& s : c.trial.settings) EXPECT_NE(s.key, "model.dt") << c.trial.change;
  }
  EXPECT_EQ(fixed[2].trial.option, kCertificate);
  EXPECT_EQ(fixed[2].options.certificate, models::SynthesisCertificate::kRealizable);
  // Asked for "realizable" already: no certificate change to offer.
  options.certificate = models::SynthesisCertificate::kRealizable;
  for (const DesignChange& c : design_changes(sedan, options)) {
    for (const ModelSetting& s : c.trial.settings) EXPECT_NE(s.key, "synthesis.certificate");
  }
}

TEST(DesignAdvice, AHalvedSampleTimeKeepsASlowSourceAtItsRate) {
  // The heading at 10 Hz on the 20 Hz sedan: 2 steps of dt = 0.05; at dt = 0.025 the same 0.1 s is 4
  // steps, as the model reader computes from the file with the trial's settings typed in.
  const std::string text =
      with_setting(sedan_54kmh_model_text(0.05, 10), "sensors.sample_period", "[0.05, 0.05, 0.1]");
  const models::Model slow_heading = models::parse_model(text, "slow_heading.toml");
  ASSERT_EQ(slow_heading.sample_period_steps, (std::vector<int>{1, 1, 2}));
  std::size_t dt_changes = 0;
  for (const DesignChange& c : design_changes(slow_heading, SynthesisOptions{})) {
    std::string changed = text;
    for (const ModelSetting& s : c.trial.settings) changed = with_setting(changed, s.key, s.value);
    const models::Model read_back = models::parse_model(changed, "changed.toml");
    EXPECT_EQ(read_back.dt, c.model.dt) << c.trial.change;
    EXPECT_EQ(read_back.sample_period_steps, c.model.sample_period_steps) << c.trial.change;
    if (c.model.dt != slow_heading.dt) {
      ++dt_changes;
      EXPECT_EQ(c.model.sample_period_steps, (std::vector<int>{2, 2, 4})) << c.trial.change;
    }
  }
  EXPECT_EQ(dt_changes, 2u) << "dt x 1/2 with A_f x 2, and dt x 1/2";
}

TEST(DesignAdvice, DeclaredConstantsOfAssumption3KeepTheSampleTime) {
  // rho, beta and eta declared as numbers hold for the declared dt: no change may move dt under them.
  for (const char* key : {"assumption3.rho", "assumption3.beta", "assumption3.eta"}) {
    const models::Model auto_constants = models::parse_model(sedan_54kmh_model_text(0.05, 10), "sedan.toml");
    const std::string declared_text = with_setting(sedan_54kmh_model_text(0.05, 10), key, "0.5");
    const models::Model declared = models::parse_model(declared_text, "declared.toml");
    std::size_t dt_changes = 0;
    for (const DesignChange& c : design_changes(auto_constants, SynthesisOptions{})) {
      for (const ModelSetting& s : c.trial.settings) dt_changes += s.key == "model.dt";
    }
    EXPECT_EQ(dt_changes, 2u) << "dt x 1/2 with A_f x 2, and dt x 1/2";
    for (const DesignChange& c : design_changes(declared, SynthesisOptions{})) {
      for (const ModelSetting& s : c.trial.settings) EXPECT_NE(s.key, "model.dt") << key << ": " << c.trial.change;
      EXPECT_EQ(c.model.dt, declared.dt) << key;
    }
  }
}

TEST(DesignAdvice, TheSearchIsBoundedByItsOptions) {
  SynthesisOptions options;
  options.advice.max_trials = 0;
  try {
    options.validate();
    FAIL() << "max_trials = 0 was accepted";
  } catch (const common::InvalidOption& e) {
    EXPECT_EQ(e.field(), "SynthesisOptions::advice.max_trials");
  }
  options.advice.max_trials = AdviceOptions::kMaxTrials + 1;
  EXPECT_THROW(options.validate(), common::InvalidOption);
  options.advice.max_trials = 1;
  options.advice.max_seconds = 0;
  try {
    options.validate();
    FAIL() << "max_seconds = 0 was accepted";
  } catch (const common::InvalidOption& e) {
    EXPECT_THAT(e.what(), HasSubstr("SynthesisOptions::advice.max_seconds"));
  }
  // One trial at most: the sedan at 20 Hz under "both" tries A_f x 2 only, and says more were left.
  options.advice.max_seconds = 600;
  const models::Model sedan = models::parse_model(sedan_54kmh_model_text(0.05, 10), "sedan.toml");
  const DesignAdvice advice = advise(sedan, options);
  ASSERT_EQ(advice.trials.size(), 1u);
  EXPECT_EQ(advice.trials[0].settings[0].key, "sensors.A_f");
  EXPECT_EQ(advice.nearest, -1) << advice.conclusion;  // A_f x 2 alone does not certify the sedan at 20 Hz
  EXPECT_THAT(advice.conclusion, HasSubstr("the trial budget ended the search before 6 more"));
}

}  // namespace
}  // namespace spoofguard::synth
