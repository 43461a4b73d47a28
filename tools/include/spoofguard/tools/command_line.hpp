#pragma once
// What every spoofguard tool does with its command line (docs/design.md, command-line conventions):
// --help and --version exit 0; any other parse error is one line on stderr and exit 2.
#include <CLI/CLI.hpp>
#include <unistd.h>

#include <cstdio>
#include <exception>
#include <filesystem>
#include <new>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include "spoofguard/common/error.hpp"

namespace spoofguard::tools {

inline constexpr int kExitOk = 0;
inline constexpr int kExitCheckFailed = 1;
inline constexpr int kExitBadInput = 2;

/// Newlines of a library's message folded into spaces: a tool's error is one line.
inline std::string one_line(std::string text) {
  for (char& c : text) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return text;
}

/// Parses argv. Returns the exit code when the tool must stop now (help, version, usage error),
/// nothing when it should go on.
inline std::optional<int> parse_command_line(CLI::App& app, int argc, char** argv, const char* tool) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "%s: %s (see --help)\n", tool, one_line(e.what()).c_str());
    return kExitBadInput;
  }
  return std::nullopt;
}

/// An output file named by `option` (--json, --export-sdpa, ...) goes to a writable folder and never
/// over an input (a typo like --json GAINS.json would otherwise destroy the gains). Checked before
/// any work, so a bad path costs nothing. Throws common::InputError.
inline void check_output_file(const std::filesystem::path& file, const std::string& option,
                              const std::vector<std::filesystem::path>& inputs) {
  namespace fs = std::filesystem;
  if (file.empty() || file == "-") {
    throw common::InputError(file.string(), option, "expected a file name (standard output is not supported)");
  }
  std::error_code error;
  if (fs::is_directory(file, error)) {
    throw common::InputError(file.string(), option, "expected a file name, got a directory");
  }
  const fs::path folder = file.has_parent_path() ? file.parent_path() : fs::path(".");
  if (!fs::is_directory(folder, error)) {
    throw common::InputError(file.string(), option,
                             "expected a file in an existing directory, but " + folder.string() + " is not a directory");
  }
  if (::access(folder.c_str(), W_OK) != 0) {
    throw common::InputError(file.string(), option,
                             "expected a writable directory, " + folder.string() + " is not writable");
  }
  for (const fs::path& input : inputs) {
    std::error_code ignored;
    if (fs::exists(file, ignored) && fs::equivalent(file, input, ignored)) {
      throw common::InputError(file.string(), option,
                               "expected an output file different from every input, got the input " + input.string());
    }
  }
}

/// Runs a tool's work and turns what it throws into one line on stderr and exit 2 (docs/design.md):
/// input errors as they are, numerical trouble and other failures prefixed with `file`.
template <typename Work>
int run_reporting_errors(const char* tool, const std::string& file, Work&& work) {
  try {
    return work();
  } catch (const common::InputError& error) {
    std::fprintf(stderr, "%s: %s\n", tool, one_line(error.what()).c_str());
  } catch (const common::NumericalError& error) {
    std::fprintf(stderr, "%s: %s: numerical error: %s\n", tool, file.c_str(), one_line(error.what()).c_str());
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "%s: %s: out of memory\n", tool, file.c_str());
  } catch (const std::exception& error) {
    std::fprintf(stderr, "%s: %s: %s\n", tool, file.c_str(), one_line(error.what()).c_str());
  }
  return kExitBadInput;
}

}  // namespace spoofguard::tools
