// spoofguard-emit end to end: exit codes, one-line errors naming file and key, nothing written on
// failure (including for every bad model file of tests/models/bad_models), atomic replacement.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

const std::string kModel = SPOOFGUARD_SOURCE_DIR "/models/car_like_paper.toml";
const std::string kGains = SPOOFGUARD_SOURCE_DIR "/models/gains/paper_gains.json";

struct RunResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

std::string read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

class EmitTool : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("spoofguard_emit_tool_test_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    out_ = dir_ / "out";
  }
  void TearDown() override { fs::remove_all(dir_); }

  RunResult run(const std::vector<std::string>& args) {
    std::string cmd = quote(SPOOFGUARD_EMIT);
    for (const auto& a : args) cmd += " " + quote(a);
    const fs::path out = dir_ / "stdout.txt", err = dir_ / "stderr.txt";
    cmd += " >" + quote(out.string()) + " 2>" + quote(err.string());
    const int status = std::system(cmd.c_str());
    RunResult r;
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = read_text(out);
    r.err = read_text(err);
    return r;
  }
  fs::path write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
  // A copy of the paper's gains record with one member replaced.
  fs::path gains_with(const std::string& key, const nlohmann::json& value) {
    nlohmann::json j = nlohmann::json::parse(read_text(kGains));
    j[key] = value;
    return write("gains_" + key + ".json", j.dump());
  }
  // Exit 2, exactly one line on stderr mentioning every `needle`, nothing on stdout, no --out.
  void expect_bad_input(const RunResult& r, const std::vector<std::string>& needles) {
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    for (const auto& n : needles) EXPECT_THAT(r.err, HasSubstr(n));
    EXPECT_FALSE(fs::exists(out_)) << "something was written into --out";
  }

  fs::path dir_;
  fs::path out_;
};

std::vector<std::string> listing(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.push_back(entry.path().filename());
  std::sort(names.begin(), names.end());
  return names;
}

TEST_F(EmitTool, HelpSaysTheGainsAreNotVerified) {
  const RunResult r = run({"--help"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_THAT(r.out, HasSubstr("NOT verified"));
  EXPECT_THAT(r.out, HasSubstr("spoofguard-verify"));
  EXPECT_THAT(r.out, HasSubstr("--gains"));
  EXPECT_THAT(r.out, HasSubstr("--header-only-path"));
}

TEST_F(EmitTool, Version) {
  const RunResult r = run({"--version"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_THAT(r.out, HasSubstr("spoofguard-emit "));
}

TEST_F(EmitTool, WritesHeaderAndRecordAndSaysSo) {
  const RunResult r = run({kModel, "--gains", kGains, "--out", out_.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  EXPECT_EQ(listing(out_),
            (std::vector<std::string>{"car_like_paper_gains.hpp", "car_like_paper_gains.json"}));
  EXPECT_THAT(r.out, HasSubstr((out_ / "car_like_paper_gains.hpp").string()));
  EXPECT_THAT(r.out, HasSubstr((out_ / "car_like_paper_gains.json").string()));
  EXPECT_THAT(r.out, HasSubstr("not verified"));
  const nlohmann::json record = nlohmann::json::parse(read_text(out_ / "car_like_paper_gains.json"));
  EXPECT_EQ(record.at("model"), "car_like_paper");
  EXPECT_EQ(record.at("provenance").at("gains_file"), kGains);
}

TEST_F(EmitTool, HeaderOnlyPathPrintsJustThePath) {
  const RunResult r = run({kModel, "--gains", kGains, "--out", out_.string(), "--header-only-path"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, (out_ / "car_like_paper_gains.hpp").string() + "\n");
}

TEST_F(EmitTool, UsageErrorsExitTwo) {
  expect_bad_input(run({kModel, "--out", out_.string()}), {"--gains"});
  expect_bad_input(run({kModel, "--gains", kGains, "--out", out_.string(), "--bogus"}), {"--bogus"});
  expect_bad_input(run({}), {"MODEL"});
}

TEST_F(EmitTool, BadJsonSyntax) {
  const fs::path g = write("syntax.json", "{\"model\": \"car_like_paper\",\n \"K\": [[1, 2,]]}");
  expect_bad_input(run({kModel, "--gains", g.string(), "--out", out_.string()}),
                   {g.string(), "line 2", "byte", "K[0][2]"});
}

TEST_F(EmitTool, WrongKShape) {
  const fs::path g = gains_with("K", nlohmann::json::array({{10, 0}, {0, 10}}));
  expect_bad_input(run({kModel, "--gains", g.string(), "--out", out_.string()}),
                   {g.string(), ": K: ", "5 x 5"});
}

TEST_F(EmitTool, NanInLAsString) {
  nlohmann::json L = nlohmann::json::parse(read_text(kGains)).at("L");
  L[1][4] = "nan";
  const fs::path g = gains_with("L", L);
  expect_bad_input(run({kModel, "--gains", g.string(), "--out", out_.string()}),
                   {g.string(), "L[1][4]", "finite number"});
}

TEST_F(EmitTool, OverflowInL) {
  const fs::path g = write("overflow.json",
                           "{\"model\": \"car_like_paper\", \"L\": [[0, 0, 0, 1e999, 0], [0, 0, 0, 0, 1]]}");
  expect_bad_input(run({kModel, "--gains", g.string(), "--out", out_.string()}),
                   {g.string(), "L[0][3]", "1e999"});
}

TEST_F(EmitTool, ModelNameMismatch) {
  const fs::path g = gains_with("model", "some_other_model");
  expect_bad_input(run({kModel, "--gains", g.string(), "--out", out_.string()}),
                   {g.string(), "model", "car_like_paper", "some_other_model"});
}

TEST_F(EmitTool, MissingFiles) {
  const std::string no_gains = (dir_ / "absent.json").string();
  expect_bad_input(run({kModel, "--gains", no_gains, "--out", out_.string()}), {no_gains});
  const std::string no_model = (dir_ / "absent.toml").string();
  expect_bad_input(run({no_model, "--gains", kGains, "--out", out_.string()}), {no_model});
}

TEST_F(EmitTool, SingularOrIndefiniteKWritesNothing) {
  const nlohmann::json zero = nlohmann::json::array(
      {{0, 0, 0, 0, 0}, {0, 0, 0, 0, 0}, {0, 0, 0, 0, 0}, {0, 0, 0, 0, 0}, {0, 0, 0, 0, 0}});
  const fs::path singular = gains_with("K", zero);
  expect_bad_input(run({kModel, "--gains", singular.string(), "--out", out_.string()}),
                   {singular.string()});
  nlohmann::json negative = zero;
  for (int i = 0; i < 5; ++i) negative[i][i] = -10;
  const fs::path indefinite = gains_with("K", negative);
  expect_bad_input(run({kModel, "--gains", indefinite.string(), "--out", out_.string()}),
                   {indefinite.string()});
}

TEST_F(EmitTool, FailedRunLeavesPreviousOutputUntouched) {
  ASSERT_EQ(run({kModel, "--gains", kGains, "--out", out_.string()}).exit_code, 0);
  const std::string header = read_text(out_ / "car_like_paper_gains.hpp");
  const std::string record = read_text(out_ / "car_like_paper_gains.json");
  const fs::path bad = gains_with("K", nlohmann::json::array({{1}}));
  const RunResult r = run({kModel, "--gains", bad.string(), "--out", out_.string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(read_text(out_ / "car_like_paper_gains.hpp"), header);
  EXPECT_EQ(read_text(out_ / "car_like_paper_gains.json"), record);
  EXPECT_EQ(listing(out_).size(), 2u);  // no temporaries left
}

TEST_F(EmitTool, OutIsARegularFile) {
  const fs::path file = write("not_a_dir", "x");
  const RunResult r = run({kModel, "--gains", kGains, "--out", file.string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("not_a_dir"));
  EXPECT_THAT(r.err, HasSubstr("--out"));
  EXPECT_EQ(read_text(file), "x");
}

TEST_F(EmitTool, EveryBadModelFileExitsTwoAndWritesNothing) {
  const fs::path folder = SPOOFGUARD_SOURCE_DIR "/tests/models/bad_models";
  ASSERT_TRUE(fs::is_directory(folder)) << folder;
  int count = 0;
  for (const auto& entry : fs::directory_iterator(folder)) {
    if (entry.path().extension() != ".toml") continue;
    ++count;
    SCOPED_TRACE(entry.path().filename().string());
    expect_bad_input(run({entry.path().string(), "--gains", kGains, "--out", out_.string()}),
                     {entry.path().filename().string()});
  }
  EXPECT_GE(count, 10);
}

}  // namespace
