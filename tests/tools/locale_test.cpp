// Every tool adopts the environment's locale (setlocale(LC_ALL, "") and the global C++ locale, as a
// program linked into a larger system would) and still writes the same bytes under LC_ALL=C and
// under the comma-decimal de_DE.UTF-8: spoofguard-verify --json, spoofguard-synth's header and
// record, spoofguard-sim's trajectory.csv and metrics.json, spoofguard-emit's header and record,
// and the tables on stdout. Only measured wall times differ from run to run; they are masked
// before the comparison.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <clocale>
#include <filesystem>
#include <regex>
#include <string>
#include <vector>

#include "tool_run.hpp"

namespace {

namespace fs = std::filesystem;
using spoofguard::tool_test::read;
using spoofguard::tool_test::ToolRun;

constexpr const char* kCommaLocale = "de_DE.UTF-8";
const std::string kSource = SPOOFGUARD_SOURCE_DIR;

/// Wall-clock measurements ("wall_time_s": 0.0123) differ between any two runs; everything else
/// must not. The numbers of these keys become "T".
std::string without_timings(const std::string& text) {
  static const std::regex timing(
      R"re(("(?:wall_time_s|sim_wall_s|mean_step_ns|seconds|solve_seconds|time_s)"\s*:\s*)-?[0-9.eE+-]+)re");
  return std::regex_replace(text, timing, "$1T");
}

/// The table on stdout with the output folder spelled OUT and the lines of measured times dropped.
std::string table_without_timings(std::string text, const std::string& out) {
  for (std::size_t at = text.find(out); at != std::string::npos; at = text.find(out, at)) text.replace(at, out.size(), "OUT");
  static const std::regex timing_line(R"re((^|\n)(sim_wall_s|mean_step_ns) [^\n]*)re");
  return std::regex_replace(text, timing_line, "$1$2 T");
}

/// The files one tool writes, run in `locale`; `arguments` may hold "OUT" for its output folder.
struct Outputs {
  ToolRun run;
  std::vector<std::string> files;
  std::string table;
};

Outputs run_in(const std::string& locale, const std::string& binary, std::string arguments,
               const std::vector<std::string>& written, const std::string& name) {
  const fs::path work = spoofguard::tool_test::scratch("spoofguard_locale_test", name + "_" + locale);
  const std::string out = (work / "out").string();
  fs::create_directories(out);
  for (std::size_t at = arguments.find("OUT"); at != std::string::npos; at = arguments.find("OUT", at + out.size())) {
    arguments.replace(at, 3, out);
  }
  Outputs outputs{spoofguard::tool_test::run_tool(binary, arguments, work, "LC_ALL=" + locale), {}, ""};
  for (const std::string& file : written) outputs.files.push_back(without_timings(read(work / "out" / file)));
  outputs.table = table_without_timings(outputs.run.stdout_text, out);
  return outputs;
}

/// Runs the tool under C and under de_DE.UTF-8 and compares every written file byte for byte.
/// With `same_table`, the table on stdout too (synth's shows solver times; it is left out).
void expect_same_bytes(const std::string& binary, const std::string& arguments, const std::vector<std::string>& written,
                       const std::string& name, bool same_table) {
  const Outputs c = run_in("C", binary, arguments, written, name);
  const Outputs german = run_in(kCommaLocale, binary, arguments, written, name);
  ASSERT_TRUE(c.run.exit_code == 0 || c.run.exit_code == 1) << c.run.stderr_text;  // verify: 1 is a result
  ASSERT_EQ(german.run.exit_code, c.run.exit_code) << german.run.stderr_text;
  for (std::size_t i = 0; i < written.size(); ++i) {
    EXPECT_FALSE(c.files[i].empty()) << written[i];
    EXPECT_EQ(german.files[i], c.files[i]) << name << ": " << written[i] << " differs under " << kCommaLocale;
  }
  if (same_table) {
    EXPECT_EQ(german.table, c.table) << name << ": the table on stdout differs under " << kCommaLocale;
  }
}

class UnderACommaLocale : public ::testing::Test {
 protected:
  void SetUp() override {
    // The test means nothing without the locale: fail (never skip) and say how to get it.
    ASSERT_NE(std::setlocale(LC_ALL, kCommaLocale), nullptr)
        << "the locale " << kCommaLocale << " is missing: run scripts/install-deps (it generates it with locale-gen)";
    char buffer[16];
    std::snprintf(buffer, sizeof buffer, "%.1f", 0.5);
    EXPECT_STREQ(buffer, "0,5") << kCommaLocale << " is expected to write a decimal comma";
    std::setlocale(LC_ALL, "C");
  }
};

TEST_F(UnderACommaLocale, VerifyJsonReportIsTheSame) {
  expect_same_bytes(SPOOFGUARD_VERIFY,
                    "'" + kSource + "/models/car_like_heading.toml' --gains '" + kSource +
                        "/models/gains/heading_hand_gains.json' --runs 100 --json OUT/report.json",
                    {"report.json"}, "verify", true);
}

TEST_F(UnderACommaLocale, SynthHeaderAndRecordAreTheSame) {
  expect_same_bytes(SPOOFGUARD_SYNTH, "'" + kSource + "/models/car_like_heading.toml' --out OUT",
                    {"car_like_heading_gains.hpp", "car_like_heading_gains.json"}, "synth", false);
}

TEST_F(UnderACommaLocale, SimTrajectoryAndMetricsAreTheSame) {
  expect_same_bytes(SPOOFGUARD_SIM, "'" + kSource + "/models/scenarios/paper_step_attack.toml' --out OUT --no-figures",
                    {"trajectory.csv", "metrics.json"}, "sim", true);
}

TEST_F(UnderACommaLocale, EmitHeaderAndRecordAreTheSame) {
  expect_same_bytes(SPOOFGUARD_EMIT,
                    "'" + kSource + "/models/car_like_paper.toml' --gains '" + kSource +
                        "/models/gains/paper_gains.json' --out OUT",
                    {"car_like_paper_gains.hpp", "car_like_paper_gains.json"}, "emit", true);
}

}  // namespace
