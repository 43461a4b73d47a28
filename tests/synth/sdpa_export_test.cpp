// Tests for synth/src/sdpa_export.cpp: an SDPA sparse reader written here (independent of the
// writer) rebuilds every block at random y = (x, t) and compares it with -(M(x) + t I),
// K - k_min I, k_max I - K and the multiplier box; write_sdpa is atomic; and CSDP, an independent
// SDP solver, run on the exported margin problem of models/car_like_heading.toml finds the margin
// that synth's Ipopt barrier method finds.
#include "spoofguard/synth/sdpa_export.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "csdp_runner.hpp"
#include "random_generic_models.hpp"
#include "spoofguard/common/error.hpp"
#include "spoofguard/models/model.hpp"
#include "spoofguard/synth/margin_solver.hpp"
#include "spoofguard/verify/lmi.hpp"

namespace spoofguard::synth {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;
namespace fs = std::filesystem;

constexpr double kU = 0x1p-53;
double gamma(double n) { return n * kU / (1.0 - n * kU); }

// An SDPA sparse problem as read from text (SDPA format: comment lines first, starting with '"'
// or '*'; then mDIM, nBLOCK, the block sizes (negative: diagonal), c, and "matrix block i j value"
// entries of the upper triangles).
struct SdpaProblem {
  std::vector<std::string> comments;
  int m = 0;
  std::vector<int> block_sizes;
  Eigen::VectorXd c;
  // F[k][b]: matrix k (0 = F_0), block b (0-based), dense and symmetric.
  std::vector<std::vector<Eigen::MatrixXd>> F;

  Eigen::MatrixXd slack(int b, const Eigen::VectorXd& y) const {  // sum_i y_i F_i - F_0
    Eigen::MatrixXd S = -F[0][static_cast<std::size_t>(b)];
    for (int i = 1; i <= m; ++i) S += y(i - 1) * F[static_cast<std::size_t>(i)][static_cast<std::size_t>(b)];
    return S;
  }
  Eigen::MatrixXd magnitude(int b, const Eigen::VectorXd& y) const {  // |F_0| + sum_i |y_i| |F_i|
    Eigen::MatrixXd S = F[0][static_cast<std::size_t>(b)].cwiseAbs();
    for (int i = 1; i <= m; ++i) {
      S += std::abs(y(i - 1)) * F[static_cast<std::size_t>(i)][static_cast<std::size_t>(b)].cwiseAbs();
    }
    return S;
  }
};

SdpaProblem read_sdpa(const std::string& text) {
  SdpaProblem p;
  std::istringstream in(text);
  std::string line;
  while (in.peek() == '"' || in.peek() == '*') {
    std::getline(in, line);
    p.comments.push_back(line);
  }
  int blocks = 0;
  in >> p.m >> blocks;
  if (!in || p.m <= 0 || blocks <= 0) throw std::runtime_error("read_sdpa: bad mDIM or nBLOCK");
  p.block_sizes.resize(static_cast<std::size_t>(blocks));
  for (int& s : p.block_sizes) in >> s;
  p.c.resize(p.m);
  for (int i = 0; i < p.m; ++i) in >> p.c(i);
  if (!in) throw std::runtime_error("read_sdpa: bad block sizes or c");
  p.F.assign(static_cast<std::size_t>(p.m + 1), {});
  for (auto& matrices : p.F) {
    for (const int s : p.block_sizes) matrices.push_back(Eigen::MatrixXd::Zero(std::abs(s), std::abs(s)));
  }
  int k = 0, b = 0, i = 0, j = 0;
  std::string value_text;
  while (in >> k >> b >> i >> j >> value_text) {
    const double value = std::strtod(value_text.c_str(), nullptr);
    if (k < 0 || k > p.m || b < 1 || b > blocks) throw std::runtime_error("read_sdpa: bad entry " + value_text);
    const int size = std::abs(p.block_sizes[static_cast<std::size_t>(b - 1)]);
    if (i < 1 || j < i || j > size) throw std::runtime_error("read_sdpa: entry outside the upper triangle");
    if (p.block_sizes[static_cast<std::size_t>(b - 1)] < 0 && i != j) {
      throw std::runtime_error("read_sdpa: off-diagonal entry in a diagonal block");
    }
    Eigen::MatrixXd& X = p.F[static_cast<std::size_t>(k)][static_cast<std::size_t>(b - 1)];
    if (X(i - 1, j - 1) != 0.0) throw std::runtime_error("read_sdpa: repeated entry");
    if (value == 0.0) throw std::runtime_error("read_sdpa: explicit zero entry");
    X(i - 1, j - 1) = X(j - 1, i - 1) = value;
  }
  if (!in.eof()) throw std::runtime_error("read_sdpa: trailing garbage");
  return p;
}

using Rng = test_support::Random;

MarginProblem random_problem(Rng& rng, Eigen::Index n, Eigen::Index m, const verify::FreeMultipliers& free,
                             const Normalization& nz = {}) {
  models::AugmentedSystem s;
  s.Aa = rng.normal(n + m, n + m);
  s.Ca = rng.normal(m, n + m);
  s.A_ft = Eigen::MatrixXd::Identity(m, m);
  s.Phi_a = Eigen::MatrixXd::Zero(n + m, 1);
  verify::LmiConstants c;
  c.rho = 0.07;
  c.beta = 0.013;
  c.eta = 0.004;
  c.epsilon1 = 0.6;  // used when fixed
  c.epsilon2 = 1.7;
  c.nu = 0.02;
  return MarginProblem(s, c, free, nz);
}

// Compares every block the reader rebuilds at y with the matrices the problem stands for.
void expect_blocks_match(const MarginProblem& problem, const SdpaProblem& sdpa, const Eigen::VectorXd& y) {
  const Eigen::Index size = problem.size(), p = problem.p(), N = problem.lmi_rows();
  const Normalization& nz = problem.normalization();
  const Eigen::VectorXd x = y.head(size);
  const double t = y(size);
  const Eigen::MatrixXd K = problem.K(x);
  const Eigen::MatrixXd Ip = Eigen::MatrixXd::Identity(p, p);
  std::vector<Eigen::MatrixXd> expected = {
      -(verify::assemble_lmi27(problem.system(), K, problem.L(x), problem.constants(x)) +
        t * Eigen::MatrixXd::Identity(N, N)),
      K - nz.k_min * Ip, nz.k_max * Ip - K};
  Eigen::VectorXd box;
  std::vector<double> box_entries;
  for (const Eigen::Index e : {problem.epsilon1_index(), problem.epsilon2_index()}) {
    if (e < 0) continue;
    box_entries.push_back(x(e) - nz.multiplier_min);
    box_entries.push_back(nz.multiplier_max - x(e));
  }
  if (!box_entries.empty()) {
    expected.push_back(Eigen::Map<Eigen::VectorXd>(box_entries.data(), static_cast<Eigen::Index>(box_entries.size()))
                           .asDiagonal());
  }
  ASSERT_EQ(sdpa.block_sizes.size(), expected.size());
  // The reader's sum adds m + 1 products per entry, assemble_lmi27 p + m + 3: both within
  // gamma_{m + p + 4} of the sum of the absolute terms.
  const double g = 2.0 * gamma(static_cast<double>(sdpa.m + p + 4));
  for (std::size_t b = 0; b < expected.size(); ++b) {
    SCOPED_TRACE("block " + std::to_string(b + 1));
    const Eigen::MatrixXd S = sdpa.slack(static_cast<int>(b), y), A = sdpa.magnitude(static_cast<int>(b), y);
    ASSERT_EQ(S.rows(), expected[b].rows());
    for (Eigen::Index i = 0; i < S.rows(); ++i) {
      for (Eigen::Index j = 0; j < S.cols(); ++j) {
        ASSERT_LE(std::abs(S(i, j) - expected[b](i, j)), g * A(i, j) + 1e-300)
            << "entry " << i << "," << j << ": " << S(i, j) << " vs " << expected[b](i, j);
      }
    }
  }
}

Eigen::VectorXd random_y(Rng& rng, const MarginProblem& problem) {
  Eigen::VectorXd y = rng.normal(problem.size() + 1, 1);
  for (const Eigen::Index e : {problem.epsilon1_index(), problem.epsilon2_index()}) {
    if (e >= 0) y(e) = std::abs(y(e)) * 10.0;
  }
  return y;
}

TEST(SdpaExport, HeaderSizesAndObjective) {
  Rng rng(11);
  const MarginProblem problem = random_problem(rng, 3, 2, {true, true, true});
  const SdpaProblem sdpa = read_sdpa(sdpa_text(problem, "first line\nsecond line"));
  EXPECT_EQ(sdpa.m, problem.size() + 1);
  EXPECT_EQ(sdpa.block_sizes, (std::vector<int>{15, 5, 5, -4}));
  Eigen::VectorXd c = Eigen::VectorXd::Zero(problem.size() + 1);
  c(problem.size()) = -1.0;
  EXPECT_TRUE(sdpa.c == c);
  ASSERT_GE(sdpa.comments.size(), 3u);
  EXPECT_EQ(sdpa.comments[0], "* first line");
  EXPECT_EQ(sdpa.comments[1], "* second line");
  for (const std::string& line : sdpa.comments) EXPECT_THAT(line, StartsWith("*"));
}

TEST(SdpaExport, BlocksMatchTheMarginProblemAtRandomPoints) {
  Rng rng(12);
  struct Case {
    Eigen::Index n, m;
    verify::FreeMultipliers free;
    std::vector<int> blocks;
  };
  const std::vector<Case> cases = {
      {3, 2, {true, true, true}, {15, 5, 5, -4}},
      {2, 2, {false, false, false}, {12, 4, 4}},  // every multiplier fixed: no LP block
      {2, 1, {false, true, true}, {9, 3, 3, -2}},
      {4, 3, {true, false, false}, {21, 7, 7, -2}},
  };
  Normalization nz;
  nz.k_min = 0.01;
  nz.k_max = 3.0;
  nz.multiplier_min = 1e-5;
  nz.multiplier_max = 250.0;
  for (const Case& c : cases) {
    SCOPED_TRACE("n " + std::to_string(c.n) + ", m " + std::to_string(c.m));
    const MarginProblem problem = random_problem(rng, c.n, c.m, c.free, nz);
    const SdpaProblem sdpa = read_sdpa(sdpa_text(problem, ""));
    EXPECT_EQ(sdpa.block_sizes, c.blocks);
    // The directions round-trip exactly (17 significant digits).
    for (Eigen::Index i = 0; i < problem.size(); ++i) {
      EXPECT_TRUE(sdpa.F[static_cast<std::size_t>(i + 1)][0] == -problem.lmi_direction(i)) << problem.variable_name(i);
    }
    for (int trial = 0; trial < 4; ++trial) expect_blocks_match(problem, sdpa, random_y(rng, problem));
  }
}

TEST(SdpaExport, CommentLinesAreMarked) {
  Rng rng(13);
  const MarginProblem problem = random_problem(rng, 1, 1, {});
  const std::string text = sdpa_text(problem, "model \"x\"\n\n*already starred\n12 3 4");
  const SdpaProblem sdpa = read_sdpa(text);
  EXPECT_EQ(sdpa.comments[0], "* model \"x\"");
  EXPECT_EQ(sdpa.comments[1], "* ");
  EXPECT_EQ(sdpa.comments[2], "* *already starred");
  EXPECT_EQ(sdpa.comments[3], "* 12 3 4");  // a comment cannot pass for mDIM
  EXPECT_EQ(sdpa.m, problem.size() + 1);
}

using test_support::read_file;
using test_support::TemporaryDirectory;

TEST(SdpaExport, WriteSdpaIsAtomic) {
  Rng rng(14);
  const MarginProblem problem = random_problem(rng, 2, 1, {true, true, false});
  const TemporaryDirectory temporary;
  const fs::path& dir = temporary.path();
  const fs::path file = dir / "problem.dat-s";
  {
    std::ofstream old(file);
    old << "old contents\n";
  }
  write_sdpa(problem, file, "written");
  EXPECT_EQ(read_file(file), sdpa_text(problem, "written"));
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.push_back(entry.path().filename().string());
  EXPECT_EQ(names, std::vector<std::string>{"problem.dat-s"});  // no temporary left behind

  // A directory that cannot be written: nothing appears, the error names the file and option.
  if (::geteuid() != 0) {  // root writes anywhere
    const fs::path locked = dir / "locked";
    fs::create_directories(locked);
    ::chmod(locked.c_str(), 0500);
    try {
      write_sdpa(problem, locked / "p.dat-s", "");
      ADD_FAILURE() << "expected common::InputError";
    } catch (const common::InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr("p.dat-s"));
      EXPECT_THAT(e.what(), HasSubstr(kSdpaFileKey));
    }
    ::chmod(locked.c_str(), 0700);
    EXPECT_TRUE(fs::is_empty(locked));
  }
  EXPECT_THROW(write_sdpa(problem, dir / "missing" / "p.dat-s", ""), common::InputError);
}

// CSDP on the exported margin problem of the heading-trusted car-like model (docs/math.md 7.3:
// feasible with valid constants), against Ipopt.
TEST(SdpaExport, CsdpAgreesWithIpoptOnCarLikeHeading) {
  const models::Model model = models::load_model(fs::path(SPOOFGUARD_SOURCE_DIR) / "models/car_like_heading.toml");
  const models::AugmentedSystem system = models::augment(model);
  verify::LmiConstants constants;
  constants.rho = model.dt * model.vehicle.v_max / 2.0;  // rho* = dt v_max / 2 (docs/math.md 5)
  constants.beta = 0.0101;                               // just above (dt v_max)^2 = 0.01
  constants.eta = 0.01;
  const MarginProblem problem(system, constants, {true, true, true}, Normalization{});
  const TemporaryDirectory temporary;
  const fs::path file = temporary.path() / "car_like_heading.dat-s";
  write_sdpa(problem, file, "car_like_heading, rho = dt v_max / 2, beta = 0.0101, eta = 0.01");
  const std::string text = read_file(file);
  const test_support::CsdpResult csdp = test_support::run_csdp(file);
  ASSERT_EQ(csdp.status, 0) << csdp.output;
  ASSERT_EQ(csdp.y.size(), problem.size() + 1);
  const double t_csdp = csdp.margin();
  EXPECT_NEAR(t_csdp, -csdp.dual_objective, 1e-7 * (1.0 + std::abs(t_csdp)));  // objective = -t (c = -e_t)
  EXPECT_GT(t_csdp, 0.0) << "(27) is feasible for the heading-trusted configuration";

  const MarginSolution ipopt = solve_margin(problem, Solver::kIpopt);
  ASSERT_EQ(ipopt.status, SolveStatus::kConverged) << ipopt.solver_status;
  // Tolerance. Ipopt stops when mu theta k_max <= max(relative_gap |t|, absolute_gap k_max) (the
  // defaults 1e-4 and 1e-10), and on the central path optimum - t <= mu theta k_max, while its
  // margin -lambda_max(M(x)) lies between its t and the optimum. CSDP's objective is within its
  // duality gap |pobj - dobj| of the optimum, and its y may violate the LMI by its dual
  // infeasibility ||A^T y - Z - C||_F (reported relative to 1 + ||C||_F, C = F_0 here). The sum
  // of the three (plus rounding) bounds |t_ipopt - t_csdp|; 2x allows Ipopt's inexact centering.
  const SdpaProblem sdpa = read_sdpa(text);
  double f0_norm = 0;
  for (const Eigen::MatrixXd& block : sdpa.F[0]) f0_norm += block.squaredNorm();
  f0_norm = std::sqrt(f0_norm);
  const double k_max = problem.normalization().k_max;
  const double barrier_gap = std::max(1e-4 * std::abs(ipopt.margin), 1e-10 * k_max);
  const double csdp_gap = std::abs(csdp.primal_objective - csdp.dual_objective) +
                          csdp.dual_infeasibility * (1.0 + f0_norm);
  const double tolerance = 2.0 * (barrier_gap + csdp_gap) + 1e-12;
  EXPECT_NEAR(ipopt.margin, t_csdp, tolerance) << "barrier gap " << barrier_gap << ", csdp gap " << csdp_gap;
  // Weak duality with CSDP's primal X: every feasible (x, t), Ipopt's among them, has
  // t <= -pobj + |(x, t)| |A(X) - c| with |A(X) - c| <= primal_infeasibility (1 + |c|), |c| = 1.
  Eigen::VectorXd y(ipopt.x.size() + 1);
  y << ipopt.x, ipopt.margin;
  EXPECT_LE(ipopt.margin, -csdp.primal_objective + 2.0 * csdp.primal_infeasibility * y.norm() + 1e-12);
  RecordProperty("t_csdp", std::to_string(t_csdp));
  RecordProperty("t_ipopt", std::to_string(ipopt.margin));
  RecordProperty("csdp_seconds", std::to_string(csdp.seconds));
  RecordProperty("ipopt_seconds", std::to_string(ipopt.seconds));
}

}  // namespace
}  // namespace spoofguard::synth
