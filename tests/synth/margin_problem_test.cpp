// Tests for synth/src/margin_problem.cpp against dense definitions written here (docs/synth.md,
// "The margin problem"): M(x) = M(0) + sum_i x_i F_i with M from verify::assemble_lmi27, the
// adjoint tr(Z F_i), the quadratic form tr(W F_i W F_j) (the O(p^4) Hessian), their K-block
// analogues, the variable layout (encode / K / L / constants) and variable_name.
//
// Tolerances: every compared quantity is a sum of products of the data, computed by two routes in
// floating point. For a sum of n products (or a product chain of total inner length n) the
// rounding error of either route is at most gamma_n times the same sum taken in absolute values
// (Higham, "Accuracy and Stability of Numerical Algorithms", 3.1 and 3.5), gamma_n = n u / (1 - n u),
// u = 2^-53. Each check therefore compares |a - b| with 2 gamma_n |.|-sum, n counting every
// term either route adds; these bounds are rigorous, not tuned, and still tight enough that a
// wrong index (an error of order 1 in some entry) fails.
#include "spoofguard/synth/margin_problem.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <limits>
#include <string>
#include <vector>

#include "random_generic_models.hpp"
#include "spoofguard/common/error.hpp"
#include "spoofguard/verify/lmi.hpp"

namespace spoofguard::synth {
namespace {

using ::testing::HasSubstr;

constexpr double kU = 0x1p-53;
double gamma(double n) { return n * kU / (1.0 - n * kU); }

using Rng = test_support::Random;

// A random system: MarginProblem only reads Aa (p x p) and Ca (m x p); a general Ca (not [0 I])
// exercises every entry of the L terms.
models::AugmentedSystem random_system(Rng& rng, Eigen::Index n, Eigen::Index m) {
  models::AugmentedSystem s;
  s.Aa = rng.normal(n + m, n + m);
  s.Ca = rng.normal(m, n + m);
  s.A_ft = Eigen::MatrixXd::Identity(m, m);
  s.Phi_a = Eigen::MatrixXd::Zero(n + m, 1);
  return s;
}

verify::LmiConstants random_constants(Rng& rng) {
  verify::LmiConstants c;
  c.rho = rng.uniform(-0.5, 0.5);
  c.beta = rng.uniform(0.0, 0.5);
  c.eta = rng.uniform(0.0, 0.5);
  c.epsilon1 = rng.uniform(0.1, 3.0);
  c.epsilon2 = rng.uniform(0.1, 3.0);
  c.nu = rng.uniform(0.1, 1.0);
  return c;
}

// The layout of x written out independently of MarginProblem (margin_problem.hpp): K's upper
// triangle row by row, then L row-major, then epsilon1, epsilon2 (when free).
struct Layout {
  Eigen::Index p, m;
  bool e1, e2;
  Eigen::Index k_count() const { return p * (p + 1) / 2; }
  Eigen::Index size() const { return k_count() + m * p + (e1 ? 1 : 0) + (e2 ? 1 : 0); }
  Eigen::Index k(Eigen::Index r, Eigen::Index c) const {  // r <= c
    return r * p - r * (r - 1) / 2 + (c - r);
  }
  Eigen::Index l(Eigen::Index r, Eigen::Index c) const { return k_count() + r * p + c; }
  // E_i = dK/dx_i (zero for non-K variables).
  Eigen::MatrixXd E(Eigen::Index i) const {
    Eigen::MatrixXd E = Eigen::MatrixXd::Zero(p, p);
    for (Eigen::Index r = 0; r < p; ++r) {
      for (Eigen::Index c = r; c < p; ++c) {
        if (k(r, c) == i) E(r, c) = E(c, r) = 1.0;
      }
    }
    return E;
  }
};

struct Case {
  Eigen::Index n, m;
  verify::FreeMultipliers free;
};

const std::vector<Case>& cases() {
  static const std::vector<Case> c = {
      {3, 2, {true, true, true}}, {2, 1, {false, false, false}}, {4, 3, {false, true, false}},
      {1, 1, {true, false, true}}, {5, 2, {true, true, false}},
  };
  return c;
}

MarginProblem random_problem(Rng& rng, const Case& c) {
  return MarginProblem(random_system(rng, c.n, c.m), random_constants(rng), c.free, Normalization{});
}

std::string describe(const Case& c) {
  return "n " + std::to_string(c.n) + ", m " + std::to_string(c.m) + ", free e1 " + std::to_string(c.free.epsilon1) +
         " e2 " + std::to_string(c.free.epsilon2) + " nu " + std::to_string(c.free.nu);
}

TEST(MarginProblem, LmiIsAffineAndEqualsAssembleLmi27) {
  Rng rng(101);
  for (const Case& c : cases()) {
    SCOPED_TRACE(describe(c));
    const models::AugmentedSystem system = random_system(rng, c.n, c.m);
    const verify::LmiConstants declared = random_constants(rng);
    const MarginProblem problem(system, declared, c.free, Normalization{});
    const Eigen::Index p = c.n + c.m, N = 3 * p;
    ASSERT_EQ(problem.size(), (Layout{p, c.m, c.free.epsilon1, c.free.epsilon2}.size()));
    const Eigen::MatrixXd M0 = problem.lmi(Eigen::VectorXd::Zero(problem.size()));
    for (int trial = 0; trial < 3; ++trial) {
      const Eigen::MatrixXd K = rng.symmetric(p), L = rng.normal(c.m, p);
      verify::LmiConstants at = declared;
      at.epsilon1 = rng.uniform(0.1, 3.0);  // used only when free
      at.epsilon2 = rng.uniform(0.1, 3.0);
      const Eigen::VectorXd x = problem.encode(K, L, at);
      // The reference: (27) assembled by verify from K, L and the constants this x stands for.
      verify::LmiConstants expected = declared;
      if (c.free.epsilon1) expected.epsilon1 = at.epsilon1;
      if (c.free.epsilon2) expected.epsilon2 = at.epsilon2;
      if (c.free.nu) expected.nu = 0.0;
      const Eigen::MatrixXd reference = verify::assemble_lmi27(system, K, L, expected);
      Eigen::MatrixXd sum = M0, magnitude = M0.cwiseAbs();
      for (Eigen::Index i = 0; i < problem.size(); ++i) {
        const Eigen::MatrixXd F = problem.lmi_direction(i);
        sum += x(i) * F;
        magnitude += std::abs(x(i)) * F.cwiseAbs();
      }
      // Both routes add at most size() + 1 products per entry (assemble_lmi27: p + m + 3).
      const double g = 2.0 * gamma(static_cast<double>(problem.size() + p + 4));
      for (Eigen::Index r = 0; r < N; ++r) {
        for (Eigen::Index s = 0; s < N; ++s) {
          ASSERT_LE(std::abs(sum(r, s) - reference(r, s)), g * magnitude(r, s)) << "entry " << r << "," << s;
        }
      }
      // lmi(x) is assemble_lmi27 at the decoded point, which is K, L, expected exactly.
      EXPECT_TRUE(problem.lmi(x) == reference);
    }
  }
}

TEST(MarginProblem, LmiDirectionsOfTheMultipliersFollowTheCoefficients35) {
  // dM/d epsilon1: c1 gains rho, c2 = c3 gain -1/2; dM/d epsilon2: c1 gains beta, c2 = c3 gain
  // eta/2, c4 gains -1 (docs/math.md 6.1). Written out blockwise here.
  Rng rng(7);
  const Eigen::Index n = 2, m = 2, p = 4;
  const models::AugmentedSystem system = random_system(rng, n, m);
  const verify::LmiConstants c = random_constants(rng);
  const MarginProblem problem(system, c, {true, true, false}, Normalization{});
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(p, p);
  Eigen::MatrixXd d1 = Eigen::MatrixXd::Zero(3 * p, 3 * p), d2 = d1;
  d1.block(0, 0, p, p) = c.rho * I;
  d1.block(0, p, p, p) = d1.block(p, 0, p, p) = -0.5 * I;
  d2.block(0, 0, p, p) = c.beta * I;
  d2.block(0, p, p, p) = d2.block(p, 0, p, p) = 0.5 * c.eta * I;
  d2.block(p, p, p, p) = -I;
  EXPECT_TRUE(problem.lmi_direction(problem.epsilon1_index()) == d1);
  EXPECT_TRUE(problem.lmi_direction(problem.epsilon2_index()) == d2);
  EXPECT_THROW(problem.lmi_direction(-1), common::InternalError);
  EXPECT_THROW(problem.lmi_direction(problem.size()), common::InternalError);
}

TEST(MarginProblem, LmiAdjointIsTraceOfZTimesDirection) {
  Rng rng(202);
  for (const Case& c : cases()) {
    SCOPED_TRACE(describe(c));
    const MarginProblem problem = random_problem(rng, c);
    const Eigen::Index N = problem.lmi_rows();
    const Eigen::MatrixXd Z = rng.symmetric(N);
    const Eigen::VectorXd g = problem.lmi_adjoint(Z);
    ASSERT_EQ(g.size(), problem.size());
    for (Eigen::Index i = 0; i < problem.size(); ++i) {
      const Eigen::MatrixXd F = problem.lmi_direction(i);
      const double dense = Z.cwiseProduct(F).sum();  // tr(Z F) for symmetric Z
      const double bound = 2.0 * gamma(static_cast<double>(N * N)) * Z.cwiseAbs().cwiseProduct(F.cwiseAbs()).sum();
      EXPECT_LE(std::abs(g(i) - dense), bound) << problem.variable_name(i);
    }
  }
}

TEST(MarginProblem, LmiQuadraticFormIsTraceOfWFiWFj) {
  Rng rng(303);
  for (const Case& c : cases()) {
    SCOPED_TRACE(describe(c));
    const MarginProblem problem = random_problem(rng, c);
    const Eigen::Index N = problem.lmi_rows(), size = problem.size();
    const Eigen::MatrixXd W = rng.symmetric(N);
    const Eigen::MatrixXd H = problem.lmi_quadratic_form(W);
    ASSERT_EQ(H.rows(), size);
    ASSERT_EQ(H.cols(), size);
    std::vector<Eigen::MatrixXd> WF(static_cast<std::size_t>(size)), absWF(static_cast<std::size_t>(size));
    for (Eigen::Index i = 0; i < size; ++i) {
      const Eigen::MatrixXd F = problem.lmi_direction(i);
      WF[static_cast<std::size_t>(i)] = W * F;
      absWF[static_cast<std::size_t>(i)] = W.cwiseAbs() * F.cwiseAbs();
    }
    // tr(A B) of two products of N x N matrices: a chain of inner length 3N on either route.
    const double g = 2.0 * gamma(static_cast<double>(3 * N + 2));
    for (Eigen::Index i = 0; i < size; ++i) {
      for (Eigen::Index j = 0; j < size; ++j) {
        const auto a = static_cast<std::size_t>(i), b = static_cast<std::size_t>(j);
        const double dense = (WF[a] * WF[b]).trace();
        const double bound = g * (absWF[a] * absWF[b]).trace();
        ASSERT_LE(std::abs(H(i, j) - dense), bound)
            << problem.variable_name(i) << " x " << problem.variable_name(j) << ": " << H(i, j) << " vs " << dense;
      }
    }
  }
}

TEST(MarginProblem, KAdjointAndKQuadraticFormUseTheKBlockOnly) {
  Rng rng(404);
  for (const Case& c : cases()) {
    SCOPED_TRACE(describe(c));
    const MarginProblem problem = random_problem(rng, c);
    const Eigen::Index p = problem.p(), size = problem.size();
    const Layout layout{p, c.m, c.free.epsilon1, c.free.epsilon2};
    const Eigen::MatrixXd Z = rng.symmetric(p), W = rng.symmetric(p);
    const Eigen::VectorXd g = problem.k_adjoint(Z);
    const Eigen::MatrixXd H = problem.k_quadratic_form(W);
    ASSERT_EQ(g.size(), size);
    ASSERT_EQ(H.rows(), size);
    ASSERT_EQ(H.cols(), size);
    const double g1 = 2.0 * gamma(static_cast<double>(p * p)), g2 = 2.0 * gamma(static_cast<double>(3 * p + 2));
    for (Eigen::Index i = 0; i < size; ++i) {
      const Eigen::MatrixXd Ei = layout.E(i);
      EXPECT_LE(std::abs(g(i) - Z.cwiseProduct(Ei).sum()), g1 * Z.cwiseAbs().cwiseProduct(Ei).sum())
          << problem.variable_name(i);
      for (Eigen::Index j = 0; j < size; ++j) {
        const Eigen::MatrixXd Ej = layout.E(j);
        const double dense = (W * Ei * W * Ej).trace();
        const double bound = g2 * (W.cwiseAbs() * Ei * W.cwiseAbs() * Ej).trace();
        ASSERT_LE(std::abs(H(i, j) - dense), bound) << problem.variable_name(i) << " x " << problem.variable_name(j);
        if (i >= layout.k_count() || j >= layout.k_count()) {
          ASSERT_EQ(H(i, j), 0.0);
        }
      }
      if (i >= layout.k_count()) {
        EXPECT_EQ(g(i), 0.0) << problem.variable_name(i);
      }
    }
  }
}

TEST(MarginProblem, EncodeDecodeRoundTripAndLayout) {
  Rng rng(505);
  for (const Case& c : cases()) {
    SCOPED_TRACE(describe(c));
    const verify::LmiConstants declared = random_constants(rng);
    const MarginProblem problem(random_system(rng, c.n, c.m), declared, c.free, Normalization{});
    const Eigen::Index p = problem.p();
    const Layout layout{p, c.m, c.free.epsilon1, c.free.epsilon2};
    const Eigen::MatrixXd K = rng.symmetric(p), L = rng.normal(c.m, p);
    verify::LmiConstants at = random_constants(rng);
    const Eigen::VectorXd x = problem.encode(K, L, at);
    ASSERT_EQ(x.size(), layout.size());
    for (Eigen::Index r = 0; r < p; ++r) {
      for (Eigen::Index s = r; s < p; ++s) EXPECT_EQ(x(layout.k(r, s)), K(r, s));
    }
    for (Eigen::Index r = 0; r < c.m; ++r) {
      for (Eigen::Index s = 0; s < p; ++s) EXPECT_EQ(x(layout.l(r, s)), L(r, s));
    }
    EXPECT_TRUE(problem.K(x) == K);  // exact: the entries are copied
    EXPECT_TRUE(problem.L(x) == L);
    const Eigen::Index k_end = layout.k_count() + c.m * p;
    EXPECT_EQ(problem.epsilon1_index(), c.free.epsilon1 ? k_end : -1);
    EXPECT_EQ(problem.epsilon2_index(), c.free.epsilon2 ? k_end + (c.free.epsilon1 ? 1 : 0) : -1);
    const verify::LmiConstants back = problem.constants(x);
    EXPECT_EQ(back.rho, declared.rho);
    EXPECT_EQ(back.beta, declared.beta);
    EXPECT_EQ(back.eta, declared.eta);
    EXPECT_EQ(back.epsilon1, c.free.epsilon1 ? at.epsilon1 : declared.epsilon1);
    EXPECT_EQ(back.epsilon2, c.free.epsilon2 ? at.epsilon2 : declared.epsilon2);
    EXPECT_EQ(back.nu, c.free.nu ? 0.0 : declared.nu);
    // A non-symmetric K is encoded by its symmetric part.
    const Eigen::MatrixXd skew = rng.normal(p, p);
    const Eigen::MatrixXd Ks = problem.K(problem.encode(K + skew - skew.transpose(), L, at));
    EXPECT_LE((Ks - K).cwiseAbs().maxCoeff(), 8.0 * kU * (K.cwiseAbs() + skew.cwiseAbs() * 2.0).maxCoeff());
    EXPECT_THROW(problem.encode(Eigen::MatrixXd::Zero(p + 1, p + 1), L, at), common::InternalError);
    EXPECT_THROW(problem.encode(K, Eigen::MatrixXd::Zero(c.m, p + 1), at), common::InternalError);
  }
}

TEST(MarginProblem, StartIsInsideTheBox) {
  Rng rng(606);
  Normalization nz;
  nz.k_min = 0.5;
  nz.k_max = 4.0;
  nz.multiplier_min = 1e-4;
  nz.multiplier_max = 100.0;
  const MarginProblem problem(random_system(rng, 2, 2), random_constants(rng), {true, true, true}, nz);
  const Eigen::VectorXd x = problem.start();
  EXPECT_TRUE(problem.K(x) == 2.25 * Eigen::MatrixXd::Identity(4, 4));
  EXPECT_TRUE(problem.L(x) == Eigen::MatrixXd::Zero(2, 4));
  EXPECT_EQ(x(problem.epsilon1_index()), 4.0);  // k_max, inside [1e-4, 100]
  EXPECT_EQ(x(problem.epsilon2_index()), 4.0);
  // k_max outside the box: clamped into it.
  nz.multiplier_max = 2.0;
  const MarginProblem clamped(random_system(rng, 2, 2), random_constants(rng), {true, true, true}, nz);
  EXPECT_EQ(clamped.start()(clamped.epsilon1_index()), 1.0);  // multiplier_max / 2
}

TEST(MarginProblem, VariableNames) {
  Rng rng(707);
  const MarginProblem all(random_system(rng, 1, 2), random_constants(rng), {true, true, true}, Normalization{});
  // p = 3, m = 2: K 6 entries, L 6 entries, then epsilon1, epsilon2 (a free nu is no variable).
  ASSERT_EQ(all.size(), 14);
  const std::vector<std::string> expected = {"K(0,0)", "K(0,1)", "K(0,2)", "K(1,1)", "K(1,2)", "K(2,2)", "L(0,0)",
                                             "L(0,1)", "L(0,2)", "L(1,0)", "L(1,1)", "L(1,2)", "epsilon1", "epsilon2"};
  for (Eigen::Index i = 0; i < all.size(); ++i) EXPECT_EQ(all.variable_name(i), expected[static_cast<std::size_t>(i)]);
  EXPECT_THROW(all.variable_name(14), common::InternalError);
  EXPECT_THROW(all.variable_name(-1), common::InternalError);
  try {
    all.variable_name(99);
    ADD_FAILURE() << "expected common::InternalError";
  } catch (const common::InternalError& e) {
    EXPECT_THAT(e.what(), HasSubstr("99"));
  }
  const MarginProblem only2(random_system(rng, 1, 1), random_constants(rng), {false, true, false}, Normalization{});
  ASSERT_EQ(only2.size(), 3 + 2 + 1);
  EXPECT_EQ(only2.variable_name(5), "epsilon2");
  EXPECT_EQ(only2.epsilon1_index(), -1);
}

TEST(MarginProblem, RejectsAnInconsistentNormalization) {
  Rng rng(808);
  const models::AugmentedSystem system = random_system(rng, 2, 1);
  auto message = [&](const Normalization& nz) {
    try {
      MarginProblem problem(system, verify::LmiConstants{}, {}, nz);
    } catch (const common::InvalidOption& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  Normalization bad;
  bad.k_min = 2.0;  // > k_max
  EXPECT_THAT(message(bad), HasSubstr("k_min < k_max"));
  bad = Normalization{};
  bad.k_min = 0.0;
  EXPECT_THAT(message(bad), HasSubstr("k_min"));
  bad = Normalization{};
  bad.multiplier_max = std::numeric_limits<double>::infinity();
  EXPECT_THAT(message(bad), HasSubstr("multiplier_max"));
  bad = Normalization{};
  bad.k_max = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(message(bad), HasSubstr("k_max"));
  models::AugmentedSystem wrong = system;
  wrong.Ca = Eigen::MatrixXd::Zero(1, 2);
  EXPECT_THROW(MarginProblem(wrong, verify::LmiConstants{}, {}, Normalization{}), common::InternalError);
}

}  // namespace
}  // namespace spoofguard::synth
