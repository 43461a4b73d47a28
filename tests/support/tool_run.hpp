#pragma once
// Running a spoofguard tool as a user does, for the tool tests: a scratch folder, the command with
// stdout and stderr captured, the exit status.
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace spoofguard::tool_test {

struct ToolRun {
  int exit_code;
  std::string stdout_text;
  std::string stderr_text;
};

/// An empty folder <tmp>/<prefix>_<name>.
inline std::filesystem::path scratch(const std::string& prefix, const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / (prefix + "_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline std::string read(const std::filesystem::path& file) {
  std::ifstream stream(file);
  std::stringstream buffer;
  buffer << stream.rdbuf();
  return buffer.str();
}

/// Runs `environment 'binary' arguments` through the shell; output goes to files in `work`.
inline ToolRun run_tool(const std::string& binary, const std::string& arguments, const std::filesystem::path& work,
                        const std::string& environment = "") {
  const std::filesystem::path out = work / "stdout.txt", err = work / "stderr.txt";
  const std::string command = environment + " '" + binary + "' " + arguments + " >'" + out.string() + "' 2>'" +
                              err.string() + "'";
  const int status = std::system(command.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, read(out), read(err)};
}

inline int lines(const std::string& text) { return static_cast<int>(std::count(text.begin(), text.end(), '\n')); }

}  // namespace spoofguard::tool_test
