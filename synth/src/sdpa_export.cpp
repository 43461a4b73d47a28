// The margin problem in SDPA sparse format (the mapping is documented in sdpa_export.hpp).
#include "spoofguard/synth/sdpa_export.hpp"

#include <locale>
#include <sstream>

#include "spoofguard/common/atomic_write.hpp"
#include "spoofguard/common/number_text.hpp"
#include "spoofguard/verify/sdpa_writer.hpp"

namespace spoofguard::synth {
namespace {

std::string range(Eigen::Index first, Eigen::Index count) {  // 1-based y indices
  if (count == 0) return "none";
  if (count == 1) return "y_" + std::to_string(first + 1);
  return "y_" + std::to_string(first + 1) + " .. y_" + std::to_string(first + count);
}

}  // namespace

std::string sdpa_text(const MarginProblem& problem, const std::string& comment) {
  const Eigen::Index p = problem.p(), m = problem.m(), size = problem.size(), N = problem.lmi_rows();
  const Normalization& nz = problem.normalization();
  const Eigen::Index e1 = problem.epsilon1_index(), e2 = problem.epsilon2_index();
  const int multipliers = (e1 >= 0 ? 1 : 0) + (e2 >= 0 ? 1 : 0);
  const int lp_block = 4;
  // Row of multiplier e's lower bound in block 4 (its upper bound is the next row).
  auto lp_row = [&](Eigen::Index e) { return e == e2 && e1 >= 0 ? 2 : 0; };

  std::ostringstream out;
  out.imbue(std::locale::classic());  // the indices are integers: no digit grouping of a global locale
  {
    std::istringstream lines(comment);
    std::string line;
    while (std::getline(lines, line)) out << "* " << line << '\n';
  }
  const Eigen::Index k_count = p * (p + 1) / 2;
  out << "* spoofguard margin problem of LMI (27) (synth/include/spoofguard/synth/sdpa_export.hpp):\n"
      << "*   maximize t s.t. M(x) + t I <= 0, k_min I <= K <= k_max I, multiplier_min <= epsilon_i <= "
         "multiplier_max;\n"
      << "*   here: minimize -t s.t. sum_i y_i F_i - F_0 >= 0, so the optimal t is minus the objective\n"
      << "* p = " << p << ", m = " << m << "; y = (x, t), " << size + 1 << " variables: K upper triangle row by row "
      << range(0, k_count) << ", L row-major " << range(k_count, m * p) << ", epsilon1 "
      << (e1 >= 0 ? range(e1, 1) : std::string("fixed")) << ", epsilon2 "
      << (e2 >= 0 ? range(e2, 1) : std::string("fixed")) << ", t y_" << size + 1 << '\n'
      << "* blocks: 1 -(M(x) + t I) (" << N << "), 2 K - k_min I (" << p << "), 3 k_max I - K (" << p << ")";
  if (multipliers > 0) out << ", 4 diagonal: epsilon - multiplier_min, multiplier_max - epsilon (epsilon1 first)";
  out << '\n'
      << "* k_min = " << common::text::exact(nz.k_min) << ", k_max = " << common::text::exact(nz.k_max)
      << ", multiplier_min = " << common::text::exact(nz.multiplier_min) << ", multiplier_max = " << common::text::exact(nz.multiplier_max)
      << '\n';

  out << size + 1 << '\n' << (multipliers > 0 ? 4 : 3) << '\n' << N << ' ' << p << ' ' << p;
  if (multipliers > 0) out << ' ' << -2 * multipliers;
  out << '\n';
  for (Eigen::Index i = 0; i < size; ++i) out << "0 ";
  out << "-1\n";

  verify::SdpaWriter w(out);
  const Eigen::MatrixXd Ip = Eigen::MatrixXd::Identity(p, p);
  // F_0
  w.block(0, 1, problem.lmi(Eigen::VectorXd::Zero(size)));
  w.block(0, 2, nz.k_min * Ip);
  w.block(0, 3, -nz.k_max * Ip);
  for (const Eigen::Index e : {e1, e2}) {
    if (e < 0) continue;
    w.entry(0, lp_block, lp_row(e), lp_row(e), nz.multiplier_min);
    w.entry(0, lp_block, lp_row(e) + 1, lp_row(e) + 1, -nz.multiplier_max);
  }
  // F_1 .. F_N: the variables x.
  for (Eigen::Index i = 0; i < size; ++i) {
    w.block(i + 1, 1, -problem.lmi_direction(i));
    Eigen::VectorXd unit = Eigen::VectorXd::Zero(size);
    unit(i) = 1.0;
    const Eigen::MatrixXd E = problem.K(unit);  // dK/dx_i (zero for L and the multipliers)
    w.block(i + 1, 2, E);
    w.block(i + 1, 3, -E);
    if (i == e1 || i == e2) {
      w.entry(i + 1, lp_block, lp_row(i), lp_row(i), 1.0);
      w.entry(i + 1, lp_block, lp_row(i) + 1, lp_row(i) + 1, -1.0);
    }
  }
  // F_{N+1}: t.
  w.block(size + 1, 1, -Eigen::MatrixXd::Identity(N, N));
  return out.str();
}

void write_sdpa(const MarginProblem& problem, const std::filesystem::path& file, const std::string& comment) {
  verify::write_sdpa_text(sdpa_text(problem, comment), file);
}

}  // namespace spoofguard::synth
