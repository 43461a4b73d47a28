// certify_negative_definite (docs/verify.md, "LMI (27)"; docs/math.md 6.4) against independent
// routes: matrices built as Q diag(d) Q^T with known d, and a long double eigensolver of the very
// double matrix that is certified.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <random>
#include <vector>

#include "../../verify/src/cholmod_cholesky.hpp"  // private adapter, tested directly
#include "spoofguard/common/error.hpp"
#include "spoofguard/models/model.hpp"
#include "spoofguard/verify/lmi.hpp"

namespace spoofguard::verify {
namespace {

using ::testing::HasSubstr;
using MatrixLD = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;

// Random orthogonal Q (Householder QR of a Gaussian matrix, signs fixed).
Eigen::MatrixXd random_orthogonal(int n, std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::MatrixXd X(n, n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) X(i, j) = normal(rng);
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(X);
  Eigen::MatrixXd Q = qr.householderQ() * Eigen::MatrixXd::Identity(n, n);
  return Q;
}

// Q diag(d) Q^T, made exactly symmetric (the lower triangle is mirrored).
Eigen::MatrixXd with_spectrum(const Eigen::VectorXd& d, std::mt19937_64& rng) {
  const int n = static_cast<int>(d.size());
  const Eigen::MatrixXd Q = random_orthogonal(n, rng);
  Eigen::MatrixXd M = Q * d.asDiagonal() * Q.transpose();
  for (int j = 0; j < n; ++j)
    for (int i = j + 1; i < n; ++i) M(j, i) = M(i, j);
  return M;
}

// The independent reference: largest eigenvalue of the double matrix, in long double.
long double lambda_max_long_double(const Eigen::MatrixXd& M) {
  const MatrixLD X = M.cast<long double>();
  const Eigen::SelfAdjointEigenSolver<MatrixLD> eig(X, Eigen::EigenvaluesOnly);
  return eig.eigenvalues()(X.rows() - 1);
}

struct Case {
  Eigen::MatrixXd M;
  double d_max;          // the largest of the constructed eigenvalues
  long double truth;     // long double lambda_max of M itself
  enum Kind { kNegative, kIndefinite, kBoundary } kind;
};

std::vector<Case> random_cases() {
  std::mt19937_64 rng(20240611);
  std::uniform_int_distribution<int> size(2, 40);
  std::uniform_real_distribution<double> spread(-5.0, -0.1);
  std::uniform_real_distribution<double> top(0.1, 2.0);
  const double boundary[] = {-1e-12, 1e-12, -1e-9, 1e-9, -1e-15, 1e-15, 0.0, -3e-14, 3e-14, -1e-10};
  std::vector<Case> cases;
  for (int k = 0; k < 200; ++k) {
    const int n = size(rng);
    Eigen::VectorXd d(n);
    for (int i = 0; i < n; ++i) d(i) = spread(rng);
    Case c;
    switch (k % 3) {
      case 0: c.kind = Case::kNegative; d(0) = -top(rng); break;
      case 1: c.kind = Case::kIndefinite; d(0) = top(rng); break;
      default: c.kind = Case::kBoundary; d(0) = boundary[(k / 3) % 10]; break;
    }
    c.M = with_spectrum(d, rng);
    c.d_max = d.maxCoeff();
    c.truth = lambda_max_long_double(c.M);
    cases.push_back(c);
  }
  return cases;
}

TEST(NegativeDefinite, AgreesWithIndependentEigenvaluesOnRandomMatrices) {
  int certified = 0, violated = 0, inconclusive = 0, boundary_inconclusive = 0;
  double tau_min = 1, tau_max = 0;
  std::map<double, std::string> boundary_outcomes;
  for (const Case& c : random_cases()) {
    const double norm = c.M.norm();
    // The construction error is of order n u ||M||: the known d and the long double route agree.
    ASSERT_NEAR(static_cast<double>(c.truth), c.d_max, 1e-13 * norm);
    const NegativeDefiniteCertificate cert = certify_negative_definite(c.M, 0.0);
    EXPECT_EQ(cert.backend, CholeskyBackend::kDense);
    EXPECT_GT(cert.tau, 0.0);
    EXPECT_LT(cert.tau, 1e-11);  // computed, and far below the clear cases
    EXPECT_NEAR(cert.lambda_max, static_cast<double>(c.truth), 1e-13 * norm);
    EXPECT_DOUBLE_EQ(cert.tau, cert.formation_error_bound + cert.factorization_error_bound +
                                   cert.eigenvalue_error_bound);
    // The requirement: never a certificate when the true lambda_max is >= 0.
    if (c.truth >= 0) {
      EXPECT_NE(cert.definiteness, Definiteness::kCertified) << c.d_max;
    }
    if (cert.definiteness == Definiteness::kCertified) {
      EXPECT_LT(c.truth, 0.0L);
      EXPECT_TRUE(cert.factorization_completed);
      ++certified;
    }
    if (cert.definiteness == Definiteness::kViolated) {
      EXPECT_GT(c.truth, 0.0L);
      // The eigenvector is a witness: unit, M v = lambda v, v^T M v > 0 (in long double).
      EXPECT_NEAR(cert.eigenvector.norm(), 1.0, 1e-12);
      EXPECT_LT((c.M * cert.eigenvector - cert.lambda_max * cert.eigenvector).norm(), 1e-12 * norm);
      const Eigen::Matrix<long double, Eigen::Dynamic, 1> v = cert.eigenvector.cast<long double>();
      EXPECT_GT(v.dot(c.M.cast<long double>() * v), 0.0L);
      ++violated;
    }
    if (cert.definiteness == Definiteness::kInconclusive) ++inconclusive;
    switch (c.kind) {
      case Case::kNegative: EXPECT_EQ(cert.definiteness, Definiteness::kCertified); break;
      case Case::kIndefinite: EXPECT_EQ(cert.definiteness, Definiteness::kViolated); break;
      case Case::kBoundary:
        if (std::abs(c.d_max) >= 1e-10) {
          // far outside tau (< 1e-11): decided, and decided right
          EXPECT_EQ(cert.definiteness,
                    c.d_max < 0 ? Definiteness::kCertified : Definiteness::kViolated)
              << c.d_max;
        }
        if (std::abs(static_cast<double>(c.truth)) < 0.5 * cert.tau) {
          EXPECT_EQ(cert.definiteness, Definiteness::kInconclusive) << c.d_max;
        }
        if (cert.definiteness == Definiteness::kInconclusive) ++boundary_inconclusive;
        boundary_outcomes[c.d_max] += to_string(cert.definiteness).substr(0, 4) + " ";
        break;
    }
    tau_min = std::min(tau_min, cert.tau);
    tau_max = std::max(tau_max, cert.tau);
  }
  std::printf("tau in [%.2e, %.2e]\n", tau_min, tau_max);
  for (const auto& [d, outcomes] : boundary_outcomes) std::printf("  d_max %+.0e: %s\n", d, outcomes.c_str());
  EXPECT_GT(certified, 60);
  EXPECT_GT(violated, 60);
  EXPECT_GE(boundary_inconclusive, 20);  // 0, +-1e-15, +-3e-14 at least
  EXPECT_EQ(inconclusive, boundary_inconclusive);
}

TEST(NegativeDefinite, FormationBoundWidensTheInconclusiveBand) {
  std::mt19937_64 rng(7);
  Eigen::VectorXd d = Eigen::VectorXd::LinSpaced(6, -3.0, -1e-3);
  const Eigen::MatrixXd M = with_spectrum(d, rng);
  EXPECT_EQ(certify_negative_definite(M, 0.0).definiteness, Definiteness::kCertified);
  const NegativeDefiniteCertificate wide = certify_negative_definite(M, 1e-2);
  EXPECT_EQ(wide.definiteness, Definiteness::kInconclusive);
  EXPECT_GE(wide.tau, 1e-2);
  EXPECT_FALSE(wide.factorization_completed);
  const Eigen::MatrixXd plus = -M;  // eigenvalues 1e-3 ... 3
  EXPECT_EQ(certify_negative_definite(plus, 1e-2).definiteness, Definiteness::kViolated);
  EXPECT_EQ(certify_negative_definite(plus, 1e-2 * 1e3).definiteness, Definiteness::kInconclusive);
}

TEST(NegativeDefinite, LmiMatricesWithin1e9OfTheBoundaryAtLargeScaleAreInconclusive) {
  // (27) for the paper's gains is homogeneous: scaling K, L and the multipliers by 1e5 scales M by
  // 1e5 and its rounding bound with it (tau of order 1e-7). Shift M so that its largest eigenvalue
  // is +-1e-9, +-1e-10, 0 (the shift by a multiple of I is exact in the eigenvalues up to rounding of
  // the diagonal): all within tau, so inconclusive; never certified when lambda_max >= 0.
  const models::Model model = models::load_model(SPOOFGUARD_SOURCE_DIR "/models/car_like_paper.toml");
  const models::AugmentedSystem sys = models::augment(model);
  Eigen::MatrixXd K = 1e5 * 10.0 * Eigen::MatrixXd::Identity(5, 5);
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(2, 5);
  L(0, 3) = L(1, 4) = 1e5;
  LmiConstants c;
  c.rho = -10, c.beta = 0.01, c.eta = 0.01, c.epsilon1 = 1e5, c.epsilon2 = 1e7, c.nu = 1e3;
  const Eigen::MatrixXd M = assemble_lmi27(sys, K, L, c);
  const double formation = lmi27_formation_error_bound(sys, K, L, c);
  const long double top = lambda_max_long_double(M);
  for (double target : {-1e-9, -1e-10, 0.0, 1e-10, 1e-9}) {
    const Eigen::MatrixXd shifted =
        M + static_cast<double>(static_cast<long double>(target) - top) * Eigen::MatrixXd::Identity(15, 15);
    const long double truth = lambda_max_long_double(shifted);
    const NegativeDefiniteCertificate cert = certify_negative_definite(shifted, formation);
    EXPECT_GT(cert.tau, 1e-9) << "rounding bound at this scale";
    EXPECT_EQ(cert.definiteness, Definiteness::kInconclusive) << target;
    if (truth >= 0) {
      EXPECT_NE(cert.definiteness, Definiteness::kCertified) << target;
    }
  }
  // The unshifted matrix (lambda_max = 1e5 * -1.8188) is certified at the same scale.
  EXPECT_EQ(certify_negative_definite(M, formation).definiteness, Definiteness::kCertified);
}

TEST(NegativeDefinite, DenseAndCholmodAgreeOnRandomMatrices) {
  int compared = 0;
  for (const Case& c : random_cases()) {
    const NegativeDefiniteCertificate dense = certify_negative_definite(c.M, 0.0, CholeskyBackend::kDense);
    const NegativeDefiniteCertificate sparse =
        certify_negative_definite(c.M, 0.0, CholeskyBackend::kCholmod);
    EXPECT_EQ(dense.backend, CholeskyBackend::kDense);
    EXPECT_EQ(sparse.backend, CholeskyBackend::kCholmod);
    EXPECT_EQ(dense.definiteness, sparse.definiteness) << c.d_max;
    EXPECT_EQ(dense.factorization_completed, sparse.factorization_completed);
    EXPECT_EQ(dense.tau, sparse.tau);
    EXPECT_EQ(dense.nonzeros, 0);
    if (sparse.factorization_completed) {
      EXPECT_GT(sparse.nonzeros, 0);
    }
    ++compared;
  }
  EXPECT_EQ(compared, 200);
}

// A sparse matrix with the block structure of (27), 3p x 3p with p = 110 (330 rows > 300):
// K diagonal, P tridiagonal.
Eigen::MatrixXd lmi_like(int p, double shift) {
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(p, p), P = Eigen::MatrixXd::Zero(p, p);
  for (int i = 0; i < p; ++i) {
    K(i, i) = 1.0 + 0.5 * std::sin(i);
    P(i, i) = 0.3;
    if (i + 1 < p) P(i + 1, i) = 0.1 * std::cos(i);
  }
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(p, p);
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(3 * p, 3 * p);
  M.block(0, 0, p, p) = -K - shift * I;
  M.block(0, p, p, p) = P.transpose();
  M.block(0, 2 * p, p, p) = P.transpose();
  M.block(p, 0, p, p) = P;
  M.block(p, p, p, p) = K - 3.0 * I;
  M.block(2 * p, 0, p, p) = P;
  M.block(2 * p, 2 * p, p, p) = -K;
  return M;
}

TEST(NegativeDefinite, AutomaticPicksCholmodAbove300Rows) {
  const Eigen::MatrixXd M = lmi_like(110, 0.5);
  const long double truth = lambda_max_long_double(M);
  ASSERT_LT(truth, -0.05L);
  const NegativeDefiniteCertificate automatic = certify_negative_definite(M, 0.0);
  EXPECT_EQ(automatic.backend, CholeskyBackend::kCholmod);
  EXPECT_EQ(automatic.definiteness, Definiteness::kCertified);
  EXPECT_GT(automatic.nonzeros, 330);
  EXPECT_LT(automatic.nonzeros, 2000);  // sparse: lower triangle of a few bands
  const NegativeDefiniteCertificate dense = certify_negative_definite(M, 0.0, CholeskyBackend::kDense);
  EXPECT_EQ(dense.definiteness, Definiteness::kCertified);
  EXPECT_EQ(dense.lambda_max, automatic.lambda_max);
  // Small matrices go dense.
  EXPECT_EQ(certify_negative_definite(lmi_like(100, 0.5), 0.0).backend, CholeskyBackend::kDense);
  // Indefinite (the first block pushed up): violated on both, with the witness.
  const Eigen::MatrixXd bad = lmi_like(110, -1.5);
  const NegativeDefiniteCertificate bad_sparse = certify_negative_definite(bad, 0.0);
  EXPECT_EQ(bad_sparse.definiteness, Definiteness::kViolated);
  EXPECT_EQ(certify_negative_definite(bad, 0.0, CholeskyBackend::kDense).definiteness,
            Definiteness::kViolated);
  EXPECT_GT(lambda_max_long_double(bad), 0.0L);
}

TEST(CholmodAdapter, AgreesWithDenseLltAndRejectsNotPositiveDefinite) {
  const Eigen::MatrixXd M = lmi_like(110, 0.5);
  const Eigen::MatrixXd pd = -M;  // positive definite
  const Eigen::SparseMatrix<double> pd_sparse = pd.sparseView();
  const detail::CholmodFactorization ok = detail::cholmod_llt(pd_sparse);
  EXPECT_TRUE(ok.completed);
  EXPECT_EQ(ok.status, "ok");
  EXPECT_EQ(ok.minor, -1);
  EXPECT_GT(ok.factor_nonzeros, 0);
  EXPECT_EQ(Eigen::LLT<Eigen::MatrixXd>(pd).info(), Eigen::Success);

  // Not positive definite (one eigenvalue slightly negative): both reject.
  Eigen::MatrixXd npd = -lmi_like(110, -0.7);
  ASSERT_LT(-lambda_max_long_double(-npd), 0.0L);  // smallest eigenvalue of npd < 0
  const detail::CholmodFactorization rejected = detail::cholmod_llt(npd.sparseView());
  EXPECT_FALSE(rejected.completed);
  EXPECT_EQ(rejected.status, "not_positive_definite");
  EXPECT_GE(rejected.minor, 0);
  EXPECT_LT(rejected.minor, 330);
  EXPECT_NE(Eigen::LLT<Eigen::MatrixXd>(npd).info(), Eigen::Success);

  // Semidefinite (singular) and a zero pivot on a small matrix.
  Eigen::MatrixXd singular(2, 2);
  singular << 1, 1, 1, 1;
  EXPECT_FALSE(detail::cholmod_llt(singular.sparseView()).completed);
  Eigen::MatrixXd indefinite(2, 2);
  indefinite << 0, 1, 1, 0;
  EXPECT_FALSE(detail::cholmod_llt(indefinite.sparseView()).completed);
  EXPECT_THROW(detail::cholmod_llt(Eigen::SparseMatrix<double>(2, 3)), common::InternalError);
}

TEST(NegativeDefinite, RejectsNonFiniteAsymmetricAndNonSquareInput) {
  Eigen::MatrixXd M = -Eigen::MatrixXd::Identity(3, 3);
  M(1, 2) = std::nan("");
  try {
    certify_negative_definite(M, 0.0);
    FAIL() << "expected common::NumericalError";
  } catch (const common::NumericalError& e) {
    EXPECT_THAT(e.what(), HasSubstr("M(1, 2) is nan"));
  }
  M(1, 2) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(certify_negative_definite(M, 0.0), common::NumericalError);

  Eigen::MatrixXd A = -Eigen::MatrixXd::Identity(3, 3);
  A(0, 2) = 1e-6;
  try {
    certify_negative_definite(A, 0.0);
    FAIL() << "expected common::NumericalError";
  } catch (const common::NumericalError& e) {
    EXPECT_THAT(e.what(), HasSubstr("not symmetric"));
    EXPECT_THAT(e.what(), HasSubstr("M(2, 0)"));
  }
  // Asymmetry at rounding level is accepted (the symmetric part is certified).
  A(0, 2) = 1e-17;
  EXPECT_EQ(certify_negative_definite(A, 0.0).definiteness, Definiteness::kCertified);

  try {
    certify_negative_definite(Eigen::MatrixXd::Zero(2, 3), 0.0);
    FAIL() << "expected common::NumericalError";
  } catch (const common::NumericalError& e) {
    EXPECT_THAT(e.what(), HasSubstr("M is 2 x 3, expected a non-empty square matrix"));
  }
  EXPECT_THROW(certify_negative_definite(Eigen::MatrixXd(0, 0), 0.0), common::NumericalError);
  try {
    certify_negative_definite(-Eigen::MatrixXd::Identity(2, 2), -1.0);
    FAIL() << "expected common::InternalError";
  } catch (const common::InternalError& e) {
    EXPECT_THAT(e.what(), HasSubstr("formation_error_bound"));
  }
}

TEST(NegativeDefinite, DefinitenessStrings) {
  EXPECT_EQ(to_string(Definiteness::kCertified), "certified");
  EXPECT_EQ(to_string(Definiteness::kViolated), "violated");
  EXPECT_EQ(to_string(Definiteness::kInconclusive), "inconclusive");
}

}  // namespace
}  // namespace spoofguard::verify
