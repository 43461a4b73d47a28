// Campaign files (docs/robustness.md): the shipped campaigns parse as documented; bad input names
// the file, the key and what was expected.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "spoofguard/models/campaign.hpp"
#include "spoofguard/common/error.hpp"

namespace sm = spoofguard::models;
using ::testing::HasSubstr;

namespace {

const std::filesystem::path kSource = SPOOFGUARD_SOURCE_DIR;

std::string valid_text() {
  return "[campaign]\nname = \"c\"\nscenario = \"" + (kSource / "models/scenarios/paper_no_attack.toml").string() +
         "\"\nruns = 10\nduration = 60.0\n"
         "[disturbances]\nnoise_std = [0.0, 0.1]\nwheelbase_error = 0.01\n"
         "[[family]]\nname = \"none\"\nkind = \"none\"\n"
         "[[family]]\nname = \"d\"\nkind = \"drift\"\nrate = [0.1, 0.2]\nstart = [5.0, 30.0]\nweight = 2\n";
}

std::string error_of(const std::string& name, const std::string& text) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "spoofguard_campaign_file_test";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / name) << text;
  try {
    sm::load_campaign(dir / name);
  } catch (const spoofguard::common::InputError& e) {
    return e.what();
  }
  return "NO ERROR";
}

std::string with(std::string text, const std::string& old_text, const std::string& new_text) {
  const auto pos = text.find(old_text);
  EXPECT_NE(pos, std::string::npos) << old_text;
  if (pos != std::string::npos) text.replace(pos, old_text.size(), new_text);
  return text;
}

}  // namespace

TEST(CampaignFile, TheDefaultCampaignIsTheIssuesOne) {
  const sm::Campaign c = sm::load_campaign(kSource / "models/campaigns/default.toml");
  EXPECT_EQ(c.runs, 1000);
  EXPECT_EQ(c.base.duration, 150.0);
  EXPECT_EQ(c.base.integration, sm::Integration::kRk4);
  EXPECT_EQ(c.disturbances.noise_std.low, 0.1);                  // noise 0.1 m in every run,
  EXPECT_EQ(c.disturbances.noise_std.high, 0.1);                 // not a range up to it
  EXPECT_TRUE(c.q_values.empty());                               // the gains record's Q only (the paper's),
  EXPECT_EQ(c.base.gains_file.filename(), "paper_gains.json");   // the Q the calibrated alarm was chosen for
  EXPECT_EQ(c.disturbances.speed_scale_error.high, 0.01);        // odometry error 1 %
  EXPECT_EQ(c.disturbances.initial_error.high, 1.0);             // unknown start up to 1 m
  std::vector<sm::AttackFamily::Kind> kinds;
  for (const auto& f : c.families) kinds.push_back(f.kind);
  for (auto kind : {sm::AttackFamily::Kind::kNone, sm::AttackFamily::Kind::kDrift, sm::AttackFamily::Kind::kStep,
                    sm::AttackFamily::Kind::kOscillation, sm::AttackFamily::Kind::kReplay}) {
    EXPECT_NE(std::find(kinds.begin(), kinds.end(), kind), kinds.end()) << sm::family_kind_name(kind);
  }
  EXPECT_EQ(c.text_sha256.size(), 64u);
  for (const char* name : {"noise_only", "noise_only_drift", "noise_only_calibration", "odometry", "noise_sweep",
                           "unknown_start", "model_mismatch"}) {
    EXPECT_NO_THROW(sm::load_campaign(kSource / "models/campaigns" / (std::string(name) + ".toml"))) << name;
  }
}

TEST(CampaignFile, RangesAndDefaults) {
  const std::string message = error_of("valid.toml", valid_text());
  EXPECT_EQ(message, "NO ERROR");
  const std::filesystem::path file = std::filesystem::temp_directory_path() / "spoofguard_campaign_file_test" / "valid.toml";
  const sm::Campaign c = sm::load_campaign(file);
  EXPECT_EQ(c.seed, 1u);
  EXPECT_EQ(c.disturbances.wheelbase_error.low, 0.01);
  EXPECT_EQ(c.disturbances.wheelbase_error.high, 0.01);
  EXPECT_EQ(c.disturbances.dropout_rate.high, 0.0);
  EXPECT_EQ(c.families[1].weight, 2.0);
  EXPECT_EQ(c.families[1].start.high, 30.0);
  EXPECT_EQ(c.calibration.margin, 1.0);
  EXPECT_TRUE(c.q_values.empty());
}

struct BadCampaign {
  const char* name;
  const char* old_text;
  const char* new_text;
  const char* expected;
};

class BadCampaignFile : public ::testing::TestWithParam<BadCampaign> {};

TEST_P(BadCampaignFile, IsRefusedNamingFileAndKey) {
  const BadCampaign& c = GetParam();
  const std::string message = error_of(std::string(c.name) + ".toml", with(valid_text(), c.old_text, c.new_text));
  EXPECT_THAT(message, HasSubstr(std::string(c.name) + ".toml: ")) << message;
  EXPECT_THAT(message, HasSubstr(c.expected)) << message;
}

INSTANTIATE_TEST_SUITE_P(
    CampaignFile, BadCampaignFile,
    ::testing::Values(
        BadCampaign{"runs", "runs = 10", "runs = 0", "campaign.runs: expected an integer in [1, 10000000]"},
        BadCampaign{"no_family", "[[family]]\nname = \"none\"\nkind = \"none\"\n[[family]]\nname = \"d\"", "[other]\nname = \"d\"",
                    "unknown table"},
        BadCampaign{"duplicate", "name = \"d\"", "name = \"none\"", "family[1].name: expected a name no other family has"},
        BadCampaign{"weight", "weight = 2", "weight = 0", "family[1].weight: expected a number > 0"},
        BadCampaign{"start_after_end", "start = [5.0, 30.0]", "start = [5.0, 90.0]", "family[1].start: expected values in [0.05, "},
        // the observer initializes from y_0: an attack may not start before the first step (model.dt)
        BadCampaign{"start_zero", "start = [5.0, 30.0]", "start = [0.0, 30.0]",
                    "family[1].start: expected values in [0.05, 6e+01] [s] (within the run, from model.dt on"},
        BadCampaign{"missing_rate", "rate = [0.1, 0.2]\n", "", "family[1].rate: expected a value, got a missing key"},
        BadCampaign{"kind_key", "kind = \"none\"\n", "kind = \"none\"\nrate = 1.0\n", "family[0].rate: expected one of the keys name, kind, weight"},
        BadCampaign{"range_shape", "noise_std = [0.0, 0.1]", "noise_std = [0.0, 0.1, 0.2]", "disturbances.noise_std: expected a number or [low, high]"},
        BadCampaign{"negative_noise", "noise_std = [0.0, 0.1]", "noise_std = -0.1", "disturbances.noise_std: expected values in [0,"},
        BadCampaign{"q", "duration = 60.0", "duration = 60.0\nq_values = [0.1, 0.0]", "campaign.q_values: expected numbers > 0"},
        BadCampaign{"margin", "[disturbances]", "[calibration]\nmargin = 0.5\n[disturbances]", "calibration.margin: expected a factor in [1, 100]"},
        BadCampaign{"persistence", "[disturbances]", "[calibration]\npersistence = [2.5]\n[disturbances]", "calibration.persistence: expected integers"},
        BadCampaign{"window", "[disturbances]", "[chi_square]\nwindow = 0\n[disturbances]", "chi_square.window: expected an integer in [1, 100000]"},
        BadCampaign{"other_model", "duration = 60.0", "duration = 60.0\nmodel = \"" SPOOFGUARD_SOURCE_DIR "/models/car_like_heading.toml\"",
                    "campaign.model: expected a model of the scenario's name, kind and sizes"},
        BadCampaign{"scenario", "paper_no_attack.toml", "nowhere.toml", "campaign.scenario: expected an existing scenario file"}),
    [](const ::testing::TestParamInfo<BadCampaign>& info) { return std::string(info.param.name); });
