// spoofguard-verify as a user runs it: exit codes 0 / 1 / 2, the table, the JSON report, one-line
// errors naming file and key, and nothing written on bad input.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tool_run.hpp"

namespace fs = std::filesystem;
using ::testing::HasSubstr;

namespace {

using spoofguard::tool_test::lines;
using spoofguard::tool_test::read;
using spoofguard::tool_test::ToolRun;

fs::path scratch(const std::string& name) { return spoofguard::tool_test::scratch("spoofguard_verify_tool_test", name); }

std::string source(const std::string& relative) { return std::string(SPOOFGUARD_SOURCE_DIR) + "/" + relative; }

ToolRun verify(const std::string& arguments, const fs::path& work) {
  return spoofguard::tool_test::run_tool(SPOOFGUARD_VERIFY, arguments, work);
}

const std::string kPaper = "'" + source("models/car_like_paper.toml") + "' --gains '" +
                           source("models/gains/paper_gains.json") + "'";
const std::string kHeading = "'" + source("models/car_like_heading.toml") + "' --gains '" +
                             source("models/gains/heading_hand_gains.json") + "'";

// Expects exit 2 with one line on stderr containing `needle`, and no report file.
void expect_bad_input(const std::string& arguments, const std::string& needle, const std::string& name) {
  const fs::path work = scratch(name);
  const fs::path report = work / "report.json";
  const ToolRun run = verify(arguments + " --json '" + report.string() + "'", work);
  EXPECT_EQ(run.exit_code, 2) << arguments << "\n" << run.stdout_text;
  EXPECT_EQ(lines(run.stderr_text), 1) << run.stderr_text;
  EXPECT_THAT(run.stderr_text, HasSubstr(needle)) << arguments;
  EXPECT_FALSE(fs::exists(report)) << "nothing written on bad input";
  EXPECT_TRUE(run.stdout_text.empty()) << run.stdout_text;
}

}  // namespace

TEST(VerifyTool, PaperGainsFailWithExitOneAndSayWhy) {
  const fs::path work = scratch("paper");
  const fs::path report = work / "report.json";
  const ToolRun run = verify(kPaper + " --json '" + report.string() + "'", work);
  EXPECT_EQ(run.exit_code, 1) << run.stderr_text;
  EXPECT_TRUE(run.stderr_text.empty()) << run.stderr_text;
  EXPECT_THAT(run.stdout_text, HasSubstr("verdict: fail"));
  EXPECT_THAT(run.stdout_text, HasSubstr("certified"));
  EXPECT_THAT(run.stdout_text, HasSubstr("rho = -10 is invalid"));
  EXPECT_THAT(run.stdout_text, HasSubstr("heading error phi"));
  const nlohmann::json doc = nlohmann::json::parse(read(report));
  EXPECT_EQ(doc.at("verdict"), "fail");
  EXPECT_EQ(doc.at("checks").size(), 8u);
  EXPECT_EQ(doc.at("checks")[7].at("name"), "realizable");
  EXPECT_EQ(doc.at("checks")[7].at("verdict"), "fail");  // the heading keeps its eigenvalue 1
  EXPECT_EQ(doc.at("checks")[1].at("verdict"), "pass");  // (27) certified with the declared rho = -10
  EXPECT_EQ(doc.at("checks")[2].at("verdict"), "fail");  // ... which is not a valid constant
}

TEST(VerifyTool, HeadingGainsPassWithExitZero) {
  const fs::path work = scratch("heading");
  const ToolRun run = verify(kHeading, work);
  EXPECT_EQ(run.exit_code, 0) << run.stdout_text << run.stderr_text;
  EXPECT_THAT(run.stdout_text, HasSubstr("verdict: pass"));
  const ToolRun as_float = verify(kHeading + " --scalar float --quiet", work);
  EXPECT_EQ(as_float.exit_code, 0) << as_float.stdout_text;
  EXPECT_EQ(as_float.stdout_text, "verdict: pass\n");
}

TEST(VerifyTool, TheCertificateDecidesWhichTheoremTheVerdictRestsOn) {
  // Dead-reckoned position, corrected heading (docs/math.md 10.6): Theorem R holds, (27) cannot.
  const fs::path work = scratch("certificate");
  const fs::path sdpa = work / "realizable.dat-s";
  const std::string gains = source("models/car_like_heading.toml") + "' --gains '" +
                            source("models/gains/heading_dead_reckoning_gains.json") + "'";
  const ToolRun realizable = verify("'" + gains + " --certificate realizable --export-sdpa '" + sdpa.string() + "'", work);
  EXPECT_EQ(realizable.exit_code, 0) << realizable.stdout_text << realizable.stderr_text;
  EXPECT_THAT(realizable.stdout_text, HasSubstr("verdict: pass (certificate: realizable)"));
  EXPECT_THAT(read(sdpa), HasSubstr("* spoofguard Theorem R"));
  for (const char* certificate : {"paper", "both"}) {
    const ToolRun run = verify("'" + gains + " --certificate " + certificate + " --quiet", work);
    EXPECT_EQ(run.exit_code, 1) << certificate << ": " << run.stdout_text;
  }
}

TEST(VerifyTool, ScenariosFeedTheSimulationCheck) {
  const fs::path work = scratch("scenario");
  const fs::path report = work / "report.json";
  const ToolRun run = verify(kPaper + " --runs 100 --scenario '" + source("models/scenarios/paper_step_attack.toml") +
                                 "' '" + source("models/scenarios/paper_no_attack.toml") + "' --json '" +
                                 report.string() + "'",
                             work);
  EXPECT_EQ(run.exit_code, 1) << run.stderr_text;
  const nlohmann::json doc = nlohmann::json::parse(read(report));
  const nlohmann::json& results = doc.at("checks")[5].at("results");
  ASSERT_EQ(results.size(), 4u);
  EXPECT_EQ(results[0].at("trajectory"), "paper_step_attack");
  EXPECT_EQ(results[2].at("trajectory"), "paper_no_attack");
  EXPECT_EQ(doc.at("scenarios").size(), 2u);
}

TEST(VerifyTool, HelpAndVersionExitZero) {
  const fs::path work = scratch("help");
  const ToolRun help = verify("--help", work);
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_THAT(help.stdout_text, HasSubstr("--scalar"));
  EXPECT_THAT(help.stdout_text, HasSubstr("Exit status"));
  EXPECT_THAT(help.stdout_text, HasSubstr("eight checks"));
  EXPECT_THAT(help.stdout_text, HasSubstr("--certificate"));
  EXPECT_THAT(help.stdout_text, HasSubstr("identifiability"));
  const ToolRun version = verify("--version", work);
  EXPECT_EQ(version.exit_code, 0);
  EXPECT_THAT(version.stdout_text, HasSubstr("spoofguard-verify"));
}

TEST(VerifyTool, BadInputExitsTwoWithOneLineAndWritesNothing) {
  expect_bad_input("", "model is required", "usage");
  expect_bad_input("'" + source("models/car_like_paper.toml") + "'", "--gains", "no_gains");
  expect_bad_input(kPaper + " --scalar half", "--scalar", "scalar");
  expect_bad_input(kPaper + " --runs 0", "--runs", "runs");
  expect_bad_input(kPaper + " --runs 99", "--runs", "runs99");  // the check needs at least 100
  for (const char* name : {"''", "-"}) {
    const fs::path work = scratch("json_name");
    const ToolRun run = verify(kPaper + " --json " + name, work);
    EXPECT_EQ(run.exit_code, 2) << name;
    EXPECT_THAT(run.stderr_text, HasSubstr("--json: expected a file name")) << name;
  }
  expect_bad_input("'" + source("models/does_not_exist.toml") + "' --gains '" + source("models/gains/paper_gains.json") + "'",
                   "does_not_exist.toml: file: expected a readable file", "missing_model");
  expect_bad_input("'" + source("tests/models/bad_models/nan_in_matrix.toml") + "' --gains '" +
                       source("models/gains/paper_gains.json") + "'",
                   "nan_in_matrix.toml", "bad_model");
  // Gains of another model: the record names car_like_heading.
  expect_bad_input("'" + source("models/car_like_paper.toml") + "' --gains '" +
                       source("models/gains/heading_hand_gains.json") + "'",
                   "heading_hand_gains.json: model: expected \"car_like_paper\"", "other_gains");
  expect_bad_input(kHeading + " --scenario '" + source("models/scenarios/paper_step_attack.toml") + "'",
                   "paper_step_attack.toml: scenario.model: expected a scenario of model \"car_like_heading\"",
                   "other_scenario");
}

TEST(VerifyTool, BrokenGainsRecordNamesTheKey) {
  const fs::path work = scratch("broken_record");
  const fs::path record = work / "gains.json";
  std::ofstream(record) << R"({"model": "car_like_paper", "K": [[1]], "L": [[0]], "Q": [[1]]})";
  expect_bad_input("'" + source("models/car_like_paper.toml") + "' --gains '" + record.string() + "'",
                   "gains.json: K: expected a 5 x 5 array", "broken_record_run");
}

TEST(VerifyTool, ReportIntoAMissingDirectoryIsBadInputBeforeAnyCheck) {
  const fs::path work = scratch("unwritable");
  const ToolRun run = verify(kPaper + " --json '" + (work / "no_such_dir" / "r.json").string() + "'", work);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_EQ(lines(run.stderr_text), 1);
  EXPECT_THAT(run.stderr_text, HasSubstr("--json: expected a file in an existing directory"));
  EXPECT_TRUE(run.stdout_text.empty()) << "no check ran";
  EXPECT_FALSE(fs::exists(work / "no_such_dir"));
}

TEST(VerifyTool, ReportNeverOverwritesAnInput) {
  const fs::path work = scratch("overwrite");
  const fs::path gains = work / "gains.json";
  fs::copy_file(source("models/gains/paper_gains.json"), gains);
  const std::string before = read(gains);
  const ToolRun run = verify("'" + source("models/car_like_paper.toml") + "' --gains '" + gains.string() +
                                 "' --json '" + gains.string() + "'",
                             work);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_THAT(run.stderr_text, HasSubstr("--json: expected an output file different from every input"));
  EXPECT_EQ(read(gains), before);
}

TEST(VerifyTool, ScenarioOfAnotherFileWithTheSameModelNameIsBadInput) {
  // A copy of the paper model with another dt, named the same: its trajectory is of another vehicle.
  const fs::path work = scratch("same_name");
  std::string model = read(source("models/car_like_paper.toml"));
  model.replace(model.find("dt = 0.05"), 9, "dt = 0.10");
  std::ofstream(work / "other.toml") << model;
  std::string scenario = read(source("models/scenarios/paper_step_attack.toml"));
  const std::size_t at = scenario.find("model = ");
  ASSERT_NE(at, std::string::npos);
  scenario.replace(at, scenario.find('\n', at) - at, "model = \"other.toml\"");
  const std::size_t gains_at = scenario.find("gains = ");
  if (gains_at != std::string::npos) {
    scenario.replace(gains_at, scenario.find('\n', gains_at) - gains_at,
                     "gains = \"" + source("models/gains/paper_gains.json") + "\"");
  }
  const std::size_t path_at = scenario.find("file = \"../paths/");
  ASSERT_NE(path_at, std::string::npos);
  scenario.replace(path_at, scenario.find('\n', path_at) - path_at,
                   "file = \"" + source("models/paths/paper_path.toml") + "\"");
  std::ofstream(work / "scenario.toml") << scenario;
  expect_bad_input(kPaper + " --scenario '" + (work / "scenario.toml").string() + "'",
                   "a different file of the same name", "same_name_run");
}
