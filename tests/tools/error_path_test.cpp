// tools::run_main, the one error path of every spoofguard main: each kind of exception a tool's work
// can throw becomes one line on stderr and the exit status of docs/design.md (2 bad input or numerical
// trouble, 3 internal error), and an options field is named by the tool's flag.
#include "spoofguard/tools/command_line.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <new>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "spoofguard/common/error.hpp"
#include "tool_run.hpp"

namespace {

namespace common = spoofguard::common;
namespace tools = spoofguard::tools;
using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;

struct Outcome {
  int exit_code;
  std::string stderr_text;
};

const tools::OptionFlags kFlags{{"SynthesisOptions::sweep_margins", "--sweep-margin"}, {"out_dir", "--out"}};

Outcome run(const std::function<int()>& work) {
  testing::internal::CaptureStderr();
  const int exit_code = tools::run_main("spoofguard-test", "input.toml", kFlags, work);
  return {exit_code, testing::internal::GetCapturedStderr()};
}

TEST(RunMain, ReturnsTheExitCodeOfWorkThatDoesNotThrow) {
  const Outcome ok = run([] { return tools::kExitOk; });
  EXPECT_EQ(ok.exit_code, 0);
  EXPECT_EQ(ok.stderr_text, "");
  EXPECT_EQ(run([] { return tools::kExitCheckFailed; }).exit_code, 1);
}

TEST(RunMain, InputErrorIsOneLineExitTwo) {
  const Outcome o = run([]() -> int { throw common::InputError("model.toml", "linear.A", "expected a 3 x 3\nmatrix"); });
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_EQ(o.stderr_text, "spoofguard-test: model.toml: linear.A: expected a 3 x 3 matrix\n");
  EXPECT_EQ(spoofguard::tool_test::lines(o.stderr_text), 1);
}

TEST(RunMain, InputErrorKeyThatIsAnOptionsFieldIsNamedByItsFlag) {
  const Outcome o = run([]() -> int { throw common::InputError("build/out", "out_dir", "expected a writable directory"); });
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_EQ(o.stderr_text, "spoofguard-test: build/out: --out: expected a writable directory\n");
}

TEST(RunMain, NumericalErrorNamesTheInputExitTwo) {
  const Outcome o = run([]() -> int { throw common::NumericalError("K is singular"); });
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_EQ(o.stderr_text, "spoofguard-test: input.toml: numerical error: K is singular\n");
}

TEST(RunMain, InvalidOptionIsTranslatedToTheToolsFlag) {
  const Outcome o = run([]() -> int {
    throw common::InvalidOption("SynthesisOptions::sweep_margins", "expected 2 to 200 margins, got 1");
  });
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_EQ(o.stderr_text, "spoofguard-test: --sweep-margin: expected 2 to 200 margins, got 1 (see --help)\n");
  EXPECT_THAT(o.stderr_text, Not(HasSubstr("SynthesisOptions")));
}

TEST(RunMain, InvalidOptionOfAFieldWithoutAFlagNamesTheField) {
  const Outcome o = run([]() -> int { throw common::InvalidOption("SolverOptions::relative_gap", "expected 0 < relative_gap < 1"); });
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_EQ(o.stderr_text, "spoofguard-test: SolverOptions::relative_gap: expected 0 < relative_gap < 1 (see --help)\n");
}

TEST(RunMain, InternalErrorExitsThreeNeverBadInput) {
  const Outcome o = run([]() -> int { throw common::InternalError("verify/lmi: the block sizes of (27) disagree"); });
  EXPECT_EQ(o.exit_code, 3);
  EXPECT_EQ(o.stderr_text, "spoofguard-test: internal error: verify/lmi: the block sizes of (27) disagree\n");
}

// Exceptions no spoofguard code throws on purpose are bugs: exit 3, "internal error", whatever they say.
TEST(RunMain, AnyOtherExceptionIsAnInternalError) {
  const std::vector<std::function<int()>> bugs{
      []() -> int { throw std::logic_error("broken"); },
      []() -> int { throw std::invalid_argument("broken"); },
      []() -> int { throw std::out_of_range("vector::at"); },
      []() -> int { throw std::runtime_error("broken"); },
      []() -> int { throw std::bad_alloc(); },
      []() -> int { throw 42; },
  };
  for (const auto& bug : bugs) {
    const Outcome o = run(bug);
    EXPECT_EQ(o.exit_code, 3) << o.stderr_text;
    EXPECT_THAT(o.stderr_text, StartsWith("spoofguard-test: internal error: "));
    EXPECT_THAT(o.stderr_text, Not(HasSubstr("input.toml")));
    EXPECT_EQ(spoofguard::tool_test::lines(o.stderr_text), 1);
  }
}

// The file system refusing (a full disk, no permission) is the environment, not a bug: exit 2.
TEST(RunMain, FileSystemErrorNamesThePathExitTwo) {
  const Outcome o = run([]() -> int {
    throw std::filesystem::filesystem_error("rename", "out/x.json",
                                            std::make_error_code(std::errc::permission_denied));
  });
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_THAT(o.stderr_text, StartsWith("spoofguard-test: out/x.json: "));
  EXPECT_THAT(o.stderr_text, HasSubstr(std::make_error_code(std::errc::permission_denied).message()));
}

// --version of every tool is CMake's PROJECT_VERSION (no tool keeps a version string of its own).
TEST(ToolVersion, EveryToolPrintsTheProjectVersion) {
  const std::filesystem::path work = spoofguard::tool_test::scratch("spoofguard_error_path_test", "version");
  const std::vector<std::pair<std::string, std::string>> binaries{{"spoofguard-synth", SPOOFGUARD_SYNTH},
                                                                  {"spoofguard-verify", SPOOFGUARD_VERIFY},
                                                                  {"spoofguard-sim", SPOOFGUARD_SIM},
                                                                  {"spoofguard-emit", SPOOFGUARD_EMIT}};
  for (const auto& [name, binary] : binaries) {
    const spoofguard::tool_test::ToolRun version = spoofguard::tool_test::run_tool(binary, "--version", work);
    EXPECT_EQ(version.exit_code, 0) << name;
    EXPECT_EQ(version.stdout_text, name + " " + SPOOFGUARD_PROJECT_VERSION + "\n");
  }
}

}  // namespace
