#pragma once
// SDPA sparse format (.dat-s), the input of CSDP, SDPA, DSDP and MOSEK: the writer that verify's
// export of Theorem R (realizable.hpp) and synth's export of the margin problem
// (synth/include/spoofguard/synth/sdpa_export.hpp) both use, so that any SDP solver can
// cross-check them.
//
// SDPA's standard form: minimize c^T y subject to sum_{i=1}^{mDIM} y_i F_i - F_0 >= 0 (blockwise
// positive semidefinite). Entries are written 1-based as "matrix block row column value", upper
// triangle only (row <= column), only nonzero values, 17 significant digits (round-trips every
// double), independent of the global locale.
#include <Eigen/Dense>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

namespace spoofguard::verify {

/// Writes the entries of an SDPA file into `out` (the caller writes the header lines).
class SdpaWriter {
 public:
  explicit SdpaWriter(std::ostringstream& out) : out_(out) {}
  /// The nonzero upper-triangle entries of the symmetric block `S` of matrix `matrix` (0 = F_0).
  void block(Eigen::Index matrix, int block, const Eigen::MatrixXd& S);
  /// One entry (nothing when `value` is 0); i, j 0-based.
  void entry(Eigen::Index matrix, int block, Eigen::Index i, Eigen::Index j, double value);

 private:
  std::ostringstream& out_;
};

/// A whole problem in SDPA form, dense (for the small problems spoofguard exports).
struct SdpaProblem {
  Eigen::VectorXd c;                     ///< minimize c^T y; mDIM = c.size()
  std::vector<Eigen::Index> block_sizes; ///< > 0: a symmetric block; < 0: a diagonal block of -size
  /// F[i][b]: matrix i (0 = F_0, 1 .. mDIM) in block b, |size| x |size| (a diagonal block's
  /// off-diagonal entries are ignored). Empty matrices stand for zero blocks.
  std::vector<std::vector<Eigen::MatrixXd>> F;
  /// sum_i y_i F_i - F_0 in block b (for a solver and for tests).
  Eigen::MatrixXd slack(int b, const Eigen::VectorXd& y) const;
};

/// The problem as SDPA sparse text; `comment` (may be empty or span several lines) goes first,
/// each line prefixed by "* ". Throws common::InternalError when the sizes do not fit.
std::string sdpa_text(const SdpaProblem& problem, const std::string& comment);

/// The key of the common::InputError write_sdpa_text throws (a tool translates it to its flag).
inline constexpr const char* kSdpaFileKey = "SDPA file";

/// Writes `text` to `file` atomically (common::StagedFile). Throws common::InputError naming the
/// file and kSdpaFileKey when the directory is not writable.
void write_sdpa_text(const std::string& text, const std::filesystem::path& file);

}  // namespace spoofguard::verify
