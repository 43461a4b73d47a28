// Campaigns (docs/robustness.md): determinism, shards merged equal the whole, summaries recomputed
// here from runs.csv, and bad input refused with exit 2 and nothing written.
#include "spoofguard/campaign/campaign.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>
#include <vector>

#include "spoofguard/models/campaign.hpp"
#include "spoofguard/common/error.hpp"
#include "tool_run.hpp"

namespace fs = std::filesystem;
namespace sm = spoofguard::models;
using ::testing::HasSubstr;

namespace {

using spoofguard::tool_test::read;
using spoofguard::tool_test::ToolRun;

fs::path scratch(const std::string& name) { return spoofguard::tool_test::scratch("spoofguard_campaign_test", name); }

ToolRun sim(const std::string& arguments, const fs::path& work) {
  return spoofguard::tool_test::run_tool(SPOOFGUARD_SIM, arguments, work);
}

/// A small campaign with every family and every disturbance, 10 s runs.
std::string campaign_text(int runs, int seed) {
  return "[campaign]\nname = \"small\"\nscenario = \"" + std::string(SPOOFGUARD_SOURCE_DIR) +
         "/models/scenarios/paper_observer_feedback.toml\"\n"
         "runs = " + std::to_string(runs) + "\nseed = " + std::to_string(seed) + "\nduration = 10.0\n"
         "integration = \"rk4\"\nsubsteps = 2\nq_values = [0.1, 1.0]\n"
         "[disturbances]\nnoise_std = [0.0, 0.1]\nspeed_scale_error = [-0.01, 0.01]\nsteering_bias = [-0.001, 0.001]\n"
         "wheelbase_error = [-0.01, 0.01]\ninitial_error = [0.0, 0.5]\ndropout_rate = 0.01\ndropout_burst = 3\n"
         "[[family]]\nname = \"none\"\nkind = \"none\"\n"
         "[[family]]\nname = \"drift\"\nkind = \"drift\"\nrate = [0.1, 0.3]\nstart = [2.0, 6.0]\n"
         "[[family]]\nname = \"step\"\nkind = \"step\"\namplitude = 2.0\nstart = [2.0, 6.0]\n"
         "[[family]]\nname = \"wave\"\nkind = \"oscillation\"\namplitude = 1.0\nperiod = 20.0\nstart = 2.0\n"
         "[[family]]\nname = \"replay\"\nkind = \"replay\"\nstart = [2.0, 6.0]\n";
}

fs::path write(const fs::path& dir, const std::string& name, const std::string& text) {
  std::ofstream(dir / name) << text;
  return dir / name;
}

}  // namespace

TEST(Campaign, SameSeedSameSummaryOtherSeedOtherRuns) {
  const fs::path work = scratch("determinism");
  const fs::path file = write(work, "small.toml", campaign_text(30, 5));
  ASSERT_EQ(sim("--campaign '" + file.string() + "' --out '" + (work / "a").string() + "' --no-figures --quiet", work).exit_code, 0);
  ASSERT_EQ(sim("--campaign '" + file.string() + "' --jobs 1 --out '" + (work / "b").string() + "' --no-figures --quiet", work).exit_code, 0);
  EXPECT_EQ(read(work / "a" / "summary.json"), read(work / "b" / "summary.json"));  // 2 threads and 1 thread
  EXPECT_EQ(read(work / "a" / "runs.csv"), read(work / "b" / "runs.csv"));
  const fs::path other = write(work, "other.toml", campaign_text(30, 6));
  ASSERT_EQ(sim("--campaign '" + other.string() + "' --out '" + (work / "c").string() + "' --no-figures --quiet", work).exit_code, 0);
  EXPECT_NE(read(work / "a" / "runs.csv"), read(work / "c" / "runs.csv"));
  // A reduced campaign (--runs N) gives the full campaign's first N rows.
  ASSERT_EQ(sim("--campaign '" + file.string() + "' --runs 7 --out '" + (work / "d").string() + "' --no-figures --quiet", work).exit_code, 0);
  const std::string full = read(work / "a" / "runs.csv"), reduced = read(work / "d" / "runs.csv");
  std::size_t end = 0;
  for (int line = 0; line < 8; ++line) end = full.find('\n', end) + 1;
  EXPECT_EQ(reduced, full.substr(0, end));
}

TEST(Campaign, ShardsMergedEqualTheWhole) {
  const fs::path work = scratch("shards");
  const fs::path file = write(work, "small.toml", campaign_text(31, 3));
  ASSERT_EQ(sim("--campaign '" + file.string() + "' --out '" + (work / "whole").string() + "' --quiet", work).exit_code, 0);
  std::string dirs;
  for (int shard = 1; shard <= 3; ++shard) {
    const fs::path dir = work / ("shard" + std::to_string(shard));
    ASSERT_EQ(sim("--campaign '" + file.string() + "' --shard " + std::to_string(shard) + "/3 --out '" + dir.string() +
                      "' --no-figures --quiet", work).exit_code, 0);
    dirs += " '" + dir.string() + "'";
    // disjoint slices: shard 1 of 3 holds runs 0, 3, 6, ...
    EXPECT_EQ(spoofguard::tool_test::lines(read(dir / "runs.csv")) - 1, (31 - shard) / 3 + 1) << shard;
  }
  const ToolRun merged = sim("--merge" + dirs + " --out '" + (work / "merged").string() + "'", work);
  ASSERT_EQ(merged.exit_code, 0) << merged.stderr_text;
  EXPECT_EQ(read(work / "merged" / "summary.json"), read(work / "whole" / "summary.json"));
  EXPECT_EQ(read(work / "merged" / "runs.csv"), read(work / "whole" / "runs.csv"));
  EXPECT_EQ(read(work / "merged" / "campaign.json"), read(work / "whole" / "campaign.json"));  // inputs, shard 1 of 1
  ASSERT_TRUE(fs::exists(work / "whole" / "summary_histograms.dat"));
  EXPECT_EQ(read(work / "merged" / "summary_histograms.dat"), read(work / "whole" / "summary_histograms.dat"));
  EXPECT_TRUE(fs::exists(work / "merged" / "summary.png"));
  EXPECT_TRUE(fs::exists(work / "merged" / "noise_sweep.png"));

  // A missing shard, or one shard twice, is refused and nothing is written.
  const ToolRun missing = sim("--merge '" + (work / "shard1").string() + "' '" + (work / "shard2").string() + "' --out '" +
                                  (work / "partial").string() + "'", work);
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_THAT(missing.stderr_text, HasSubstr("a shard is missing"));
  EXPECT_FALSE(fs::exists(work / "partial"));
  const ToolRun twice = sim("--merge" + dirs + " '" + (work / "shard2").string() + "' --out '" + (work / "twice").string() + "'", work);
  EXPECT_EQ(twice.exit_code, 2);
  EXPECT_THAT(twice.stderr_text, HasSubstr("twice"));
  EXPECT_FALSE(fs::exists(work / "twice"));
}

// Shards are merged only when every resolved input agrees, not only the campaign file: a shard run
// with another --model (here a copy of the scenario's model with one byte more) is refused, naming
// the shard folder and the input, exit 2, nothing written.
TEST(Campaign, ShardsOfDifferentInputsAreRefused) {
  const fs::path work = scratch("shard_inputs");
  const fs::path file = write(work, "small.toml", campaign_text(8, 3));
  const fs::path model = write(work, "car_like_paper.toml", read(fs::path(SPOOFGUARD_SOURCE_DIR) / "models/car_like_paper.toml") + "\n");
  const fs::path one = work / "shard1", two = work / "shard2", two_same = work / "shard2_same";
  ASSERT_EQ(sim("--campaign '" + file.string() + "' --shard 1/2 --out '" + one.string() + "' --no-figures --quiet", work).exit_code, 0);
  ASSERT_EQ(sim("--campaign '" + file.string() + "' --shard 2/2 --model '" + model.string() + "' --out '" + two.string() +
                    "' --no-figures --quiet", work).exit_code, 0);
  ASSERT_EQ(sim("--campaign '" + file.string() + "' --shard 2/2 --out '" + two_same.string() + "' --no-figures --quiet", work).exit_code, 0);
  const nlohmann::json inputs = nlohmann::json::parse(read(one / "campaign.json"))["inputs_sha256"];
  for (const char* name : {"campaign", "scenario", "model", "gains", "path", "tool"}) {
    EXPECT_EQ(inputs[name].get<std::string>().size(), 64u) << name;
  }
  const ToolRun refused = sim("--merge '" + one.string() + "' '" + two.string() + "' --out '" + (work / "merged").string() + "'", work);
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_EQ(spoofguard::tool_test::lines(refused.stderr_text), 1) << refused.stderr_text;
  EXPECT_THAT(refused.stderr_text, HasSubstr(two.string() + ": inputs_sha256.model: expected the shard to be run with the same model"));
  EXPECT_FALSE(fs::exists(work / "merged"));
  const ToolRun merged = sim("--merge '" + one.string() + "' '" + two_same.string() + "' --out '" + (work / "merged").string() +
                                 "' --no-figures --quiet", work);
  EXPECT_EQ(merged.exit_code, 0) << merged.stderr_text;
}

// A run that fails aborts the campaign with one error naming the run's index and seed.
TEST(Campaign, AFailingRunIsNamedByIndexAndSeed) {
  const fs::path work = scratch("failing_run");
  sm::Campaign c = sm::load_campaign(write(work, "small.toml", campaign_text(8, 3)));
  const spoofguard::models::GainsRecord gains = spoofguard::models::load_gains_record(c.base.gains_file, c.base.model);
  // more waypoints than the simulator holds: every run is refused; one thread, run 5 only
  c.base.path.waypoints.assign(40000, Eigen::Vector2d::Zero());
  try {
    spoofguard::campaign::run_campaign(c, gains, {5}, 1, {});
    ADD_FAILURE() << "no error";
  } catch (const spoofguard::common::InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("run 5 (seed " + std::to_string(spoofguard::campaign::draw_run(c, 5).seed) + ")"));
    EXPECT_THAT(e.what(), HasSubstr("waypoints"));
  }
}

// summary.json recomputed here from runs.csv: counts, and type-7 percentiles by hand.
TEST(Campaign, SummaryFollowsTheRows) {
  const fs::path work = scratch("summary");
  const fs::path file = write(work, "small.toml", campaign_text(40, 9));
  ASSERT_EQ(sim("--campaign '" + file.string() + "' --out '" + (work / "out").string() + "' --no-figures --quiet", work).exit_code, 0);
  const auto rows = spoofguard::campaign::parse_runs_csv(read(work / "out" / "runs.csv"), "runs.csv");
  ASSERT_EQ(rows.size(), 40u);
  const nlohmann::json summary = nlohmann::json::parse(read(work / "out" / "summary.json"));
  int total = 0;
  for (const auto& [family, group] : summary["families"].items()) {
    std::vector<double> theta;
    int false_alarms = 0;
    for (const auto& r : rows) {
      if (r.setup.family != family) continue;
      theta.push_back(r.rmse_theta);
      false_alarms += r.first_false_alarm_s.has_value();
      EXPECT_EQ(r.setup.attack_start.has_value(), family != "none");
    }
    std::sort(theta.begin(), theta.end());
    total += static_cast<int>(theta.size());
    EXPECT_EQ(group["runs"].get<std::size_t>(), theta.size()) << family;
    EXPECT_EQ(group["alarm"]["false_alarm_runs"].get<int>(), false_alarms) << family;
    EXPECT_EQ(group["metrics"]["rmse_theta"]["max"].get<double>(), theta.back()) << family;
    // type 7: h = (n - 1) p, between the closest ranks
    const double h = (theta.size() - 1) * 0.95;
    const std::size_t lo = static_cast<std::size_t>(h);
    const double p95 = theta[lo] + (h - lo) * (theta[std::min(lo + 1, theta.size() - 1)] - theta[lo]);
    EXPECT_DOUBLE_EQ(group["metrics"]["rmse_theta"]["p95"].get<double>(), p95) << family;
  }
  EXPECT_EQ(total, 40);
  EXPECT_DOUBLE_EQ(spoofguard::campaign::percentile({1, 2, 3, 4}, 0.95), 3.85);  // numpy.percentile([1,2,3,4], 95)
  EXPECT_DOUBLE_EQ(spoofguard::campaign::percentile({1, 2, 3, 4}, 0.5), 2.5);
}

// Each run's setup comes from (seed, index) alone, and its draws lie in the declared ranges.
// The pool reports every count once and in order (0, 1, ..., total) from the calling thread, and
// its rows do not depend on the number of threads (a hand-written loop over the runs with one
// thread each is the second route).
TEST(Campaign, PoolReportsEveryCountInOrderAndKeepsTheRows) {
  const fs::path work = scratch("pool");
  const sm::Campaign c = sm::load_campaign(write(work, "small.toml", campaign_text(9, 4)));
  const spoofguard::models::GainsRecord gains = spoofguard::models::load_gains_record(c.base.gains_file, c.base.model);
  const std::vector<int> indices{8, 0, 3, 5, 1, 2, 7, 4, 6};
  const std::thread::id caller = std::this_thread::get_id();
  std::vector<int> counts;
  bool from_caller = true;
  const auto records = spoofguard::campaign::run_campaign(c, gains, indices, 2, [&](int done, int total) {
    EXPECT_EQ(total, 9);
    counts.push_back(done);
    from_caller = from_caller && std::this_thread::get_id() == caller;
  });
  std::vector<int> expected(10);
  for (int i = 0; i <= 9; ++i) expected[static_cast<std::size_t>(i)] = i;
  EXPECT_EQ(counts, expected);
  EXPECT_TRUE(from_caller);
  ASSERT_EQ(records.size(), indices.size());
  std::vector<spoofguard::campaign::RunRecord> one_by_one;
  for (int index : indices) {
    one_by_one.push_back(spoofguard::campaign::run_campaign(c, gains, {index}, 1, {}).front());
    EXPECT_EQ(records[one_by_one.size() - 1].setup.run, index);  // rows in the order of `indices`
  }
  EXPECT_EQ(spoofguard::campaign::runs_csv(records), spoofguard::campaign::runs_csv(one_by_one));
}

TEST(Campaign, RunOptionsAreCheckedBeforeAnyRun) {
  const fs::path work = scratch("run_options");
  const sm::Campaign c = sm::load_campaign(write(work, "small.toml", campaign_text(4, 4)));
  const spoofguard::models::GainsRecord gains = spoofguard::models::load_gains_record(c.base.gains_file, c.base.model);
  auto field_of = [&](const std::vector<int>& indices, int jobs) {
    int progress_calls = 0;
    try {
      spoofguard::campaign::run_campaign(c, gains, indices, jobs, [&](int, int) { ++progress_calls; });
    } catch (const spoofguard::common::InvalidOption& e) {
      EXPECT_EQ(progress_calls, 0) << "a run started before the options were checked";
      return e.field() + ": " + e.expected();
    }
    return std::string("no exception");
  };
  EXPECT_THAT(field_of({0, 1}, -1), HasSubstr("CampaignRunOptions::jobs: expected >= 0 threads"));
  EXPECT_THAT(field_of({0, 4}, 1), HasSubstr("CampaignRunOptions::indices: expected run indices in [0, 4), each once, got 4"));
  EXPECT_THAT(field_of({-1}, 1), HasSubstr("got -1"));
  EXPECT_THAT(field_of({2, 1, 2}, 1), HasSubstr("got 2 twice"));
  EXPECT_EQ(spoofguard::campaign::run_campaign(c, gains, {}, 0, {}).size(), 0u);
}

TEST(Campaign, RunSetupsAreInTheirRanges) {
  const fs::path work = scratch("ranges");
  const sm::Campaign c = sm::load_campaign(write(work, "small.toml", campaign_text(200, 1)));
  // (seed, index) alone: a campaign of another length with the same seed, drawn in reverse order,
  // gives the same setups for the runs both have; every run has its own stream seed.
  const sm::Campaign shorter = sm::load_campaign(write(work, "shorter.toml", campaign_text(50, 1)));
  for (int i = 49; i >= 0; --i) {
    const spoofguard::campaign::RunSetup a = spoofguard::campaign::draw_run(shorter, i);
    const spoofguard::campaign::RunSetup b = spoofguard::campaign::draw_run(c, i);
    EXPECT_EQ(a.seed, b.seed) << i;
    EXPECT_EQ(a.family, b.family) << i;
    EXPECT_EQ(a.noise_std, b.noise_std) << i;
    EXPECT_EQ(a.initial_error_angle, b.initial_error_angle) << i;
    EXPECT_EQ(a.attack_start, b.attack_start) << i;
    EXPECT_EQ(a.direction, b.direction) << i;
  }
  std::set<std::uint64_t> seeds;
  int replay = 0;
  for (int i = 0; i < 200; ++i) {
    const spoofguard::campaign::RunSetup s = spoofguard::campaign::draw_run(c, i);
    EXPECT_EQ(s.run, i);
    EXPECT_TRUE(seeds.insert(s.seed).second) << "run " << i << " repeats a seed";
    EXPECT_GE(s.noise_std, 0.0);
    EXPECT_LE(s.noise_std, 0.1);
    EXPECT_LE(std::abs(s.speed_scale_error), 0.01);
    EXPECT_LE(s.initial_error, 0.5);
    EXPECT_NEAR(s.direction.norm(), 1.0, 1e-12);
    EXPECT_EQ(s.q, i % 2 == 0 ? 0.1 : 1.0);
    if (s.kind == sm::AttackFamily::Kind::kDrift) {
      EXPECT_GE(s.attack_size, 0.1);
      EXPECT_LE(s.attack_size, 0.3);
    }
    if (s.attack_start) {
      EXPECT_GE(*s.attack_start, 2.0);
      EXPECT_LE(*s.attack_start, 6.0);
    }
    const sm::Scenario scenario = spoofguard::campaign::scenario_for(c, s);
    if (s.kind == sm::AttackFamily::Kind::kReplay) {
      ++replay;
      EXPECT_EQ(scenario.replay_start, *s.attack_start);
    }
    EXPECT_EQ(scenario.attack_onset(), s.attack_start.value_or(std::numeric_limits<double>::infinity()));
    EXPECT_NEAR(scenario.initial_estimate_error.norm(), s.initial_error, 1e-12);
  }
  EXPECT_GT(replay, 20);  // 5 equal weights: about 40 of 200
  EXPECT_LT(replay, 60);
}

// [[disturbances.channel]]: each channel draws its own noise and dropout rate in its ranges, the
// scenario of the run carries them (and the base scenario's sample periods); everything drawn before
// is drawn as without the tables (they come last in the run's stream).
TEST(Campaign, PerChannelDisturbancesAreDrawnPerChannel) {
  const fs::path work = scratch("channels");
  const std::string plain_text = campaign_text(40, 1);
  std::string text = plain_text;
  const std::string before_family = "dropout_burst = 3\n";
  text.replace(text.find(before_family), before_family.size(),
               before_family + "[[disturbances.channel]]\nnoise_std = [0.05, 0.15]\n"
                               "[[disturbances.channel]]\nnoise_std = [0.3, 0.4]\ndropout_rate = [0.0, 0.2]\ndropout_burst = 4\n");
  const sm::Campaign plain = sm::load_campaign(write(work, "plain.toml", plain_text));
  const sm::Campaign c = sm::load_campaign(write(work, "channels.toml", text));
  ASSERT_EQ(c.disturbances.channels.size(), 2u);
  for (int i = 0; i < 40; ++i) {
    const spoofguard::campaign::RunSetup s = spoofguard::campaign::draw_run(c, i);
    const spoofguard::campaign::RunSetup p = spoofguard::campaign::draw_run(plain, i);
    EXPECT_EQ(s.seed, p.seed) << i;
    EXPECT_EQ(s.direction, p.direction) << i;
    EXPECT_EQ(s.initial_error_angle, p.initial_error_angle) << i;
    EXPECT_EQ(p.channel_noise_std.size(), 0);
    ASSERT_EQ(s.channel_noise_std.size(), 2);
    EXPECT_GE(s.channel_noise_std(0), 0.05);
    EXPECT_LE(s.channel_noise_std(0), 0.15);
    EXPECT_GE(s.channel_noise_std(1), 0.3);
    EXPECT_LE(s.channel_noise_std(1), 0.4);
    EXPECT_EQ(s.channel_dropout_rate(0), 0.0);
    EXPECT_LE(s.channel_dropout_rate(1), 0.2);
    EXPECT_EQ(s.noise_std, s.channel_noise_std(1));  // the runs.csv column: the largest
    const sm::Scenario scenario = spoofguard::campaign::scenario_for(c, s);
    EXPECT_EQ(scenario.noise_std, s.channel_noise_std);
    ASSERT_EQ(scenario.channels.size(), 2u);
    EXPECT_EQ(scenario.channels[1].dropouts.rate, s.channel_dropout_rate(1));
    EXPECT_EQ(scenario.channels[1].dropouts.burst_steps, 4);
    EXPECT_EQ(scenario.channels[0].period_steps, 1);
    EXPECT_EQ(scenario.dropouts.rate, 0.01);  // the all-output dropouts stay
  }
  // A base scenario with its own channel dropouts: channel 1's table has no dropout keys, so its
  // rate and burst stay the base's; channel 2's table sets both; nothing else of the run moves.
  sm::Campaign with_base = c;
  with_base.base.channels.assign(2, sm::ChannelSampling{});
  with_base.base.channels[0].dropouts = {0.07, 6};
  with_base.base.channels[1].dropouts = {0.5, 9};
  for (int i = 0; i < 5; ++i) {
    const spoofguard::campaign::RunSetup s = spoofguard::campaign::draw_run(with_base, i);
    const spoofguard::campaign::RunSetup p = spoofguard::campaign::draw_run(c, i);
    EXPECT_EQ(s.channel_noise_std, p.channel_noise_std) << i;
    EXPECT_EQ(s.channel_dropout_rate(0), 0.07) << i;
    EXPECT_EQ(s.channel_dropout_rate(1), p.channel_dropout_rate(1)) << i;
    const sm::Scenario scenario = spoofguard::campaign::scenario_for(with_base, s);
    EXPECT_EQ(scenario.channels[0].dropouts.rate, 0.07) << i;
    EXPECT_EQ(scenario.channels[0].dropouts.burst_steps, 6) << i;
    EXPECT_EQ(scenario.channels[1].dropouts.rate, p.channel_dropout_rate(1)) << i;
    EXPECT_EQ(scenario.channels[1].dropouts.burst_steps, 4) << i;
  }
}

TEST(Campaign, BadInputIsOneLineExitTwoNothingWritten) {
  const fs::path work = scratch("bad");
  const fs::path good = write(work, "small.toml", campaign_text(4, 1));
  struct Case {
    std::string arguments, expected;
  };
  std::string unknown = campaign_text(4, 1);
  unknown.replace(unknown.find("[disturbances]\n"), 15, "[disturbances]\nfog = 1.0\n");
  std::string bad_range = campaign_text(4, 1);
  bad_range.replace(bad_range.find("noise_std = [0.0, 0.1]"), 22, "noise_std = [0.2, 0.1]");
  std::string bad_kind = campaign_text(4, 1);
  bad_kind.replace(bad_kind.find("kind = \"replay\""), 15, "kind = \"jam\"");
  const std::vector<Case> cases{
      {"--campaign '" + good.string() + "' --shard 5/4", "--shard: expected I/N with 1 <= I <= N"},
      {"--campaign '" + good.string() + "' --shard 0/2", "expected I/N"},
      {"--campaign '" + write(work, "unknown.toml", unknown).string() + "'", "unknown.toml: disturbances.fog"},
      {"--campaign '" + write(work, "range.toml", bad_range).string() + "'", "disturbances.noise_std: expected low <= high"},
      {"--campaign '" + write(work, "kind.toml", bad_kind).string() + "'", "family[4].kind: expected \"none\", \"drift\""},
      {"--campaign '" + (work / "nowhere.toml").string() + "'", "nowhere.toml: file: expected a readable"},
      {"--merge '" + (work / "nowhere").string() + "'", "campaign.json: file: expected a readable"},
  };
  for (const Case& c : cases) {
    const ToolRun run = sim(c.arguments + " --out '" + (work / "out").string() + "'", work);
    EXPECT_EQ(run.exit_code, 2) << c.arguments;
    EXPECT_THAT(run.stderr_text, HasSubstr(c.expected)) << c.arguments;
    EXPECT_EQ(spoofguard::tool_test::lines(run.stderr_text), 1) << run.stderr_text;
    EXPECT_FALSE(fs::exists(work / "out")) << c.arguments;
  }
}
