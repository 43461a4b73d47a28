// cmake/SpoofguardGenerateGains.cmake as a project outside this tree uses it: a tiny project that
// includes the file, points SPOOFGUARD_SYNTH_EXECUTABLE at the built spoofguard-synth and compiles
// an executable against the generated header. Checks that the header is generated and compiles,
// that editing the model regenerates it (the provenance names the new file's SHA-256, computed
// here with sha256sum, an independent route), and that a model synth rejects fails the build with
// synth's own words and leaves no header behind.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

struct BuildRun {
  int exit_code = -1;
  std::string output;  // stdout and stderr, interleaved as a user sees them
};

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_text(const fs::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out << text;
}

BuildRun shell(const std::string& command, const fs::path& log) {
  const int status = std::system((command + " >" + quote(log.string()) + " 2>&1").c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, read_text(log)};
}

/// SHA-256 of a file by coreutils' sha256sum, not by spoofguard's own implementation.
std::string sha256sum(const fs::path& file, const fs::path& work) {
  const BuildRun run = shell("sha256sum " + quote(file.string()), work / "sha256sum.txt");
  EXPECT_EQ(run.exit_code, 0) << run.output;
  return run.output.substr(0, run.output.find(' '));
}

/// "//   model sha256: <hex>" (any alignment) of a generated header's provenance comment.
std::string provenance_sha256(const std::string& header) {
  std::smatch match;
  const std::regex line(R"(//[ \t]+model sha256:[ \t]+([0-9a-f]{64}))");
  return std::regex_search(header, match, line) ? match[1].str() : std::string("(none)");
}

/// A project outside the spoofguard tree: model/<model file>, main.cpp printing kStates.
class TinyProject {
 public:
  TinyProject(const std::string& name, const fs::path& model, const std::string& model_name)
      : dir_(fs::temp_directory_path() / ("spoofguard_generate_gains_cmake_test_" + name + "_" +
                                          std::to_string(::getpid()))),
        model_name_(model_name) {
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "model");
    model_ = dir_ / "model" / model.filename();
    fs::copy_file(model, model_);
    write_text(dir_ / "CMakeLists.txt",
               "cmake_minimum_required(VERSION 3.25)\n"
               "project(tiny LANGUAGES CXX)\n"
               "include(\"" SPOOFGUARD_SOURCE_DIR "/cmake/SpoofguardGenerateGains.cmake\")\n"
               "# What find_package(spoofguard) would provide: the header-only runtime.\n"
               "add_library(spoofguard::runtime INTERFACE IMPORTED)\n"
               "set_target_properties(spoofguard::runtime PROPERTIES\n"
               "  INTERFACE_INCLUDE_DIRECTORIES \"" SPOOFGUARD_SOURCE_DIR "/runtime/include\")\n"
               "spoofguard_generate_gains(TARGET tiny_gains MODEL model/" +
                   model.filename().string() +
                   ")\n"
                   "add_executable(tiny main.cpp)\n"
                   "target_compile_features(tiny PRIVATE cxx_std_17)\n"
                   "target_link_libraries(tiny PRIVATE tiny_gains)\n");
    write_text(dir_ / "main.cpp", "#include <cstdio>\n#include \"" + model_name + "_gains.hpp\"\n" +
                                      "int main() {\n"
                                      "  namespace g = spoofguard::gains::" + model_name + ";\n"
                                      "  static_assert(g::kGains<float>.kStates == g::kStates);\n"
                                      "  std::printf(\"kStates %d\\n\", g::kStates);\n"
                                      "}\n");
  }
  ~TinyProject() { fs::remove_all(dir_); }

  BuildRun configure() const {
    return shell(std::string(quote(SPOOFGUARD_CMAKE_COMMAND)) + " -S " + quote(dir_.string()) + " -B " +
                     quote(build().string()) + " -G " + quote(SPOOFGUARD_CMAKE_GENERATOR) +
                     " -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=" + quote(SPOOFGUARD_CXX_COMPILER) +
                     " -DSPOOFGUARD_SYNTH_EXECUTABLE=" + quote(SPOOFGUARD_SYNTH),
                 dir_ / "configure.log");
  }
  /// Configures (which must succeed: the model's name is all CMake reads) and builds.
  BuildRun configure_and_build() const {
    const BuildRun configured = configure();
    EXPECT_EQ(configured.exit_code, 0) << configured.output;
    return configured.exit_code == 0 ? build_all() : configured;
  }
  BuildRun build_all() const {
    return shell(std::string(quote(SPOOFGUARD_CMAKE_COMMAND)) + " --build " + quote(build().string()),
                 dir_ / "build.log");
  }
  BuildRun run_tiny() const { return shell(quote((build() / "tiny").string()), dir_ / "tiny.log"); }

  fs::path build() const { return dir_ / "build"; }
  fs::path model() const { return model_; }
  fs::path header() const { return build() / "generated" / "tiny_gains" / (model_name_ + "_gains.hpp"); }
  fs::path record() const { return build() / "generated" / "tiny_gains" / (model_name_ + "_gains.json"); }
  fs::path work() const { return dir_; }

 private:
  fs::path dir_;
  fs::path model_;
  std::string model_name_;
};

/// Replaces the first line that starts with `prefix` (after indentation) by `line`.
void replace_line(const fs::path& file, const std::string& prefix, const std::string& line) {
  std::istringstream in(read_text(file));
  std::string text, current;
  bool replaced = false;
  while (std::getline(in, current)) {
    const auto start = current.find_first_not_of(" \t");
    if (!replaced && start != std::string::npos && current.compare(start, prefix.size(), prefix) == 0) {
      current = line;
      replaced = true;
    }
    text += current + "\n";
  }
  ASSERT_TRUE(replaced) << "no line starting with " << prefix << " in " << file;
  write_text(file, text);
}

void replace_once(const fs::path& file, const std::string& from, const std::string& to) {
  std::string text = read_text(file);
  const auto at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from << " not in " << file;
  text.replace(at, from.size(), to);
  write_text(file, text);
}

}  // namespace

TEST(GenerateGainsCmake, SynthesizesACompilingHeaderAndRegeneratesItWhenTheModelChanges) {
  TinyProject project("rebuild", SPOOFGUARD_SOURCE_DIR "/models/car_like_heading.toml", "car_like_heading");
  const BuildRun built = project.configure_and_build();
  ASSERT_EQ(built.exit_code, 0) << built.output;
  ASSERT_TRUE(fs::exists(project.header())) << built.output;
  EXPECT_TRUE(fs::exists(project.record()));
  const BuildRun tiny = project.run_tiny();
  EXPECT_EQ(tiny.exit_code, 0);
  EXPECT_EQ(tiny.output, "kStates 3\n");
  const std::string first_sha = provenance_sha256(read_text(project.header()));
  EXPECT_EQ(first_sha, sha256sum(project.model(), project.work()));
  const auto first_binary_time = fs::last_write_time(project.build() / "tiny");

  // Nothing changed: nothing is regenerated.
  const auto header_time = fs::last_write_time(project.header());
  ASSERT_EQ(project.build_all().exit_code, 0);
  EXPECT_EQ(fs::last_write_time(project.header()), header_time);

  // Edit the model (its description): the header is regenerated from the new file and the
  // executable that includes it is rebuilt.
  replace_once(project.model(), "description = \"", "description = \"(edited) ");
  const BuildRun rebuilt = project.build_all();
  ASSERT_EQ(rebuilt.exit_code, 0) << rebuilt.output;
  const std::string second_sha = provenance_sha256(read_text(project.header()));
  EXPECT_NE(second_sha, first_sha);
  EXPECT_EQ(second_sha, sha256sum(project.model(), project.work()));
  EXPECT_NE(fs::last_write_time(project.build() / "tiny"), first_binary_time);
  EXPECT_EQ(project.run_tiny().output, "kStates 3\n");

  // Edit it into a model synth rejects (a declared rho that is not a valid constant): the build
  // fails with synth's report, and the header of the previous run is gone.
  replace_line(project.model(), "rho =", "rho = -10.0");
  const BuildRun rejected = project.build_all();
  EXPECT_NE(rejected.exit_code, 0) << rejected.output;
  EXPECT_THAT(rejected.output, HasSubstr("spoofguard-synth failed on model/car_like_heading.toml (exit status 1"));
  EXPECT_THAT(rejected.output, HasSubstr("-10"));
  EXPECT_THAT(rejected.output, HasSubstr("spoofguard-synth: nothing written"));
  EXPECT_FALSE(fs::exists(project.header()));
  EXPECT_FALSE(fs::exists(project.record()));
}

TEST(GenerateGainsCmake, ThePapersModelFailsTheBuildWithSynthsWitness) {
  TinyProject project("paper", SPOOFGUARD_SOURCE_DIR "/models/car_like_paper.toml", "car_like_paper");
  const BuildRun built = project.configure_and_build();
  EXPECT_NE(built.exit_code, 0) << built.output;
  EXPECT_THAT(built.output, HasSubstr("spoofguard-synth failed on model/car_like_paper.toml (exit status 1"));
  EXPECT_THAT(built.output, HasSubstr("rho"));
  EXPECT_THAT(built.output, HasSubstr("-10"));
  EXPECT_FALSE(fs::exists(project.header()));
  EXPECT_FALSE(fs::exists(project.build() / "tiny"));
}

TEST(GenerateGainsCmake, BadInputFailsTheBuildWithSynthsOneLine) {
  TinyProject project("bad", SPOOFGUARD_SOURCE_DIR "/models/car_like_heading.toml", "car_like_heading");
  replace_once(project.model(), "[vehicle]\n", "[vehicle]\nwheel_base = 3.0\n");  // unknown key
  const BuildRun built = project.configure_and_build();
  EXPECT_NE(built.exit_code, 0) << built.output;
  EXPECT_THAT(built.output, HasSubstr("spoofguard-synth failed on model/car_like_heading.toml (exit status 2"));
  EXPECT_THAT(built.output, HasSubstr("wheel_base"));
  EXPECT_FALSE(fs::exists(project.header()));
}
