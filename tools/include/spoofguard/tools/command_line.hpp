#pragma once
// What every spoofguard tool does with its command line (docs/design.md, command-line conventions):
// --help and --version exit 0; any other parse error is one line on stderr and exit 2; run_main is
// the one place that turns what a tool's work throws into its exit status.
#include <CLI/CLI.hpp>
#include <unistd.h>

#include <clocale>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <locale>
#include <map>
#include <new>
#include <optional>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include "spoofguard/common/error.hpp"

namespace spoofguard::tools {

inline constexpr int kExitOk = 0;
inline constexpr int kExitCheckFailed = 1;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitInternalError = 3;

/// "<tool> <project version>": what --version prints (CMake's PROJECT_VERSION, tools/CMakeLists.txt).
inline std::string version_string(const std::string& tool) { return tool + " " + SPOOFGUARD_VERSION; }

/// An options-struct field (common::InvalidOption::field(), "SynthesisOptions::sweep_margins") ->
/// the command-line flag that fills it ("--sweep-margin"): each main passes its own table.
using OptionFlags = std::map<std::string, std::string>;

/// The environment's locale, adopted as a program linked into a larger system would (the C library
/// and the global C++ locale): every output goes through common::text or the classic locale, so
/// the files written do not change with it (tests/tools/locale_test.cpp). A locale the system
/// lacks leaves the C locale in place.
inline void adopt_environment_locale() {
  if (std::setlocale(LC_ALL, "") == nullptr) return;
  try {
    std::locale::global(std::locale(""));
  } catch (const std::runtime_error&) {
    std::setlocale(LC_ALL, "C");
  }
}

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

/// `will_be_created`: a directory the tool creates before writing (spoofguard-synth's --out, "created if
/// missing"); a file whose folder does not exist yet is accepted when that folder is it or one of its
/// ancestors (its nearest existing ancestor was checked writable with it).
inline bool folder_will_be_created(const std::filesystem::path& folder, const std::filesystem::path& will_be_created) {
  namespace fs = std::filesystem;
  if (will_be_created.empty()) return false;
  auto normal = [](const fs::path& path) {  // absolute, resolved, without a trailing separator
    std::error_code ignored;
    fs::path out = fs::weakly_canonical(fs::absolute(path), ignored);
    return out.has_filename() ? out : out.parent_path();
  };
  const fs::path f = normal(folder);
  for (fs::path p = normal(will_be_created); !p.empty(); p = p.parent_path()) {
    if (p == f) return true;
    if (p == p.parent_path()) break;
  }
  return false;
}

/// An output file named by `option` (--json, --export-sdpa, ...) goes to a writable folder and never
/// over an input (a typo like --json GAINS.json would otherwise destroy the gains). Checked before
/// any work, so a bad path costs nothing. Throws common::InputError.
/// A folder that `will_be_created` makes (folder_will_be_created) counts as existing and writable.
inline void check_output_file(const std::filesystem::path& file, const std::string& option,
                              const std::vector<std::filesystem::path>& inputs,
                              const std::filesystem::path& will_be_created = {}) {
  namespace fs = std::filesystem;
  if (file.empty() || file == "-") {
    throw common::InputError(file.string(), option, "expected a file name (standard output is not supported)");
  }
  std::error_code error;
  if (fs::is_directory(file, error)) {
    throw common::InputError(file.string(), option, "expected a file name, got a directory");
  }
  const fs::path folder = file.has_parent_path() ? file.parent_path() : fs::path(".");
  if (!fs::exists(folder, error) && folder_will_be_created(folder, will_be_created)) return;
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

/// An input error's message with its key translated to the tool's flag when the key is an options
/// field of `flags` (a library names the field of the path it was given, the tool the flag).
inline std::string with_flag(const common::InputError& error, const OptionFlags& flags) {
  const auto flag = flags.find(error.key());
  const std::string prefix = error.file() + ": " + error.key() + ": ";
  const std::string message = error.what();
  if (flag == flags.end() || message.compare(0, prefix.size(), prefix) != 0) return message;
  return error.file() + ": " + flag->second + ": " + message.substr(prefix.size());
}

/// The one error path of every spoofguard main (docs/design.md, error channels). Runs the tool's work and
/// turns what it throws into one line on stderr:
///   common::InputError                 "<tool>: <file>: <key>: <expected>"             exit 2
///                                      (a key that is an options field: its flag, through `flags`)
///   common::NumericalError             "<tool>: <input>: numerical error: <what>"      exit 2
///   common::InvalidOption              "<tool>: <flag>: <expected>"                     exit 2
///                                      (the field through `flags`; an unknown field is printed as is)
///   std::filesystem::filesystem_error  "<tool>: <path>: <what the system said>"         exit 2
///   common::InternalError, any other   "<tool>: internal error: <what>"                 exit 3
///   std::exception (std::logic_error, std::out_of_range, std::bad_alloc from a bug)
/// `input` is the file the tool works on, named in messages that do not carry their own file.
/// `flags` maps options-struct fields ("SynthesisOptions::sweep_margins") to the tool's flags.
template <typename Work>
int run_main(const char* tool, const std::string& input, const OptionFlags& flags, Work&& work) {
  try {
    return work();
  } catch (const common::InputError& error) {
    std::fprintf(stderr, "%s: %s\n", tool, one_line(with_flag(error, flags)).c_str());
    return kExitBadInput;
  } catch (const common::NumericalError& error) {
    std::fprintf(stderr, "%s: %s: numerical error: %s\n", tool, input.c_str(), one_line(error.what()).c_str());
    return kExitBadInput;
  } catch (const common::InvalidOption& error) {
    const auto flag = flags.find(error.field());
    const std::string& name = flag == flags.end() ? error.field() : flag->second;
    std::fprintf(stderr, "%s: %s: %s (see --help)\n", tool, name.c_str(), one_line(error.expected()).c_str());
    return kExitBadInput;
  } catch (const std::filesystem::filesystem_error& error) {
    // The file system refused (a full disk, a missing permission): the environment, not a bug.
    std::fprintf(stderr, "%s: %s: %s\n", tool, error.path1().empty() ? input.c_str() : error.path1().c_str(),
                 one_line(error.code().message()).c_str());
    return kExitBadInput;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "%s: internal error: out of memory\n", tool);
  } catch (const std::exception& error) {
    // common::InternalError and everything else no spoofguard code throws on purpose: a bug.
    std::fprintf(stderr, "%s: internal error: %s\n", tool, one_line(error.what()).c_str());
  } catch (...) {
    std::fprintf(stderr, "%s: internal error: an exception that is not a std::exception\n", tool);
  }
  return kExitInternalError;
}

}  // namespace spoofguard::tools
