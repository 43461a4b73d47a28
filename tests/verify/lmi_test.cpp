// LMI (27): assembly against an independent writing, the paper's numbers (docs/math.md 6.2), the
// Schur equivalence (27) <=> (36), the formation error bound against long double, the multiplier
// search against a grid, and check_lmi (docs/verify.md, "LMI (27)").
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "spoofguard/common/error.hpp"
#include "spoofguard/models/model.hpp"
#include "spoofguard/verify/lmi.hpp"

namespace spoofguard::verify {
namespace {

using ::testing::HasSubstr;
using MatrixLD = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;

models::AugmentedSystem paper_system() {
  return models::augment(models::load_model(SPOOFGUARD_SOURCE_DIR "/models/car_like_paper.toml"));
}
Eigen::MatrixXd paper_K() { return 10.0 * Eigen::MatrixXd::Identity(5, 5); }
Eigen::MatrixXd paper_L() {
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(2, 5);
  L(0, 3) = 1;
  L(1, 4) = 1;
  return L;
}
LmiConstants paper_constants() {  // section IV of the paper, rho = -10 (invalid, docs/math.md 5.2)
  LmiConstants c;
  c.rho = -10;
  c.beta = 0.01;
  c.eta = 0.01;
  c.epsilon1 = 1;
  c.epsilon2 = 100;
  c.nu = 0.01;
  return c;
}
LmiConstants valid_constants() {  // rho* = dt v_max / 2, beta slightly above (dt v_max)^2
  LmiConstants c = paper_constants();
  c.rho = 0.05;
  c.beta = 0.0101;
  return c;
}

// (27) written out entry by entry, in long double, independently of assemble_lmi27:
// M = [ -K + c1 I, P^T + c2 I, P^T; P + c3 I, K + c4 I, 0; P, 0, -K ], P = K Aa - L^T Ca,
// c1 = nu + eps1 rho + eps2 beta, c2 = c3 = (eta eps2 - eps1) / 2, c4 = -eps2.
MatrixLD reference_lmi27(const models::AugmentedSystem& s, const Eigen::MatrixXd& K,
                         const Eigen::MatrixXd& L, const LmiConstants& k) {
  const int p = static_cast<int>(K.rows()), m = static_cast<int>(L.rows());
  const long double c1 = (long double)k.nu + (long double)k.epsilon1 * k.rho +
                         (long double)k.epsilon2 * k.beta;
  const long double c2 = ((long double)k.eta * k.epsilon2 - (long double)k.epsilon1) / 2;
  const long double c4 = -(long double)k.epsilon2;
  MatrixLD P(p, p);
  for (int i = 0; i < p; ++i) {
    for (int j = 0; j < p; ++j) {
      long double sum = 0;
      for (int r = 0; r < p; ++r) sum += (long double)K(i, r) * s.Aa(r, j);
      for (int l = 0; l < m; ++l) sum -= (long double)L(l, i) * s.Ca(l, j);
      P(i, j) = sum;
    }
  }
  MatrixLD M = MatrixLD::Zero(3 * p, 3 * p);
  for (int i = 0; i < p; ++i) {
    for (int j = 0; j < p; ++j) {
      const long double delta = i == j ? 1.0L : 0.0L;
      M(i, j) = -(long double)K(i, j) + c1 * delta;
      M(i, p + j) = P(j, i) + c2 * delta;
      M(i, 2 * p + j) = P(j, i);
      M(p + i, j) = P(i, j) + c2 * delta;
      M(p + i, p + j) = (long double)K(i, j) + c4 * delta;
      M(2 * p + i, j) = P(i, j);
      M(2 * p + i, 2 * p + j) = -(long double)K(i, j);
    }
  }
  return M;
}

// Independent eigenvalue route: the general (non-symmetric) Eigen::EigenSolver, largest real part.
double lambda_max_general(const Eigen::MatrixXd& X) {
  const Eigen::EigenSolver<Eigen::MatrixXd> eig(X, false);
  return eig.eigenvalues().real().maxCoeff();
}

TEST(Lmi27, AssemblyMatchesIndependentWritingForThePaper) {
  const models::AugmentedSystem s = paper_system();
  ASSERT_EQ(s.Aa.rows(), 5);
  for (const LmiConstants& k : {paper_constants(), valid_constants()}) {
    const Eigen::MatrixXd M = assemble_lmi27(s, paper_K(), paper_L(), k);
    ASSERT_EQ(M.rows(), 15);
    const MatrixLD ref = reference_lmi27(s, paper_K(), paper_L(), k);
    const double error = static_cast<double>((M.cast<long double>() - ref).norm());
    EXPECT_LE(error, lmi27_formation_error_bound(s, paper_K(), paper_L(), k));
    EXPECT_LT(error, 1e-13);
    EXPECT_EQ(M, M.transpose());  // exactly symmetric by construction
  }
}

TEST(Lmi27, PaperEigenvaluesMatchTheDocs) {
  const models::AugmentedSystem s = paper_system();
  const Eigen::MatrixXd ref_paper = reference_lmi27(s, paper_K(), paper_L(), paper_constants()).cast<double>();
  const Eigen::MatrixXd ref_valid = reference_lmi27(s, paper_K(), paper_L(), valid_constants()).cast<double>();
  EXPECT_NEAR(lambda_max_general(ref_paper), -1.819, 5e-4);
  EXPECT_NEAR(lambda_max_general(ref_valid), 2.633, 5e-4);

  const LmiCheck paper = check_lmi(s, paper_K(), paper_L(), paper_constants(), {});
  EXPECT_EQ(paper.verdict, Verdict::kPass);
  EXPECT_EQ(paper.certificate.definiteness, Definiteness::kCertified);
  EXPECT_TRUE(paper.certificate.factorization_completed);
  EXPECT_NEAR(paper.margin, 1.819, 5e-4);
  EXPECT_NEAR(paper.margin, -lambda_max_general(ref_paper), 1e-10);
  EXPECT_NEAR(paper.lambda_max_schur, -4.629, 5e-4);
  EXPECT_NEAR(paper.coefficients.c1, -8.99, 1e-12);
  EXPECT_NEAR(paper.coefficients.c2, 0.0, 1e-15);
  EXPECT_EQ(paper.coefficients.c4, -100.0);
  EXPECT_GT(paper.certificate.tau, 0.0);
  EXPECT_LT(paper.certificate.tau, 1e-10);
  EXPECT_GT(paper.certificate.formation_error_bound, 0.0);
  EXPECT_EQ(paper.certificate.backend, CholeskyBackend::kDense);
  EXPECT_FALSE(paper.multiplier_search.has_value());
  RecordProperty("paper_tau", std::to_string(paper.certificate.tau));
  std::printf("paper: lambda_max(27) = %.6f, lambda_max(36) = %.6f, tau = %.3e (formation %.3e, "
              "factorization %.3e, eigenvalue %.3e)\n",
              paper.certificate.lambda_max, paper.lambda_max_schur, paper.certificate.tau,
              paper.certificate.formation_error_bound, paper.certificate.factorization_error_bound,
              paper.certificate.eigenvalue_error_bound);

  const LmiCheck valid = check_lmi(s, paper_K(), paper_L(), valid_constants(), {});
  EXPECT_EQ(valid.verdict, Verdict::kFail);
  EXPECT_EQ(valid.certificate.definiteness, Definiteness::kViolated);
  EXPECT_NEAR(valid.margin, -2.633, 5e-4);
  EXPECT_NEAR(valid.lambda_max_schur, 5.275, 5e-4);
  EXPECT_NEAR(valid.coefficients.c1, 1.07, 1e-12);
  // The witness: v^T M v > 0 with the unit eigenvector, checked on the independent matrix.
  const Eigen::VectorXd& v = valid.certificate.eigenvector;
  EXPECT_NEAR(v.norm(), 1.0, 1e-12);
  EXPECT_NEAR(v.dot(ref_valid * v), 2.633, 5e-4);
  // docs/math.md 7.1: the witness lives on the heading error (component 3 of the first block)...
  // ...at least partly; the eigenvector is not unique in general, so only its Rayleigh quotient is checked.
}

TEST(Lmi27, FormationBoundBoundsTheRoundingErrorOnRandomData) {
  std::mt19937_64 rng(99);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> positive(0.01, 100.0);
  for (int trial = 0; trial < 50; ++trial) {
    const int n = 2 + trial % 4, m = 1 + trial % 3, p = n + m;
    models::AugmentedSystem s;
    s.Aa = Eigen::MatrixXd::NullaryExpr(p, p, [&] { return normal(rng) * 3.7; });
    s.Ca = Eigen::MatrixXd::NullaryExpr(m, p, [&] { return normal(rng); });  // general, not [0 I]
    const Eigen::MatrixXd B = Eigen::MatrixXd::NullaryExpr(p, p, [&] { return normal(rng); });
    const Eigen::MatrixXd K = B * B.transpose() + 0.1 * Eigen::MatrixXd::Identity(p, p);
    const Eigen::MatrixXd L = Eigen::MatrixXd::NullaryExpr(m, p, [&] { return normal(rng) * 11.3; });
    LmiConstants k;
    k.rho = normal(rng) / 3;
    k.beta = positive(rng) / 7;
    k.eta = positive(rng) / 13;
    k.epsilon1 = positive(rng);
    k.epsilon2 = positive(rng);
    k.nu = positive(rng) / 1000;
    const Eigen::MatrixXd M = assemble_lmi27(s, K, L, k);
    const MatrixLD ref = reference_lmi27(s, K, L, k);
    const double error = static_cast<double>((M.cast<long double>() - ref).norm());
    const double bound = lmi27_formation_error_bound(s, K, L, k);
    EXPECT_LE(error, bound) << trial;
    EXPECT_GT(error, 0.0) << trial;  // random data do round
    // Not vacuous: of order p u ||M||.
    EXPECT_LT(bound, 50.0 * p * std::ldexp(1.0, -53) * M.norm()) << trial;
  }
}

// The Schur step: sign(lambda_max(27)) = sign(lambda_max(36)) for K > 0. Half of the cases are
// built to be feasible (Ca = I, G contracting, epsilon2 > lambda_max(K)), half are random.
TEST(Schur, SignOfLambdaMaxOf27EqualsThatOf36) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int negative = 0, positive_count = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const int p = 2 + trial % 5;
    models::AugmentedSystem s;
    s.Aa = Eigen::MatrixXd::NullaryExpr(p, p, [&] { return normal(rng); });
    s.Ca = Eigen::MatrixXd::Identity(p, p);
    const Eigen::MatrixXd B = Eigen::MatrixXd::NullaryExpr(p, p, [&] { return normal(rng); });
    const Eigen::MatrixXd K = B * B.transpose() + 0.5 * Eigen::MatrixXd::Identity(p, p);
    LmiConstants k;
    k.rho = 0.05;
    k.beta = 0.0101;
    k.eta = 0.01;
    Eigen::MatrixXd L;
    if (trial % 2 == 0) {
      Eigen::MatrixXd G = Eigen::MatrixXd::NullaryExpr(p, p, [&] { return normal(rng); });
      G *= (0.1 + 0.8 * unit(rng)) / G.operatorNorm();
      L = (K * (s.Aa - G)).transpose();  // G = Aa - K^-1 L^T
      const double kmax = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(K).eigenvalues().maxCoeff();
      k.epsilon2 = kmax * (1.5 + 20 * unit(rng));
      k.epsilon1 = unit(rng);
      k.nu = 1e-3 * unit(rng);
    } else {
      L = Eigen::MatrixXd::NullaryExpr(p, p, [&] { return normal(rng); });
      k.epsilon1 = 10 * unit(rng);
      k.epsilon2 = 20 * unit(rng);
      k.nu = unit(rng);
    }
    const LmiCheck check = check_lmi(s, K, L, k, {});
    ASSERT_TRUE(std::isfinite(check.lambda_max_schur));
    if (std::abs(check.certificate.lambda_max) < 1e-8 || std::abs(check.lambda_max_schur) < 1e-8) continue;
    EXPECT_EQ(check.certificate.lambda_max < 0, check.lambda_max_schur < 0) << trial;
    (check.certificate.lambda_max < 0 ? negative : positive_count)++;
  }
  EXPECT_GE(negative, 10);
  EXPECT_GE(positive_count, 10);
}

// Heading-trusted model (C = I_3, Phi = [I_2; 0], A_f = 10 I_3, dt = 0.05, p = 6). Aa = [I 0; 0.5I 0.5I],
// Ca = [0 I]. With M = K^-1 L^T = [2 I; 1.5 I], G = Aa - M Ca = [1 -2; 0.5 -1] (x) I_3 is nilpotent
// (G^2 = 0), and K = I + G^T G solves G^T K G - K = -I. L^T = K M.
struct HeadingGains {
  Eigen::MatrixXd K, L;
};
HeadingGains heading_gains() {
  Eigen::Matrix2d g;
  g << 1, -2, 0.5, -1;
  const Eigen::Matrix3d I3 = Eigen::Matrix3d::Identity();
  Eigen::MatrixXd G(6, 6), Mgain(6, 3);
  G << g(0, 0) * I3, g(0, 1) * I3, g(1, 0) * I3, g(1, 1) * I3;
  Mgain << 2 * I3, 1.5 * I3;
  HeadingGains out;
  out.K = Eigen::MatrixXd::Identity(6, 6) + G.transpose() * G;
  out.L = (out.K * Mgain).transpose();
  return out;
}

// The constants (27) uses for the heading model: its [assumption3] is "auto" and its multipliers are
// searched, so eta = 0 (docs/verify.md) and rho, beta are the suprema of docs/math.md D19-D20 at eta = 0,
// written out here: rho* = dt v_max / 2, beta* = (dt v_max)^2. Multipliers start at 1.
LmiConstants heading_auto_constants(const models::Model& model) {
  EXPECT_FALSE(model.assumption3.rho || model.assumption3.beta || model.assumption3.eta) << "heading constants auto";
  const double a = model.dt * model.vehicle.v_max;
  LmiConstants c;
  c.rho = a / 2;
  c.beta = a * a;
  c.eta = 0;
  c.epsilon1 = c.epsilon2 = c.nu = 1;
  return c;
}

TEST(MultiplierSearch, FindsFeasibleMultipliersForTheHeadingModelAtLeastAsGoodAsAGrid) {
  const models::Model model = models::load_model(SPOOFGUARD_SOURCE_DIR "/models/car_like_heading.toml");
  const models::AugmentedSystem s = models::augment(model);
  ASSERT_EQ(s.Aa.rows(), 6);
  const HeadingGains gains = heading_gains();
  // The construction: G nilpotent.
  const Eigen::MatrixXd G = s.Aa - gains.K.llt().solve(gains.L.transpose()) * s.Ca;
  ASSERT_LT((G * G).norm(), 1e-12);

  const LmiConstants start = heading_auto_constants(model);
  const FreeMultipliers free{true, true, true};

  // Independent coarse grid: 10^-6 ... 10^4 in steps of a factor sqrt(10) (eps2 finer near its
  // optimum range), via assemble + its own solver.
  double grid_best = std::numeric_limits<double>::infinity();
  for (int a = -12; a <= 8; a += 2) {
    for (int b = -4; b <= 8; ++b) {
      for (int c = -12; c <= 8; c += 2) {
        LmiConstants k = start;
        k.epsilon1 = std::pow(10.0, a / 2.0);
        k.epsilon2 = std::pow(10.0, b / 2.0);
        k.nu = std::pow(10.0, c / 2.0);
        const Eigen::MatrixXd M = assemble_lmi27(s, gains.K, gains.L, k);
        grid_best = std::min(grid_best, lambda_max_general(M));
      }
    }
  }
  ASSERT_LT(grid_best, 0.0) << "the hand-made gains should be LMI-feasible";

  const MultiplierSearch found = search_multipliers(s, gains.K, gains.L, start, free);
  std::printf("heading: grid best lambda_max = %.6f, search = %.6f (eps1 %.4g, eps2 %.4g, nu %.4g, %d evaluations)\n",
              grid_best, found.lambda_max, found.constants.epsilon1, found.constants.epsilon2,
              found.constants.nu, found.evaluations);
  EXPECT_LT(found.lambda_max, 0.0);
  // The best margin is at least the grid's; a free nu then takes half of it (nu + s adds at most s
  // to lambda_max), so the returned lambda_max is at most half the grid's best.
  EXPECT_LE(found.lambda_max, grid_best / 2.0 + 1e-9);
  EXPECT_GT(found.constants.nu, 1e-3) << "nu balanced, not left at its lower bound";
  EXPECT_GT(found.evaluations, 10);
  for (double x : {found.constants.epsilon1, found.constants.epsilon2, found.constants.nu}) {
    EXPECT_GE(x, 1e-8);
    EXPECT_LE(x, 1e8);
  }
  // rho, beta, eta untouched; lambda_max is the value at the returned constants.
  EXPECT_EQ(found.constants.rho, start.rho);
  EXPECT_EQ(found.constants.beta, start.beta);
  EXPECT_EQ(found.constants.eta, start.eta);
  EXPECT_NEAR(found.lambda_max,
              lambda_max_general(assemble_lmi27(s, gains.K, gains.L, found.constants)), 1e-10);

  // Deterministic.
  const MultiplierSearch again = search_multipliers(s, gains.K, gains.L, start, free);
  EXPECT_EQ(again.lambda_max, found.lambda_max);
  EXPECT_EQ(again.evaluations, found.evaluations);

  // check_lmi with free multipliers: searched, certified, sources marked.
  LmiConstantSources sources;
  sources.rho = sources.beta = sources.eta = ConstantSource::kDeclared;
  const LmiCheck check = check_lmi(s, gains.K, gains.L, start, sources, free);
  ASSERT_TRUE(check.multiplier_search.has_value());
  EXPECT_EQ(check.verdict, Verdict::kPass);
  EXPECT_EQ(check.sources.epsilon1, ConstantSource::kSearched);
  EXPECT_EQ(check.sources.epsilon2, ConstantSource::kSearched);
  EXPECT_EQ(check.sources.nu, ConstantSource::kSearched);
  EXPECT_EQ(check.sources.rho, ConstantSource::kDeclared);
  EXPECT_NEAR(check.margin, -found.lambda_max, 1e-9);
  EXPECT_LT(check.lambda_max_schur, 0.0);

  // Only nu free: epsilon1, epsilon2 keep their start values.
  FreeMultipliers only_nu;
  only_nu.nu = true;
  const MultiplierSearch nu_only = search_multipliers(s, gains.K, gains.L, found.constants, only_nu);
  EXPECT_EQ(nu_only.constants.epsilon1, found.constants.epsilon1);
  EXPECT_EQ(nu_only.constants.epsilon2, found.constants.epsilon2);
  EXPECT_LE(nu_only.lambda_max, found.lambda_max / 2.0 + 1e-9);
  // Nothing free: the value at the start.
  const MultiplierSearch none = search_multipliers(s, gains.K, gains.L, start, {});
  EXPECT_EQ(none.constants.epsilon1, 1.0);
  EXPECT_NEAR(none.lambda_max, lambda_max_general(assemble_lmi27(s, gains.K, gains.L, start)), 1e-10);
}

TEST(Lmi27, PaperConfigurationStaysInfeasibleUnderTheSearch) {
  // docs/math.md 7.1: with valid constants c1 > 0 for every multiplier choice, so lambda_max > 0.
  const models::AugmentedSystem s = paper_system();
  const FreeMultipliers free{true, true, true};
  const LmiCheck check = check_lmi(s, paper_K(), paper_L(), valid_constants(), {}, free);
  EXPECT_EQ(check.verdict, Verdict::kFail);
  EXPECT_GT(check.certificate.lambda_max, 0.0);
}

TEST(Lmi27, RejectsWrongSizesAndNonFiniteData) {
  const models::AugmentedSystem s = paper_system();
  try {
    assemble_lmi27(s, Eigen::MatrixXd::Identity(3, 3), paper_L(), paper_constants());
    FAIL() << "expected common::InternalError";
  } catch (const common::InternalError& e) {
    EXPECT_THAT(e.what(), HasSubstr("K is 3 x 3, expected p x p = 5 x 5"));
  }
  try {
    check_lmi(s, paper_K(), Eigen::MatrixXd::Zero(5, 2), paper_constants(), {});
    FAIL() << "expected common::InternalError";
  } catch (const common::InternalError& e) {
    EXPECT_THAT(e.what(), HasSubstr("L is 5 x 2, expected m x p = 2 x 5"));
  }
  EXPECT_THROW(lmi27_formation_error_bound(s, paper_K(), paper_L().transpose(), paper_constants()),
               common::InternalError);
  Eigen::MatrixXd K = paper_K();
  K(2, 1) = std::nan("");
  try {
    assemble_lmi27(s, K, paper_L(), paper_constants());
    FAIL() << "expected common::NumericalError";
  } catch (const common::NumericalError& e) {
    EXPECT_THAT(e.what(), HasSubstr("K(2, 1) is nan"));
  }
  LmiConstants bad = paper_constants();
  bad.epsilon2 = std::numeric_limits<double>::infinity();
  try {
    check_lmi(s, paper_K(), paper_L(), bad, {});
    FAIL() << "expected common::NumericalError";
  } catch (const common::NumericalError& e) {
    EXPECT_THAT(e.what(), HasSubstr("epsilon2 is inf"));
  }
  // An asymmetric K makes (27) asymmetric: the certificate refuses it.
  Eigen::MatrixXd Ka = paper_K();
  Ka(0, 1) = 1.0;
  try {
    check_lmi(s, Ka, paper_L(), paper_constants(), {});
    FAIL() << "expected common::NumericalError";
  } catch (const common::NumericalError& e) {
    EXPECT_THAT(e.what(), HasSubstr("not symmetric"));
  }
  // K not positive definite: (36) is undefined (NaN), (27) is violated through its -K block.
  const LmiCheck indefinite = check_lmi(s, -paper_K(), paper_L(), paper_constants(), {});
  EXPECT_EQ(indefinite.verdict, Verdict::kFail);
  EXPECT_TRUE(std::isnan(indefinite.lambda_max_schur));
}

TEST(Lmi27, Strings) {
  EXPECT_EQ(to_string(ConstantSource::kDeclared), "declared");
  EXPECT_EQ(to_string(ConstantSource::kRecord), "record");
  EXPECT_EQ(to_string(ConstantSource::kAuto), "auto");
  EXPECT_EQ(to_string(ConstantSource::kSearched), "searched");
}

}  // namespace
}  // namespace spoofguard::verify

namespace spoofguard::verify {
namespace {

TEST(Lmi27, UnderflowingDataIsRefusedNotCertified) {
  // K = 2^-1074 I: K Aa rounds to 0, so the computed M is -2^-1074 I although the exact (27) is not
  // negative definite (an independent rational computation shows a negative pivot of -(M)). Below
  // 2^-900 the relative rounding model fails: the certificate must refuse, not certify.
  const double t = std::ldexp(1.0, -1074);
  models::AugmentedSystem sys;
  sys.Aa = Eigen::MatrixXd::Constant(2, 2, 0.49);
  sys.Ca = Eigen::MatrixXd(1, 2);
  sys.Ca << 0, 1;
  const Eigen::MatrixXd K = t * Eigen::MatrixXd::Identity(2, 2);
  const Eigen::MatrixXd L = Eigen::MatrixXd::Zero(1, 2);
  LmiConstants c;
  c.epsilon2 = 2 * t;
  const Eigen::MatrixXd M = assemble_lmi27(sys, K, L, c);
  const double bound = lmi27_formation_error_bound(sys, K, L, c);
  EXPECT_GT(bound, 0.0) << "the absolute underflow terms are in the bound";
  try {
    certify_negative_definite(M, bound);
    FAIL() << "certified or decided an underflowing matrix";
  } catch (const common::NumericalError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("below 2^-900"));
  }
  EXPECT_THROW(check_lmi(sys, K, L, c, {}), common::NumericalError);
  // The same data scaled by 2^1000 (exact) is of normal size and is decided: violated, because the
  // exact (27) is not negative definite. With k = 2^-74, J = 0.49 ones(2, 2), c1 = c2 = c3 = 0 and
  // c4 = -2k, M = k [-I J J; J -I 0; J 0 -I]. In the eigenbasis of J (eigenvalues 0.98, 0) each
  // 3 x 3 block [-1 b b; b -1 0; b 0 -1] has the eigenvalues -1 and -1 +- sqrt(2) b, so
  // lambda_max(M) = k (sqrt(2) 0.98 - 1) = 0.386 k > 0 (the 0.49 of the data is the double nearest).
  const double s = std::ldexp(1.0, 1000);
  LmiConstants cs = c;
  cs.epsilon2 *= s;
  const double k = s * t;
  ASSERT_EQ(k, std::ldexp(1.0, -74));
  const NegativeDefiniteCertificate scaled =
      certify_negative_definite(assemble_lmi27(sys, s * K, L, cs), lmi27_formation_error_bound(sys, s * K, L, cs));
  const double expected_lambda = k * (std::sqrt(2.0) * 2.0 * sys.Aa(0, 0) - 1.0);
  EXPECT_EQ(scaled.definiteness, Definiteness::kViolated);
  EXPECT_FALSE(scaled.factorization_completed);
  EXPECT_NEAR(scaled.lambda_max, expected_lambda, 1e-13 * expected_lambda);
  EXPECT_GT(scaled.lambda_max, scaled.tau) << "violated by more than the rounding shift";
  const LmiCheck scaled_check = check_lmi(sys, s * K, L, cs, {});
  EXPECT_EQ(scaled_check.verdict, Verdict::kFail);
  EXPECT_NEAR(scaled_check.margin, -expected_lambda, 1e-13 * expected_lambda);
}

}  // namespace
}  // namespace spoofguard::verify

namespace spoofguard::verify {
namespace {

TEST(MultiplierSearch, ScaleOfTheGainsDoesNotMatter) {
  // (27) is homogeneous: K, L scaled by s with the multipliers scaled by s gives s M. The hand-built
  // heading gains (models/gains/heading_hand_gains.json, per channel K_i = [100 -40; -40 52],
  // L_i^T = [30; 6]) must be certified at every scale, not only where the search box fits.
  const models::Model model = models::load_model(SPOOFGUARD_SOURCE_DIR "/models/car_like_heading.toml");
  const models::AugmentedSystem sys = models::augment(model);
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(6, 6), L = Eigen::MatrixXd::Zero(3, 6);
  for (int i = 0; i < 3; ++i) {
    K(i, i) = 100, K(i, 3 + i) = K(3 + i, i) = -40, K(3 + i, 3 + i) = 52;
    L(i, i) = 30, L(i, 3 + i) = 6;
  }
  const LmiConstants start = heading_auto_constants(model);
  double reference = 0;
  for (double scale : {1.0, 1e-9, 1e9, 1e-150, 1e150}) {
    const LmiCheck check = check_lmi(sys, scale * K, scale * L, start, {}, FreeMultipliers{true, true, true});
    EXPECT_EQ(check.verdict, Verdict::kPass) << scale;
    if (scale == 1.0) reference = check.margin;
    // The margin scales with the gains (to the search's accuracy).
    EXPECT_NEAR(check.margin / scale, reference, 1e-3 * reference) << scale;
  }
}

}  // namespace
}  // namespace spoofguard::verify

namespace spoofguard::verify {
namespace {

TEST(MultiplierSearch, IllConditionedKIsCertifiedWhenDeclaredMultipliersCertifyIt) {
  // x_{k+1} = 0.5 x_k, one measured state, C = Phi = A_f = 1, dt = 0.1, rho = beta = eta = 0
  // (an independent review's case): K = diag(1, d), L = 0. With declared multipliers (27) is certified;
  // a search that chases lambda_max alone drifts to epsilon2 ~ 1e7 where lambda_max is rounding
  // noise (inconclusive), and a box floor nu >= 1e-8 cannot go below lambda_min(K) = d.
  models::AugmentedSystem sys;
  sys.A_ft = Eigen::MatrixXd::Constant(1, 1, 0.1);
  sys.Aa = Eigen::MatrixXd(2, 2);
  sys.Aa << 0.5, 0, 0.1, 0.9;
  sys.Ca = Eigen::MatrixXd(1, 2);
  sys.Ca << 0, 1;
  sys.Phi_a = Eigen::MatrixXd(2, 1);
  sys.Phi_a << 0, 0.1;
  for (double d : {1e-6, 1e-9, 1e-10}) {
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(2, 2);
    K(0, 0) = 1, K(1, 1) = d;
    const Eigen::MatrixXd L = Eigen::MatrixXd::Zero(1, 2);
    LmiConstants declared;
    declared.epsilon1 = 1.8 * d, declared.epsilon2 = 10, declared.nu = 0.1 * d;
    ASSERT_EQ(check_lmi(sys, K, L, declared, {}).verdict, Verdict::kPass) << "declared, d = " << d;
    const LmiCheck searched = check_lmi(sys, K, L, LmiConstants{}, {}, FreeMultipliers{true, true, true});
    EXPECT_EQ(searched.verdict, Verdict::kPass) << "searched, d = " << d << ": lambda_max "
                                                << searched.certificate.lambda_max << ", tau "
                                                << searched.certificate.tau;
  }
}

}  // namespace
}  // namespace spoofguard::verify
