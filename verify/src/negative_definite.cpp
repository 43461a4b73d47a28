// certify_negative_definite: a decision of M < 0 that survives rounding (docs/verify.md, "LMI (27)";
// docs/math.md 6.4). References: N. J. Higham, Accuracy and Stability of Numerical Algorithms,
// 2nd ed., SIAM 2002: Lemma 3.1/3.5 (gamma_k, inner products), Theorem 10.3 (Cholesky backward
// error); Weyl's inequality; the residual bound for symmetric eigenpairs (Parlett, The Symmetric
// Eigenvalue Problem, ch. 4).
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Sparse>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "cholmod_cholesky.hpp"
#include "spoofguard/common/error.hpp"
#include "spoofguard/verify/lmi.hpp"
#include "spoofguard/common/number_text.hpp"
#include "rounding_error.hpp"

namespace spoofguard::verify {
namespace {

constexpr int kDenseLimit = 300;           // kAutomatic: dense up to this many rows

std::string bound_text(double x) { return common::text::number(x, 17); }

bool dense_llt_completes(const Eigen::MatrixXd& A) {
  const Eigen::LLT<Eigen::MatrixXd> llt(A);
  if (llt.info() != Eigen::Success) return false;
  const Eigen::VectorXd d = llt.matrixLLT().diagonal();
  return d.allFinite() && (d.array() > 0.0).all();
}

// M square, non-empty, finite, of normal scale; formation_error_bound finite and >= 0 (it comes
// from our own code, e.g. lmi27_formation_error_bound: anything else is a bug). Returns ||M||_F.
double validate_input(const Eigen::MatrixXd& M, double formation_error_bound) {
  if (M.rows() != M.cols() || M.rows() == 0) {
    throw common::NumericalError("certify_negative_definite: M is " + std::to_string(M.rows()) +
                                 " x " + std::to_string(M.cols()) +
                                 ", expected a non-empty square matrix");
  }
  const Eigen::Index n = M.rows();
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = 0; i < n; ++i) {
      if (!std::isfinite(M(i, j))) {
        throw common::NumericalError("certify_negative_definite: M(" + std::to_string(i) + ", " +
                                     std::to_string(j) + ") is " + bound_text(M(i, j)) +
                                     ", expected a finite number");
      }
    }
  }
  if (!std::isfinite(formation_error_bound) || formation_error_bound < 0) {
    throw common::InternalError("verify/negative_definite: formation_error_bound is " +
                                bound_text(formation_error_bound) + ", expected a finite number >= 0");
  }
  const double frobenius = M.norm();
  if (!std::isfinite(frobenius)) {
    throw common::NumericalError("certify_negative_definite: ||M||_F overflows");
  }
  // Every bound below assumes relative rounding (|delta| <= u), false below DBL_MIN: a product may
  // round to 0. With max |M_ij| >= 2^-900 the absolute underflow errors (at most a few N^2 2^-1074)
  // are below 1e-250 of the relative terms (>= g ||M||); smaller matrices are refused rather than
  // certified. (27) is homogeneous: scaling K, L and the multipliers by a power of 2 fixes it.
  const double largest = M.cwiseAbs().maxCoeff();  // ||M||_F itself may underflow to 0 here
  if (largest > 0 && largest < 0x1.0p-900) {
    throw common::NumericalError("certify_negative_definite: max |M_ij| = " + bound_text(largest) +
                                 " is below 2^-900, where rounding underflows; expected a matrix of "
                                 "normal scale (scale K, L and the multipliers by a power of 2)");
  }
  return frobenius;
}

// The symmetric part S of M (x^T M x = x^T S x) and the rounding of forming it. M must be symmetric
// to rounding: |M(i,j) - M(j,i)| <= 64 N u ||M||_F.
struct SymmetricPart {
  Eigen::MatrixXd S;
  double symmetrization_error = 0;  // forming S rounds each entry by at most u |s_ij|
};
SymmetricPart symmetric_part(const Eigen::MatrixXd& M, double frobenius) {
  const Eigen::Index n = M.rows();
  const double symmetry_tolerance = 64.0 * static_cast<double>(n) * kUnitRoundoff * frobenius;
  double asymmetry = 0;
  Eigen::Index ai = 0, aj = 0;
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = j + 1; i < n; ++i) {
      const double d = std::abs(M(i, j) - M(j, i));
      if (d > asymmetry) {
        asymmetry = d;
        ai = i;
        aj = j;
      }
    }
  }
  if (asymmetry > symmetry_tolerance) {
    throw common::NumericalError(
        "certify_negative_definite: M is not symmetric: |M(" + std::to_string(ai) + ", " +
        std::to_string(aj) + ") - M(" + std::to_string(aj) + ", " + std::to_string(ai) +
        ")| = " + bound_text(asymmetry) + " exceeds the rounding tolerance " +
        bound_text(symmetry_tolerance));
  }
  SymmetricPart out{M, 0.0};
  if (asymmetry > 0) {
    out.S = 0.5 * (M + M.transpose());
    out.symmetrization_error = kUnitRoundoff * out.S.norm();
  }
  return out;
}

// Largest eigenpair of S (dense symmetric solver) and its a posteriori bound: S has an eigenvalue
// within ||S v - lambda v||_2 / ||v||_2 of lambda, so lambda_max(S) >= lambda - that. The residual is
// computed with an error of at most gamma_{N+1} (|S||v| + |lambda||v|) entrywise (Higham Lemma 3.5).
void bound_largest_eigenpair(const Eigen::MatrixXd& S, NegativeDefiniteCertificate& out) {
  const Eigen::Index n = S.rows();
  const double N = static_cast<double>(n);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(S, Eigen::ComputeEigenvectors);
  if (eig.info() != Eigen::Success) {
    throw common::NumericalError("certify_negative_definite: the symmetric eigensolver did not converge");
  }
  const double lambda = eig.eigenvalues()(n - 1);
  const Eigen::VectorXd v = eig.eigenvectors().col(n - 1);
  out.lambda_max = lambda;
  out.eigenvector = v;
  const Eigen::VectorXd residual = S * v - lambda * v;
  const Eigen::VectorXd residual_rounding =
      gamma(N + 1) * (S.cwiseAbs() * v.cwiseAbs() + std::abs(lambda) * v.cwiseAbs());
  const double v_norm = v.norm() * (1.0 - gamma(N + 1));
  out.eigenvalue_error_bound =
      kBoundSafety * (residual.norm() + residual_rounding.norm()) / v_norm;
}

// Factorization bound (Higham Thm 10.3): a completed Cholesky of the computed A = -(S + tau I)
// gives R^T R = A + Delta, |Delta| <= g |R^T||R|, g = gamma_{N+1}; so
// ||Delta||_2 <= g ||R||_F^2 = g trace(R^T R) <= g / (1 - g) trace(A), and
// trace(A) <= sum_i max(0, -s_ii). Forming the diagonal of A (one subtraction) adds at most
// u (|s_ii| + tau) <= 2 u (max|s_ii| + rest of tau). Sets the bound and tau.
void bound_factorization(const SymmetricPart& sym, NegativeDefiniteCertificate& out) {
  const Eigen::MatrixXd& S = sym.S;
  const Eigen::Index n = S.rows();
  const double N = static_cast<double>(n);
  const double g = gamma(N + 1);
  double trace_bound = 0;
  double max_abs_diagonal = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    trace_bound += std::max(0.0, -S(i, i));
    max_abs_diagonal = std::max(max_abs_diagonal, std::abs(S(i, i)));
  }
  // The last term covers underflow inside the factorization (absolute errors of at most 2^-1075 per
  // operation, N^2 operations per entry at most); negligible at the scales admitted above.
  const double cholesky_term = g / (1.0 - g) * trace_bound + 2.0 * N * N * std::numeric_limits<double>::denorm_min();
  const double before_shift =
      out.formation_error_bound + out.eigenvalue_error_bound + cholesky_term + sym.symmetrization_error;
  const double shift_rounding = 2.0 * kUnitRoundoff * (max_abs_diagonal + before_shift);
  out.factorization_error_bound =
      kBoundSafety * (cholesky_term + sym.symmetrization_error + shift_rounding);
  out.tau = out.formation_error_bound + out.factorization_error_bound + out.eigenvalue_error_bound;
}

// Whether the Cholesky factorization of -(S + tau I) completes, on the chosen backend.
bool shifted_cholesky_completes(const Eigen::MatrixXd& S, NegativeDefiniteCertificate& out) {
  const Eigen::Index n = S.rows();
  Eigen::MatrixXd A = -S;
  A.diagonal().array() -= out.tau;
  if (out.backend == CholeskyBackend::kDense) return dense_llt_completes(A);
  std::vector<Eigen::Triplet<double>> entries;
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = j; i < n; ++i) {
      if (A(i, j) != 0.0 || i == j) entries.emplace_back(static_cast<int>(i), static_cast<int>(j), A(i, j));
    }
  }
  Eigen::SparseMatrix<double> sparse(n, n);
  sparse.setFromTriplets(entries.begin(), entries.end());
  sparse.makeCompressed();
  out.nonzeros = static_cast<long long>(sparse.nonZeros());
  return detail::cholmod_llt(sparse).completed;
}

}  // namespace

std::string to_string(Definiteness definiteness) {
  switch (definiteness) {
    case Definiteness::kCertified: return "certified";
    case Definiteness::kViolated: return "violated";
    case Definiteness::kInconclusive: return "inconclusive";
  }
  return "inconclusive";
}

NegativeDefiniteCertificate certify_negative_definite(const Eigen::MatrixXd& M,
                                                      double formation_error_bound,
                                                      CholeskyBackend backend) {
  const double frobenius = validate_input(M, formation_error_bound);
  const SymmetricPart sym = symmetric_part(M, frobenius);
  const Eigen::Index n = M.rows();

  NegativeDefiniteCertificate out;
  out.formation_error_bound = formation_error_bound;
  out.backend = backend == CholeskyBackend::kAutomatic
                    ? (n <= kDenseLimit ? CholeskyBackend::kDense : CholeskyBackend::kCholmod)
                    : backend;
  bound_largest_eigenpair(sym.S, out);
  bound_factorization(sym, out);

  // --- decision
  const double lambda = out.lambda_max;
  if (lambda > out.tau) {
    // lambda_max(M_exact) >= lambda_max(S) - ||E|| >= lambda - eigenvalue bound - formation bound > 0.
    out.definiteness = Definiteness::kViolated;
    return out;
  }
  if (!(lambda < -out.tau)) {
    out.definiteness = Definiteness::kInconclusive;
    return out;
  }
  out.factorization_completed = shifted_cholesky_completes(sym.S, out);
  out.definiteness =
      out.factorization_completed ? Definiteness::kCertified : Definiteness::kInconclusive;
  return out;
}

}  // namespace spoofguard::verify
