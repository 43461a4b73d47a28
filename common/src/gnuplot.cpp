// Running gnuplot without a shell (common/include/spoofguard/common/gnuplot.hpp).
#include "spoofguard/common/gnuplot.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <fstream>
#include <system_error>
#include <vector>

extern char** environ;

namespace spoofguard::common {

std::string gnuplot_quoted(const std::string& text) {
  std::string out = "'";
  for (char c : text) {
    out += c;
    if (c == '\'') out += '\'';
  }
  return out + "'";
}

std::string first_line(const std::filesystem::path& file) {
  std::ifstream stream(file);
  std::string line;
  while (std::getline(stream, line)) {
    if (line.find_first_not_of(" \t^") != std::string::npos) return line;
  }
  return "";
}

int run_gnuplot(const std::filesystem::path& script, const std::filesystem::path& log) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::string program = "gnuplot", argument = script.string();
  std::vector<char*> argv{program.data(), argument.data(), nullptr};
  pid_t child = 0;
  const int spawn_error = posix_spawnp(&child, "gnuplot", &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawn_error == ENOENT) return -1;
  if (spawn_error != 0) return spawn_error;
  int status = 0;
  while (waitpid(child, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 127) return -1;  // exec failed: not found
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
}

std::string render(const std::filesystem::path& script, const std::filesystem::path& dir,
                   void (*remove_outputs)(const std::filesystem::path&), const std::string& written) {
  const std::filesystem::path log = dir / "gnuplot.log";
  const int status = run_gnuplot(script, log);
  if (status == 0) {
    std::error_code ignored;
    std::filesystem::remove(log, ignored);
    return "";
  }
  const std::string complaint = status < 0 ? "" : first_line(log);
  remove_outputs(dir);
  if (status < 0) return "gnuplot not found on PATH (Debian package gnuplot-nox); " + written + " are written";
  return "gnuplot failed (" + (complaint.empty() ? "exit " + std::to_string(status) : complaint) + "); " + written +
         " are written";
}

}  // namespace spoofguard::common
