// spoofguard-sim as a user runs it: files, exact CSV header, exit codes, nothing written on bad input.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>
#include <algorithm>

#include "spoofguard/models/scenario.hpp"
#include "tool_run.hpp"
#include "spoofguard/verify/gains_record.hpp"
#include "spoofguard/verify/simulation.hpp"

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
  namespace sv = spoofguard::verify;
  const sm::Scenario s = sm::load_scenario(scenario("paper_step_attack"));
  const sv::SimulationResult result = sv::simulate(s, sv::load_gains_record(s.gains_file, s.model));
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
  EXPECT_THAT(run.stderr_text, HasSubstr("metrics.json"));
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
