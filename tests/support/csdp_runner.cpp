#include "csdp_runner.hpp"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <vector>

#ifndef SPOOFGUARD_CSDP
#error "SPOOFGUARD_CSDP (the csdp executable) must be defined by CMake"
#endif

namespace spoofguard::test_support {
namespace fs = std::filesystem;
namespace {

// The number after "<key>:" on a line of csdp's stdout; NaN if absent.
double value_after(const std::string& output, const std::string& key) {
  const std::size_t at = output.find(key + ":");
  if (at == std::string::npos) return std::numeric_limits<double>::quiet_NaN();
  const char* begin = output.c_str() + at + key.size() + 1;
  char* end = nullptr;
  const double value = std::strtod(begin, &end);
  return end == begin ? std::numeric_limits<double>::quiet_NaN() : value;
}

CsdpResult run_in(const fs::path& input, const fs::path& dir) {
  const fs::path solution = dir / "solution.txt", stdout_file = dir / "stdout.txt";
  const std::string program = SPOOFGUARD_CSDP, input_text = fs::absolute(input).string(),
                    solution_text = solution.string();
  const auto started = std::chrono::steady_clock::now();
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("csdp_runner: fork failed: ") + std::strerror(errno));
  if (pid == 0) {  // child: only async-signal-safe calls until exec
    const int fd = ::open(stdout_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    if (fd < 0 || ::chdir(dir.c_str()) != 0 || ::dup2(fd, STDOUT_FILENO) < 0) ::_exit(127);
    const char* argv[] = {program.c_str(), input_text.c_str(), solution_text.c_str(), nullptr};
    ::execv(program.c_str(), const_cast<char* const*>(argv));
    ::_exit(127);
  }
  int wstatus = 0;
  while (::waitpid(pid, &wstatus, 0) < 0) {
    if (errno != EINTR) throw std::runtime_error(std::string("csdp_runner: waitpid failed: ") + std::strerror(errno));
  }
  CsdpResult r;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  r.status = WIFEXITED(wstatus) ? WEXITSTATUS(wstatus) : -1;
  if (r.status == 127) throw std::runtime_error("csdp_runner: cannot run " + program);
  r.output = read_file(stdout_file);
  r.primal_objective = value_after(r.output, "Primal objective value");
  r.dual_objective = value_after(r.output, "Dual objective value");
  r.relative_gap = value_after(r.output, "Real Relative Gap");
  r.primal_infeasibility = value_after(r.output, "Relative primal infeasibility");
  r.dual_infeasibility = value_after(r.output, "Relative dual infeasibility");
  if (fs::exists(solution)) {
    const std::string text = read_file(solution);
    std::istringstream first_line(text.substr(0, text.find('\n')));
    std::vector<double> y;
    for (double v; first_line >> v;) y.push_back(v);
    r.y = Eigen::Map<const Eigen::VectorXd>(y.data(), static_cast<Eigen::Index>(y.size()));
  }
  if (r.status == 0 && (r.y.size() == 0 || !std::isfinite(r.dual_objective))) {
    throw std::runtime_error("csdp_runner: csdp exited 0 but its output could not be parsed:\n" + r.output);
  }
  return r;
}

}  // namespace

TemporaryDirectory::TemporaryDirectory() {
  std::string pattern = (fs::temp_directory_path() / "spoofguard_csdp_XXXXXX").string();
  std::vector<char> buffer(pattern.begin(), pattern.end());
  buffer.push_back('\0');
  if (::mkdtemp(buffer.data()) == nullptr) {
    throw std::runtime_error(std::string("TemporaryDirectory: cannot create one: ") + std::strerror(errno));
  }
  path_ = buffer.data();
}

TemporaryDirectory::~TemporaryDirectory() {
  std::error_code ignored;
  fs::remove_all(path_, ignored);
}

std::string read_file(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

double CsdpResult::margin() const {
  return y.size() == 0 ? std::numeric_limits<double>::quiet_NaN() : y(y.size() - 1);
}

CsdpResult run_csdp(const fs::path& sdpa_file) {
  const TemporaryDirectory dir;
  return run_in(sdpa_file, dir.path());
}

CsdpResult run_csdp_on_text(const std::string& sdpa_text) {
  const TemporaryDirectory dir;
  const fs::path input = dir.path() / "problem.dat-s";
  {
    std::ofstream out(input, std::ios::binary);
    out << sdpa_text;
    if (!out.flush()) throw std::runtime_error("csdp_runner: cannot write " + input.string());
  }
  return run_in(input, dir.path());
}

}  // namespace spoofguard::test_support
