#pragma once
// What every spoofguard tool does with its command line (DESIGN.md, command-line conventions):
// --help and --version exit 0; any other parse error is one line on stderr and exit 2.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <optional>
#include <string>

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

}  // namespace spoofguard::tools
