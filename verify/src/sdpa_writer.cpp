// SDPA sparse text (the format is described in sdpa_writer.hpp).
#include "spoofguard/verify/sdpa_writer.hpp"

#include <locale>

#include "spoofguard/common/atomic_write.hpp"
#include "spoofguard/common/error.hpp"
#include "spoofguard/common/number_text.hpp"

namespace spoofguard::verify {

void SdpaWriter::block(Eigen::Index matrix, int block, const Eigen::MatrixXd& S) {
  for (Eigen::Index i = 0; i < S.rows(); ++i) {
    for (Eigen::Index j = i; j < S.cols(); ++j) entry(matrix, block, i, j, S(i, j));
  }
}

void SdpaWriter::entry(Eigen::Index matrix, int block, Eigen::Index i, Eigen::Index j, double value) {
  if (value == 0.0) return;
  out_ << matrix << ' ' << block << ' ' << i + 1 << ' ' << j + 1 << ' ' << common::text::exact(value) << '\n';
}

Eigen::MatrixXd SdpaProblem::slack(int b, const Eigen::VectorXd& y) const {
  const Eigen::Index size = block_sizes.at(static_cast<std::size_t>(b));
  const Eigen::Index dim = size > 0 ? size : -size;
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(dim, dim);
  for (Eigen::Index i = 0; i <= c.size(); ++i) {
    const Eigen::MatrixXd& Fi = F.at(static_cast<std::size_t>(i)).at(static_cast<std::size_t>(b));
    if (Fi.size() == 0) continue;
    const double weight = i == 0 ? -1.0 : y(i - 1);
    if (size > 0) {
      S += weight * Fi;
    } else {
      S.diagonal() += weight * Fi.diagonal();
    }
  }
  return S;
}

std::string sdpa_text(const SdpaProblem& problem, const std::string& comment) {
  const Eigen::Index variables = problem.c.size();
  if (static_cast<Eigen::Index>(problem.F.size()) != variables + 1) {
    throw common::InternalError("verify/sdpa_writer: expected mDIM + 1 matrices F_0 .. F_mDIM");
  }
  std::ostringstream out;
  out.imbue(std::locale::classic());  // the indices are integers: no digit grouping of a global locale
  {
    std::istringstream lines(comment);
    std::string line;
    while (std::getline(lines, line)) out << "* " << line << '\n';
  }
  out << variables << '\n' << problem.block_sizes.size() << '\n';
  for (std::size_t b = 0; b < problem.block_sizes.size(); ++b) out << (b == 0 ? "" : " ") << problem.block_sizes[b];
  out << '\n';
  for (Eigen::Index i = 0; i < variables; ++i) out << (i == 0 ? "" : " ") << common::text::exact(problem.c(i));
  out << '\n';
  SdpaWriter writer(out);
  for (Eigen::Index i = 0; i <= variables; ++i) {
    const auto& blocks = problem.F[static_cast<std::size_t>(i)];
    if (blocks.size() != problem.block_sizes.size()) {
      throw common::InternalError("verify/sdpa_writer: matrix " + std::to_string(i) + " has the wrong number of blocks");
    }
    for (std::size_t b = 0; b < blocks.size(); ++b) {
      const Eigen::MatrixXd& S = blocks[b];
      if (S.size() == 0) continue;
      const Eigen::Index size = problem.block_sizes[b];
      const Eigen::Index dim = size > 0 ? size : -size;
      if (S.rows() != dim || S.cols() != dim) {
        throw common::InternalError("verify/sdpa_writer: block " + std::to_string(b + 1) + " of matrix " +
                                    std::to_string(i) + " has the wrong size");
      }
      if (size > 0) {
        writer.block(i, static_cast<int>(b + 1), S);
      } else {
        for (Eigen::Index k = 0; k < dim; ++k) writer.entry(i, static_cast<int>(b + 1), k, k, S(k, k));
      }
    }
  }
  return out.str();
}

void write_sdpa_text(const std::string& text, const std::filesystem::path& file) {
  common::StagedFile staged(file, text, kSdpaFileKey);
  staged.commit();
}

}  // namespace spoofguard::verify
