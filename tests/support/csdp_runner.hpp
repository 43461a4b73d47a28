#pragma once
// Runs Debian's CSDP (coinor-csdp, `csdp FILE SOLUTION`) on an SDPA sparse file and reads its
// answer: the exit status, the objectives and accuracy measures from stdout, and y from the first
// line of the solution file. The executable is the one CMake found (SPOOFGUARD_CSDP).
//
// CSDP's "dual" problem is SDPA's primal: minimize c^T y s.t. sum_i y_i F_i - F_0 >= 0, so its
// "Dual objective value" is c^T y. For spoofguard's export (sdpa_export.hpp) the last entry of y is
// t, so the margin is y.back() (= minus the dual objective).
#include <Eigen/Dense>
#include <filesystem>
#include <string>

namespace spoofguard::test_support {

struct CsdpResult {
  /// CSDP's exit status: 0 solved, 1 primal infeasible, 2 dual infeasible, 3 partial success
  /// (full accuracy not reached), 4 iteration limit, 5-7 stuck or no progress, 8 singular
  /// matrices, 9 NaN/Inf, >= 10 problems with the input or the parameters. -1: killed by a signal.
  int status = -1;
  double primal_objective = 0;   ///< "Primal objective value" (tr(F_0 X) in CSDP's words)
  double dual_objective = 0;     ///< "Dual objective value" (c^T y)
  double relative_gap = 0;       ///< "Real Relative Gap"
  double primal_infeasibility = 0;  ///< "Relative primal infeasibility"
  double dual_infeasibility = 0;    ///< "Relative dual infeasibility"
  Eigen::VectorXd y;             ///< the solution file's first line (empty if it was not written)
  double seconds = 0;            ///< wall time of the csdp process
  std::string output;            ///< csdp's stdout

  /// t of spoofguard's export: y's last entry (NaN when y is empty).
  double margin() const;
};

/// A fresh directory under the system's temporary directory (mkdtemp), removed with its contents
/// on destruction.
class TemporaryDirectory {
 public:
  TemporaryDirectory();  ///< throws std::runtime_error when it cannot be created
  ~TemporaryDirectory();
  TemporaryDirectory(const TemporaryDirectory&) = delete;
  TemporaryDirectory& operator=(const TemporaryDirectory&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

/// The bytes of a file ("" when it cannot be read).
std::string read_file(const std::filesystem::path& file);

/// Runs csdp on `sdpa_file` in a fresh temporary directory (so no stray param.csdp is read) and
/// parses the result. Throws std::runtime_error if csdp cannot be started, or if it exits 0 and
/// its output cannot be parsed.
CsdpResult run_csdp(const std::filesystem::path& sdpa_file);

/// Same for SDPA text: written to a temporary file first.
CsdpResult run_csdp_on_text(const std::string& sdpa_text);

}  // namespace spoofguard::test_support
