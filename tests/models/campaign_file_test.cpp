// Campaign files (docs/robustness.md): the shipped campaigns parse as documented; bad input names
// the file, the key and what was expected.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <toml++/toml.h>
#include <utility>
#include <vector>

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


// A shipped campaign file read here with toml++ (a second reader), key by key, against what
// load_campaign made of it: a number is a fixed range, [low, high] a range, an absent key keeps the
// default (the scenario's own for its integration). A key this reader does not know fails, so a
// new key in a shipped file needs its comparison here.
sm::Range declared_range(const toml::table& table, const std::string& key, sm::Range absent = {}) {
  const toml::node* node = table.get(key);
  if (node == nullptr) return absent;
  if (const toml::array* a = node->as_array()) {
    EXPECT_EQ(a->size(), 2u) << key;
    return {a->get(0)->value<double>().value_or(NAN), a->get(1)->value<double>().value_or(NAN)};
  }
  const double v = node->value<double>().value_or(NAN);
  return {v, v};
}

void expect_range(const sm::Range& parsed, const sm::Range& declared, const std::string& key) {
  EXPECT_EQ(parsed.low, declared.low) << key;
  EXPECT_EQ(parsed.high, declared.high) << key;
}

void expect_only_keys(const toml::table& table, std::set<std::string> known, const std::string& where) {
  for (const auto& [key, node] : table) {
    EXPECT_TRUE(known.count(std::string(key.str())) != 0) << where << "." << key.str() << ": not compared by this test";
  }
}

void expect_campaign_as_declared(const std::filesystem::path& file) {
  SCOPED_TRACE(file.filename().string());
  const toml::table root = toml::parse_file(file.string());
  const sm::Campaign c = sm::load_campaign(file);
  expect_only_keys(root, {"campaign", "disturbances", "family", "calibration", "chi_square"}, "");

  const toml::table& campaign = *root["campaign"].as_table();
  expect_only_keys(campaign, {"name", "scenario", "runs", "seed", "duration", "q_values", "integration", "substeps"},
                   "campaign");
  const sm::Scenario scenario = sm::load_scenario(file.parent_path() / *campaign["scenario"].value<std::string>());
  EXPECT_EQ(c.name, campaign["name"].value<std::string>().value_or("?"));
  EXPECT_EQ(c.runs, campaign["runs"].value<int>().value_or(-1));
  EXPECT_EQ(c.seed, campaign["seed"].value<std::uint64_t>().value_or(1u));  // documented defaults: seed 1,
  EXPECT_EQ(c.base.duration, campaign["duration"].value<double>().value_or(scenario.duration));
  const std::string integration = campaign["integration"].value<std::string>().value_or("");
  EXPECT_EQ(c.base.integration, integration.empty() ? scenario.integration
                                : integration == "rk4" ? sm::Integration::kRk4
                                                       : sm::Integration::kDiscrete);
  EXPECT_EQ(c.base.rk4_substeps, campaign["substeps"].value<int>().value_or(scenario.rk4_substeps));
  EXPECT_EQ(c.base.gains_file, scenario.gains_file);
  EXPECT_EQ(c.base.model.name, scenario.model.name);
  std::vector<double> q_values;
  if (const toml::array* q = campaign["q_values"].as_array()) {
    for (const toml::node& v : *q) q_values.push_back(v.value<double>().value_or(NAN));
  }
  EXPECT_EQ(c.q_values, q_values);

  const toml::table empty;
  const toml::table* disturbances = root["disturbances"].as_table();
  const toml::table& d = disturbances != nullptr ? *disturbances : empty;
  const sm::DisturbanceRanges defaults;
  const std::vector<std::pair<const char*, const sm::Range*>> ranges{
      {"noise_std", &c.disturbances.noise_std},
      {"dropout_rate", &c.disturbances.dropout_rate},
      {"speed_scale_error", &c.disturbances.speed_scale_error},
      {"speed_noise_std", &c.disturbances.speed_noise_std},
      {"steering_bias", &c.disturbances.steering_bias},
      {"steering_noise_std", &c.disturbances.steering_noise_std},
      {"wheelbase_error", &c.disturbances.wheelbase_error},
      {"initial_error", &c.disturbances.initial_error}};
  std::set<std::string> disturbance_keys{"dropout_burst"};
  for (const auto& [key, parsed] : ranges) {
    disturbance_keys.insert(key);
    expect_range(*parsed, declared_range(d, key), std::string("disturbances.") + key);
  }
  expect_only_keys(d, disturbance_keys, "disturbances");
  EXPECT_EQ(c.disturbances.dropout_burst, d["dropout_burst"].value<int>().value_or(defaults.dropout_burst));

  const toml::array& families = *root["family"].as_array();
  ASSERT_EQ(c.families.size(), families.size());
  for (std::size_t i = 0; i < families.size(); ++i) {
    const toml::table& f = *families.get(i)->as_table();
    const sm::AttackFamily& parsed = c.families[i];
    const std::string where = "family[" + std::to_string(i) + "]";
    expect_only_keys(f, {"name", "kind", "weight", "start", "rate", "amplitude", "period"}, where);
    EXPECT_EQ(parsed.name, f["name"].value<std::string>().value_or("?")) << where;
    EXPECT_EQ(std::string(sm::family_kind_name(parsed.kind)), f["kind"].value<std::string>().value_or("?")) << where;
    EXPECT_EQ(parsed.weight, f["weight"].value<double>().value_or(1.0)) << where;
    expect_range(parsed.start, declared_range(f, "start"), where + ".start");
    expect_range(parsed.size, declared_range(f, f.contains("rate") ? "rate" : "amplitude"), where + ".size");
    expect_range(parsed.period, declared_range(f, "period"), where + ".period");
  }

  const sm::CalibrationSpec calibration_defaults;
  const toml::table* calibration_table = root["calibration"].as_table();
  const toml::table& k = calibration_table != nullptr ? *calibration_table : empty;
  expect_only_keys(k, {"target_false_alarm_rate", "persistence", "margin"}, "calibration");
  EXPECT_EQ(c.calibration.target_false_alarm_rate,
            k["target_false_alarm_rate"].value<double>().value_or(calibration_defaults.target_false_alarm_rate));
  EXPECT_EQ(c.calibration.margin, k["margin"].value<double>().value_or(calibration_defaults.margin));
  std::vector<int> persistence = calibration_defaults.persistence;
  if (const toml::array* a = k["persistence"].as_array()) {
    persistence.clear();
    for (const toml::node& v : *a) persistence.push_back(v.value<int>().value_or(-1));
  }
  EXPECT_EQ(c.calibration.persistence, persistence);

  const toml::table* chi_table = root["chi_square"].as_table();
  const toml::table& chi = chi_table != nullptr ? *chi_table : empty;
  expect_only_keys(chi, {"window", "false_alarm_probability"}, "chi_square");
  EXPECT_EQ(c.chi_square_window, chi["window"].value<int>().value_or(20));  // window 20,
  EXPECT_EQ(c.chi_square_false_alarm_probability,
            chi["false_alarm_probability"].value<double>().value_or(1e-6));  // p 1e-6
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
  for (const char* name : {"default", "noise_only", "noise_only_drift", "noise_only_calibration", "odometry",
                           "noise_sweep", "unknown_start", "model_mismatch"}) {
    expect_campaign_as_declared(kSource / "models/campaigns" / (std::string(name) + ".toml"));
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
  EXPECT_TRUE(c.disturbances.channels.empty());
}

// [[disturbances.channel]]: one table per output; a channel without noise_std takes [disturbances]'s.
TEST(CampaignFile, PerChannelDisturbanceTables) {
  const std::string text = with(valid_text(), "wheelbase_error = 0.01\n",
                                "wheelbase_error = 0.01\n[[disturbances.channel]]\ndropout_rate = [0.0, 0.1]\ndropout_burst = 5\n"
                                "[[disturbances.channel]]\nnoise_std = 0.3\n");
  ASSERT_EQ(error_of("channels.toml", text), "NO ERROR");
  const sm::Campaign c =
      sm::load_campaign(std::filesystem::temp_directory_path() / "spoofguard_campaign_file_test" / "channels.toml");
  ASSERT_EQ(c.disturbances.channels.size(), 2u);
  EXPECT_EQ(c.disturbances.channels[0].noise_std.low, 0.0);
  EXPECT_EQ(c.disturbances.channels[0].noise_std.high, 0.1);
  EXPECT_EQ(c.disturbances.channels[0].dropout_rate.high, 0.1);
  EXPECT_EQ(c.disturbances.channels[0].dropout_burst, 5);
  EXPECT_EQ(c.disturbances.channels[1].noise_std.low, 0.3);
  EXPECT_EQ(c.disturbances.channels[1].noise_std.high, 0.3);
  EXPECT_EQ(c.disturbances.channels[1].dropout_rate.high, 0.0);
  EXPECT_EQ(c.disturbances.channels[1].dropout_burst, 1);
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
        BadCampaign{"channel_count", "wheelbase_error = 0.01\n", "wheelbase_error = 0.01\n[[disturbances.channel]]\nnoise_std = 0.1\n",
                    "disturbances.channel: expected 2 [[disturbances.channel]] tables (one per output of the model), got 1"},
        BadCampaign{"channel_type", "wheelbase_error = 0.01\n", "wheelbase_error = 0.01\nchannel = 3\n",
                    "disturbances.channel: expected 2 [[disturbances.channel]] tables (one per output of the model), got an integer"},
        BadCampaign{"channel_key", "wheelbase_error = 0.01\n",
                    "wheelbase_error = 0.01\n[[disturbances.channel]]\nnoise = 0.1\n[[disturbances.channel]]\nnoise_std = 0.1\n",
                    "disturbances.channel[0].noise: "},
        BadCampaign{"channel_dropout", "wheelbase_error = 0.01\n",
                    "wheelbase_error = 0.01\n[[disturbances.channel]]\n[[disturbances.channel]]\ndropout_rate = 1.5\n",
                    "disturbances.channel[1].dropout_rate: expected values in [0, 1]"},
        BadCampaign{"channel_burst", "wheelbase_error = 0.01\n",
                    "wheelbase_error = 0.01\n[[disturbances.channel]]\ndropout_burst = 0\n[[disturbances.channel]]\n",
                    "disturbances.channel[0].dropout_burst: expected an integer in [1, 1000000]"},
        BadCampaign{"scenario", "paper_no_attack.toml", "nowhere.toml", "campaign.scenario: expected an existing scenario file"}),
    [](const ::testing::TestParamInfo<BadCampaign>& info) { return std::string(info.param.name); });
