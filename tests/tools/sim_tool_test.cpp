// spoofguard-sim as a user runs it: files, exact CSV header, exit codes, nothing written on bad input.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <vector>

#include "spoofguard/common/error.hpp"
#include "spoofguard/models/scenario.hpp"
#include "tool_run.hpp"
#include "spoofguard/models/gains_record.hpp"
#include "spoofguard/sim/simulation.hpp"

namespace fs = std::filesystem;
using ::testing::HasSubstr;

namespace {

using spoofguard::tool_test::lines;
using spoofguard::tool_test::read;
using spoofguard::tool_test::ToolRun;

fs::path scratch(const std::string& name) { return spoofguard::tool_test::scratch("spoofguard_sim_tool_test", name); }

ToolRun sim(const std::string& arguments, const fs::path& work, const std::string& environment = "") {
  return spoofguard::tool_test::run_tool(SPOOFGUARD_SIM, arguments, work, environment);
}

std::string scenario(const std::string& name) {
  return std::string(SPOOFGUARD_SOURCE_DIR) + "/models/scenarios/" + name + ".toml";
}

}  // namespace

TEST(SimTool, WritesTheDocumentedFilesWithTheExactCsvHeader) {
  const fs::path work = scratch("files");
  const ToolRun run = sim("'" + scenario("paper_observer_feedback") + "' --out '" + (work / "out").string() + "'", work);
  ASSERT_EQ(run.exit_code, 0) << run.stderr_text;
  const std::string csv = read(work / "out" / "trajectory.csv");
  const std::string header = csv.substr(0, csv.find('\n'));
  EXPECT_EQ(header,
            "t,x,y,phi,y1,y2,x_hat,y_hat,phi_hat,w1,w2,w1_hat,w2_hat,theta1,theta2,theta1_hat,"
            "theta2_hat,d,psi,d_fb,psi_fb,v,delta,alarm");
  const std::string metrics = read(work / "out" / "metrics.json");
  for (const char* key : {"rmse_d", "rmse_psi", "rmse_theta1", "rmse_theta2", "max_abs_d_after_onset",
                          "alarm_delay_s", "false_alarm_steps", "steps", "sim_wall_s", "mean_step_ns"}) {
    EXPECT_THAT(metrics, HasSubstr(std::string("\"") + key + "\"")) << key;
  }
  EXPECT_TRUE(fs::exists(work / "out" / "path.png"));
  EXPECT_TRUE(fs::exists(work / "out" / "attack.png"));
}

TEST(SimTool, CsvReplaysTheSimulationBitForBit) {
  const fs::path work = scratch("replay");
  ASSERT_EQ(sim("'" + scenario("paper_step_attack") + "' --no-figures --out '" + (work / "out").string() + "'", work).exit_code, 0);
  namespace sm = spoofguard::models;
  const sm::Scenario s = sm::load_scenario(scenario("paper_step_attack"));
  const spoofguard::sim::SimulationResult result = spoofguard::sim::simulate(s, spoofguard::models::load_gains_record(s.gains_file, s.model));
  std::ifstream csv(work / "out" / "trajectory.csv");
  std::string line;
  std::getline(csv, line);
  std::size_t row = 0;
  while (std::getline(csv, line)) {
    std::stringstream cells(line);
    std::string cell;
    for (std::size_t c = 0; std::getline(cells, cell, ','); ++c) {
      const double parsed = std::strtod(cell.c_str(), nullptr);
      const double expected = result.columns.at(c).at(row);
      ASSERT_EQ(std::memcmp(&parsed, &expected, sizeof parsed), 0)
          << result.column_names[c] << " row " << row << ": " << cell;
    }
    ++row;
  }
  EXPECT_EQ(row, result.rows());
}

TEST(SimTool, WithoutGnuplotStillWritesCsvAndMetricsAndSaysWhy) {
  const fs::path work = scratch("nognuplot");
  const ToolRun run = sim("'" + scenario("paper_no_attack") + "' --out '" + (work / "out").string() + "'", work,
                      "env PATH=/nonexistent");
  ASSERT_EQ(run.exit_code, 0) << run.stderr_text;
  EXPECT_TRUE(fs::exists(work / "out" / "trajectory.csv"));
  EXPECT_TRUE(fs::exists(work / "out" / "metrics.json"));
  EXPECT_FALSE(fs::exists(work / "out" / "path.png"));
  EXPECT_THAT(run.stderr_text, HasSubstr("no figures: gnuplot not found"));
  EXPECT_EQ(lines(run.stderr_text), 1) << run.stderr_text;
}

TEST(SimTool, MissingScenarioExitsTwoAndWritesNothing) {
  const fs::path work = scratch("missing");
  const ToolRun run = sim("'" + (work / "nope.toml").string() + "' --out '" + (work / "out").string() + "'", work);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_THAT(run.stderr_text, HasSubstr("nope.toml"));
  EXPECT_FALSE(fs::exists(work / "out"));
}

TEST(SimTool, UsageErrorsExitTwoWithOneLine) {
  const fs::path work = scratch("usage");
  for (const std::string& arguments : {std::string(""), "'" + scenario("paper_no_attack") + "'",  // no --out
                                      "'" + scenario("paper_no_attack") + "' --out x --bogus"}) {
    const ToolRun run = sim(arguments, work);
    EXPECT_EQ(run.exit_code, 2) << arguments;
    EXPECT_EQ(lines(run.stderr_text), 1) << run.stderr_text;
  }
  EXPECT_EQ(sim("--version", work).exit_code, 0);
  EXPECT_EQ(sim("--help", work).exit_code, 0);
}

TEST(SimTool, OutputPathsAreNeverInterpretedByAShell) {
  const fs::path work = scratch("quote");
  const fs::path out = work / "it's; touch pwned; '";
  const ToolRun run = sim("\"" + scenario("paper_no_attack") + "\" --out \"" + out.string() + "\"", work);
  ASSERT_EQ(run.exit_code, 0) << run.stderr_text;
  EXPECT_FALSE(fs::exists(work / "pwned"));
  EXPECT_FALSE(fs::exists("pwned"));
  EXPECT_TRUE(fs::exists(out / "path.png")) << "gnuplot must read and write files whose names hold a quote";
  EXPECT_TRUE(fs::exists(out / "attack.png"));
}

TEST(SimTool, AFailedWriteLeavesNoFileBehind) {
  const fs::path work = scratch("failedwrite");
  fs::create_directories(work / "out" / "metrics.json");  // a directory where a file must go
  const ToolRun run = sim("'" + scenario("paper_no_attack") + "' --out '" + (work / "out").string() + "'", work);
  EXPECT_EQ(run.exit_code, 2);
  // The library names the output folder "out_dir"; the tool's table says which flag chose it.
  EXPECT_THAT(run.stderr_text, HasSubstr("metrics.json: --out: expected a writable output directory, got a "
                                         "directory in its place"));
  EXPECT_EQ(lines(run.stderr_text), 1) << run.stderr_text;
  std::vector<std::string> left;
  for (const auto& entry : fs::directory_iterator(work / "out")) left.push_back(entry.path().filename().string());
  EXPECT_EQ(left, std::vector<std::string>{"metrics.json"});
}

TEST(SimTool, JsonCopiesTheMetricsAndNoFiguresRemovesStaleOnes) {
  const fs::path work = scratch("json");
  const std::string out = (work / "out").string();
  ASSERT_EQ(sim("'" + scenario("paper_no_attack") + "' --out '" + out + "'", work).exit_code, 0);
  ASSERT_TRUE(fs::exists(work / "out" / "path.png"));
  const ToolRun run = sim("'" + scenario("paper_observer_feedback") + "' --no-figures --json '" +
                              (work / "copy.json").string() + "' --out '" + out + "'", work);
  ASSERT_EQ(run.exit_code, 0) << run.stderr_text;
  EXPECT_EQ(read(work / "copy.json"), read(work / "out" / "metrics.json"));
  EXPECT_THAT(read(work / "copy.json"), HasSubstr("paper_observer_feedback"));
  EXPECT_FALSE(fs::exists(work / "out" / "path.png")) << "a figure of the earlier run would not match the CSV";
  EXPECT_FALSE(fs::exists(work / "out" / "attack.png"));
}

TEST(SimTool, NonRegularAndHugeInputsExitTwo) {
  const fs::path work = scratch("devzero");
  ToolRun run = sim("/dev/zero --out '" + (work / "out").string() + "'", work);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_THAT(run.stderr_text, HasSubstr("/dev/zero"));
  std::string text = read(scenario("paper_no_attack"));
  const std::string scenarios_dir = std::string(SPOOFGUARD_SOURCE_DIR) + "/models/scenarios/";
  for (std::size_t at = 0; (at = text.find("\"../", at)) != std::string::npos; at += scenarios_dir.size()) {
    text.replace(at, 4, "\"" + scenarios_dir + "../");
  }
  const std::size_t duration = text.find("duration = ");
  ASSERT_NE(duration, std::string::npos);
  text.replace(duration, text.find('\n', duration) - duration, "duration = 1e12");
  std::ofstream(work / "long.toml") << text;
  run = sim("'" + (work / "long.toml").string() + "' --out '" + (work / "out").string() + "'", work);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_THAT(run.stderr_text, HasSubstr("scenario.duration"));
  EXPECT_FALSE(fs::exists(work / "out"));
}

TEST(SimTool, GainsOfTheWrongShapeExitTwoAndWriteNothing) {
  const fs::path work = scratch("badgains");
  std::ofstream(work / "gains.json") << R"({"model": "car_like_paper", "K": [[1, 0], [0, 1]],
    "L": [[0, 0, 0, 1, 0], [0, 0, 0, 0, 1]], "Q": [[0.1, 0], [0, 0.1]]})";
  const ToolRun run = sim("'" + scenario("paper_no_attack") + "' --gains '" + (work / "gains.json").string() +
                          "' --out '" + (work / "out").string() + "'", work);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_THAT(run.stderr_text, HasSubstr("gains.json"));
  EXPECT_THAT(run.stderr_text, HasSubstr("K"));
  EXPECT_FALSE(fs::exists(work / "out"));
}

TEST(SimTool, EveryBadModelFileExitsTwoNamingTheFile) {
  const fs::path bad_models = fs::path(SPOOFGUARD_SOURCE_DIR) / "tests" / "models" / "bad_models";
  ASSERT_TRUE(fs::is_directory(bad_models));
  const std::string paper_scenario = read(scenario("paper_no_attack"));
  int count = 0;
  for (const auto& entry : fs::directory_iterator(bad_models)) {
    if (entry.path().extension() != ".toml") continue;
    const fs::path work = scratch("badmodel_" + entry.path().stem().string());
    // The paper scenario, pointed at the bad model (paths made absolute).
    std::string text = paper_scenario;
    const std::string scenarios_dir = std::string(SPOOFGUARD_SOURCE_DIR) + "/models/scenarios/";
    std::size_t at = 0;
    while ((at = text.find("\"../", at)) != std::string::npos) {
      text.replace(at, 4, "\"" + scenarios_dir + "../");
      at += scenarios_dir.size();
    }
    const std::string model_key = "model = \"";
    const std::size_t key_at = text.find(model_key);
    ASSERT_NE(key_at, std::string::npos);
    const std::size_t value_end = text.find('"', key_at + model_key.size());
    text.replace(key_at, value_end + 1 - key_at, model_key + entry.path().string() + "\"");
    std::ofstream(work / "scenario.toml") << text;
    const ToolRun run = sim("'" + (work / "scenario.toml").string() + "' --out '" + (work / "out").string() + "'", work);
    EXPECT_EQ(run.exit_code, 2) << entry.path() << ": " << run.stderr_text;
    EXPECT_THAT(run.stderr_text, HasSubstr(entry.path().filename().string())) << entry.path();
    EXPECT_EQ(std::count(run.stderr_text.begin(), run.stderr_text.end(), '\n'), 1) << run.stderr_text;
    EXPECT_FALSE(fs::exists(work / "out")) << entry.path();
    ++count;
  }
  EXPECT_GE(count, 10);
}

namespace {

/// The columns of a trajectory.csv by name.
std::map<std::string, std::vector<double>> read_csv_columns(const fs::path& file) {
  std::ifstream csv(file);
  std::string line;
  std::getline(csv, line);
  std::vector<std::string> names;
  std::stringstream header(line);
  for (std::string name; std::getline(header, name, ',');) names.push_back(name);
  std::map<std::string, std::vector<double>> columns;
  while (std::getline(csv, line)) {
    std::stringstream cells(line);
    std::string cell;
    for (std::size_t c = 0; std::getline(cells, cell, ',') && c < names.size(); ++c) {
      columns[names[c]].push_back(std::strtod(cell.c_str(), nullptr));
    }
  }
  return columns;
}

/// Distance from (x, y) to the polyline through the waypoints (closed: last joined to first), by
/// brute force over every segment: not the runtime's tracker.
double distance_to_path(double x, double y, const std::vector<Eigen::Vector2d>& points, bool closed) {
  double best = std::numeric_limits<double>::infinity();
  const std::size_t segments = closed ? points.size() : points.size() - 1;
  for (std::size_t i = 0; i < segments; ++i) {
    const Eigen::Vector2d a = points[i], b = points[(i + 1) % points.size()], p(x, y);
    const double t = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
    best = std::min(best, (p - (a + t * (b - a))).norm());
  }
  return best;
}

double rms(const std::vector<double>& values) {
  double sum = 0;
  for (double v : values) sum += v * v;
  return std::sqrt(sum / static_cast<double>(values.size()));
}

/// The heading scenario's files copied to `work`, the model edited by `edit` (paths stay relative).
fs::path heading_scenario_copy(const fs::path& work, const std::function<void(std::string&)>& edit) {
  const fs::path models = fs::path(SPOOFGUARD_SOURCE_DIR) / "models";
  fs::create_directories(work / "models" / "scenarios");
  fs::create_directories(work / "models" / "paths");
  fs::copy_file(models / "paths" / "paper_path.toml", work / "models" / "paths" / "paper_path.toml");
  fs::copy_file(models / "scenarios" / "heading_observer_feedback.toml",
                work / "models" / "scenarios" / "heading_observer_feedback.toml");
  std::string model = read(models / "car_like_heading.toml");
  edit(model);
  std::ofstream(work / "models" / "car_like_heading.toml") << model;
  return work / "models" / "scenarios" / "heading_observer_feedback.toml";
}

}  // namespace

TEST(SimTool, CompiledGainsKeepTheHeadingVehicleOnThePathAndRaiseTheAlarmAfterOnset) {
  const fs::path work = scratch("compiled_heading");
  const ToolRun run = sim("'" + scenario("heading_observer_feedback") + "' --compiled-gains --no-figures --out '" +
                              (work / "out").string() + "'", work);
  ASSERT_EQ(run.exit_code, 0) << run.stderr_text;
  EXPECT_THAT(run.stdout_text, HasSubstr("compiled car_like_heading_gains.hpp"));
  const auto columns = read_csv_columns(work / "out" / "trajectory.csv");
  const std::vector<double>& t = columns.at("t");
  // 180 s at dt = 0.05 s (the scenario and the model file), first and last sample included.
  ASSERT_EQ(t.size(), 3601u);
  EXPECT_EQ(columns.count("theta3"), 0u) << "Phi = [I_2; 0]: two attack channels";
  EXPECT_EQ(columns.count("y3"), 1u) << "C = I_3: the heading is measured";

  // The attack is the paper scenario's: zero before t = 70 s, |theta| of several metres later.
  const double onset = 70.0, dt = 0.05;
  const auto& theta1 = columns.at("theta1");
  const auto& theta2 = columns.at("theta2");
  double largest_attack = 0;
  for (std::size_t k = 0; k < t.size(); ++k) largest_attack = std::max(largest_attack, std::hypot(theta1[k], theta2[k]));
  ASSERT_GT(largest_attack, 8.0);

  // The true position stays near the path from the onset on (distance to the waypoint polyline by
  // brute force): fed the spoofed measurement the vehicle would follow the attack, a distance of
  // the attack's size (paper_spoofed_feedback). Synthesized gains correct the state estimate with
  // the measurement, so part of a constant attack leaks into x^ (every position channel is
  // attacked: docs/math.md, identifiability), but most of it must be rejected.
  const spoofguard::models::Scenario s = spoofguard::models::load_scenario(scenario("heading_observer_feedback"));
  double worst = 0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (t[k] + 1e-9 < onset) continue;
    worst = std::max(worst, distance_to_path(columns.at("x")[k], columns.at("y")[k], s.path.waypoints, s.path.closed));
  }
  EXPECT_LT(worst, largest_attack / 2);

  // The alarm: never before the onset (theta^ is exactly 0 on an exact model from a known start),
  // raised within 5 s after it, and not before 5 consecutive steps above the threshold can have
  // passed (theta^ = 0 at the onset step).
  const auto& alarm = columns.at("alarm");
  std::optional<double> first_alarm;
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (alarm[k] == 0) continue;
    ASSERT_GE(t[k] + 1e-9, onset) << "false alarm at t = " << t[k];
    if (!first_alarm) first_alarm = t[k];
  }
  ASSERT_TRUE(first_alarm.has_value());
  EXPECT_GE(*first_alarm - onset, 4 * dt - 1e-9);
  EXPECT_LE(*first_alarm - onset, 5.0);

  // The attack is estimated: the estimate error is well below the attack itself.
  std::vector<double> error1, error2, attack1, attack2;
  for (std::size_t k = 0; k < t.size(); ++k) {
    error1.push_back(theta1[k] - columns.at("theta1_hat")[k]);
    error2.push_back(theta2[k] - columns.at("theta2_hat")[k]);
    attack1.push_back(theta1[k]);
    attack2.push_back(theta2[k]);
  }
  EXPECT_LT(rms(error1), 0.5 * rms(attack1));
  EXPECT_LT(rms(error2), 0.5 * rms(attack2));
  // The heading is measured and not attacked: its estimate follows the truth (to 0.01 rad, far
  // below the 0.3 rad initial heading offset the controller removes).
  double heading_error = 0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    heading_error = std::max(heading_error, std::abs(columns.at("phi")[k] - columns.at("phi_hat")[k]));
  }
  EXPECT_LT(heading_error, 0.01);
}

TEST(SimTool, CompiledPaperGainsRunBitForBitAsTheirRecord) {
  // Two routes to the same gains: the header emitted at build time (literals compiled in) and the
  // record read and derived at run time.
  const fs::path work = scratch("compiled_paper");
  ASSERT_EQ(sim("'" + scenario("paper_observer_feedback") + "' --compiled-gains --no-figures --out '" +
                    (work / "compiled").string() + "'", work).exit_code, 0);
  ASSERT_EQ(sim("'" + scenario("paper_observer_feedback") + "' --no-figures --out '" + (work / "record").string() + "'",
                work).exit_code, 0);
  EXPECT_EQ(read(work / "compiled" / "trajectory.csv"), read(work / "record" / "trajectory.csv"));
}

TEST(SimTool, CompiledGainsRefuseAModelFileTheHeaderWasNotGeneratedFrom) {
  const fs::path work = scratch("compiled_edited");
  const fs::path edited = heading_scenario_copy(work, [](std::string& model) {
    const std::size_t at = model.find("description = \"");
    ASSERT_NE(at, std::string::npos);
    model.insert(at + 15, "(edited) ");
  });
  const ToolRun run = sim("'" + edited.string() + "' --compiled-gains --out '" + (work / "out").string() + "'", work);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_THAT(run.stderr_text, HasSubstr("car_like_heading.toml"));
  EXPECT_THAT(run.stderr_text, HasSubstr("SHA-256"));
  EXPECT_EQ(lines(run.stderr_text), 1) << run.stderr_text;
  EXPECT_FALSE(fs::exists(work / "out"));
}

TEST(SimTool, CompiledGainsRefuseAModelWithoutACompiledHeader) {
  const fs::path work = scratch("compiled_other");
  const fs::path other = heading_scenario_copy(work, [](std::string& model) {
    const std::size_t at = model.find("name = \"car_like_heading\"");
    ASSERT_NE(at, std::string::npos);
    model.replace(at, 25, "name = \"my_vehicle\"");
  });
  ToolRun run = sim("'" + other.string() + "' --compiled-gains --out '" + (work / "out").string() + "'", work);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_THAT(run.stderr_text, HasSubstr("scenario.model"));
  EXPECT_THAT(run.stderr_text, HasSubstr("my_vehicle"));
  EXPECT_EQ(lines(run.stderr_text), 1) << run.stderr_text;
  EXPECT_FALSE(fs::exists(work / "out"));
  // And --compiled-gains excludes --gains.
  run = sim("'" + scenario("paper_no_attack") + "' --compiled-gains --gains x.json --out '" + (work / "out").string() + "'",
            work);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_EQ(lines(run.stderr_text), 1) << run.stderr_text;
  EXPECT_FALSE(fs::exists(work / "out"));
}

namespace {

const std::string kHeadingRecord = std::string(SPOOFGUARD_SOURCE_DIR) + "/models/gains/heading_dead_reckoning_gains.json";

/// A small campaign in `work` on `scenario_file`: attack-free and step runs, with an optional
/// [calibration] section (attack-free runs to calibrate on, docs/robustness.md).
fs::path campaign_file(const fs::path& work, const std::string& name, const std::string& scenario_file,
                       bool calibration = false) {
  const fs::path file = work / (name + ".toml");
  std::ofstream(file) << "[campaign]\nname = \"c\"\nscenario = \"" << scenario_file << "\"\nruns = 8\nduration = 10.0\n"
                      << "[disturbances]\nnoise_std = 0.02\n[[family]]\nname = \"none\"\nkind = \"none\"\nweight = 2\n"
                      << "[[family]]\nname = \"step\"\nkind = \"step\"\namplitude = 2.0\nstart = 5.0\n"
                      << (calibration ? "[calibration]\ntarget_false_alarm_rate = 0.5\npersistence = [1, 5]\n" : "");
  return file;
}

/// heading_observer_feedback naming kHeadingRecord itself, written into `work` (absolute file names
/// are allowed in a scenario).
fs::path heading_scenario_naming_the_record(const fs::path& work) {
  std::string text = read(scenario("heading_observer_feedback"));
  const std::string models = std::string(SPOOFGUARD_SOURCE_DIR) + "/models/";
  for (const std::string& relative : {std::string("../car_like_heading.toml"), std::string("../paths/paper_path.toml")}) {
    for (std::size_t at = text.find(relative); at != std::string::npos; at = text.find(relative, at)) {
      text.replace(at, relative.size(), models + relative.substr(3));
    }
  }
  text.replace(text.find("duration = "), 0, "gains = \"" + kHeadingRecord + "\"\n");
  const fs::path named = work / "named_scenario.toml";
  std::ofstream(named) << text;
  return named;
}

}  // namespace

// --gains with --campaign: every run uses that record, so a campaign may name a scenario without one
// (heading_observer_feedback names none); without --gains such a campaign is bad input naming the key,
// and --gains with --merge is a usage error. The runs are those of the record: the same campaign on
// the record written into the scenario gives the same rows.
TEST(SimTool, GainsGiveACampaignTheRecordItsScenarioDoesNotName) {
  const fs::path work = scratch("campaign_gains");
  const fs::path without = campaign_file(work, "without", scenario("heading_observer_feedback"));
  ToolRun run = sim("--campaign '" + without.string() + "' --no-figures --quiet --out '" + (work / "refused").string() + "'", work);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_THAT(run.stderr_text, HasSubstr("without.toml: campaign.scenario: expected a scenario that names its gains record"));
  EXPECT_FALSE(fs::exists(work / "refused"));

  run = sim("--campaign '" + without.string() + "' --gains '" + kHeadingRecord + "' --no-figures --quiet --out '" +
                (work / "given").string() + "'",
            work);
  ASSERT_EQ(run.exit_code, 0) << run.stderr_text;
  const fs::path named = campaign_file(work, "named", heading_scenario_naming_the_record(work).string());
  run = sim("--campaign '" + named.string() + "' --no-figures --quiet --out '" + (work / "named").string() + "'", work);
  ASSERT_EQ(run.exit_code, 0) << run.stderr_text;
  EXPECT_EQ(read(work / "given" / "runs.csv"), read(work / "named" / "runs.csv"));

  run = sim("--merge '" + (work / "given").string() + "' --gains '" + kHeadingRecord + "' --out '" + (work / "merged").string() + "'", work);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_EQ(lines(run.stderr_text), 1) << run.stderr_text;
  EXPECT_FALSE(fs::exists(work / "merged"));
}

// --gains with --calibrate: as with --campaign, the record every run uses; the calibration on it is
// the calibration on the scenario naming the same record.
TEST(SimTool, GainsGiveACalibrationTheRecordItsScenarioDoesNotName) {
  const fs::path work = scratch("calibrate_gains");
  const fs::path without = campaign_file(work, "without", scenario("heading_observer_feedback"), true);
  ToolRun run = sim("--calibrate '" + without.string() + "' --quiet --out '" + (work / "refused").string() + "'", work);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_THAT(run.stderr_text, HasSubstr("without.toml: campaign.scenario: expected a scenario that names its gains record"));
  EXPECT_FALSE(fs::exists(work / "refused"));

  run = sim("--calibrate '" + without.string() + "' --gains '" + kHeadingRecord + "' --quiet --out '" + (work / "given").string() + "'",
            work);
  ASSERT_EQ(run.exit_code, 0) << run.stderr_text;
  const fs::path named = campaign_file(work, "named", heading_scenario_naming_the_record(work).string(), true);
  run = sim("--calibrate '" + named.string() + "' --quiet --out '" + (work / "named").string() + "'", work);
  ASSERT_EQ(run.exit_code, 0) << run.stderr_text;
  ASSERT_TRUE(fs::exists(work / "given" / "calibration.json"));
  EXPECT_EQ(read(work / "given" / "calibration.json"), read(work / "named" / "calibration.json"));
  EXPECT_EQ(read(work / "given" / "runs.csv"), read(work / "named" / "runs.csv"));
}

// Too few calibration runs for the conformal rank: bad input (exit 2) naming the campaign file and
// the key that sets the run count, with the smallest number of calibration runs that would do.
TEST(SimTool, CalibrateRefusesTooFewRunsForItsTarget) {
  const fs::path work = scratch("calibrate_too_few");
  // 8 runs of the attack-free family only, at the given target; --calibrate on it.
  auto calibrate_with_target = [&](const std::string& name, const std::string& target) {
    const fs::path file = work / (name + ".toml");
    std::ofstream(file) << "[campaign]\nname = \"c\"\nscenario = \"" << scenario("paper_observer_feedback")
                        << "\"\nruns = 8\nduration = 5.0\n[disturbances]\nnoise_std = 0.02\n"
                        << "[[family]]\nname = \"none\"\nkind = \"none\"\n"
                        << "[calibration]\ntarget_false_alarm_rate = " << target << "\npersistence = [1]\n";
    return sim("--calibrate '" + file.string() + "' --quiet --out '" + (work / name).string() + "'", work);
  };
  const ToolRun run = calibrate_with_target("strict", "0.05");
  EXPECT_EQ(run.exit_code, 2) << run.stderr_text;
  EXPECT_THAT(run.stderr_text, HasSubstr("strict.toml: campaign.runs: expected at least 19 attack-free calibration runs"));
  EXPECT_FALSE(fs::exists(work / "strict"));
  // A target of 0 names the target's key.
  const ToolRun at_zero = calibrate_with_target("zero", "0.0");
  EXPECT_EQ(at_zero.exit_code, 2) << at_zero.stderr_text;
  EXPECT_THAT(at_zero.stderr_text, HasSubstr("zero.toml: calibration.target_false_alarm_rate: expected a target > 0"));
  EXPECT_FALSE(fs::exists(work / "zero"));
}

// A record of another model given with --campaign is bad input: one line naming the record, the key
// (model) and the model expected; nothing written.
TEST(SimTool, CampaignGainsOfAnotherModelAreRefusedNamingTheFileAndKey) {
  const fs::path work = scratch("campaign_other_gains");
  const fs::path file = campaign_file(work, "campaign", scenario("heading_observer_feedback"));
  const std::string paper_record = std::string(SPOOFGUARD_SOURCE_DIR) + "/models/gains/paper_gains.json";
  const ToolRun run = sim("--campaign '" + file.string() + "' --gains '" + paper_record + "' --no-figures --quiet --out '" +
                              (work / "out").string() + "'",
                          work);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_EQ(lines(run.stderr_text), 1) << run.stderr_text;
  EXPECT_THAT(run.stderr_text, HasSubstr("paper_gains.json: model: expected \"car_like_heading\""));
  EXPECT_FALSE(fs::exists(work / "out"));
}

TEST(Simulate, RuntimeGainsOfAnotherModelAreRefusedNamingTheKey) {
  namespace sm = spoofguard::models;
  const sm::Scenario heading = sm::load_scenario(scenario("heading_observer_feedback"));
  spoofguard::runtime::Gains<double, 3, 3, 2> zero{};  // dt = 0: not the model's
  try {
    spoofguard::sim::simulate(heading, zero);
    FAIL() << "gains with dt = 0 were accepted";
  } catch (const spoofguard::common::InputError& error) {
    EXPECT_THAT(error.what(), HasSubstr("model.dt"));
    EXPECT_THAT(error.what(), HasSubstr("car_like_heading.toml"));
  }
  const sm::Scenario paper = sm::load_scenario(scenario("paper_no_attack"));  // 2 outputs
  try {
    spoofguard::sim::simulate(paper, zero);
    FAIL() << "gains for 3 outputs were accepted for a model with 2";
  } catch (const spoofguard::common::InputError& error) {
    EXPECT_THAT(error.what(), HasSubstr("sensors.C"));
  }
}
