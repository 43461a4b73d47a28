// LMI (27) of Theorem 2: coefficients (35), assembly (27), its formation error bound, the Schur
// form (36) as a second route, and check 2 of spoofguard-verify (docs/verify.md, "LMI (27)";
// docs/math.md 6).
#include "spoofguard/verify/lmi.hpp"
#include "spoofguard/common/number_text.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <vector>
#include <sstream>
#include <string>

#include "spoofguard/common/error.hpp"
#include "rounding_error.hpp"

namespace spoofguard::verify {
namespace {

using common::text::shape;

std::string lmi_text(double x) { return common::text::number(x, 17); }

void require_finite(const char* function, const char* name, const Eigen::MatrixXd& X) {
  for (Eigen::Index j = 0; j < X.cols(); ++j) {
    for (Eigen::Index i = 0; i < X.rows(); ++i) {
      if (!std::isfinite(X(i, j))) {
        throw common::NumericalError(std::string(function) + ": " + name + "(" + std::to_string(i) +
                                     ", " + std::to_string(j) + ") is " + lmi_text(X(i, j)) +
                                     ", expected a finite number");
      }
    }
  }
}

void require_finite(const char* function, const char* name, double x) {
  if (!std::isfinite(x)) {
    throw common::NumericalError(std::string(function) + ": " + name + " is " + lmi_text(x) +
                                 ", expected a finite number");
  }
}

// Sizes and finiteness of everything (27) is formed from.
void validate(const char* function, const models::AugmentedSystem& system, const Eigen::MatrixXd& K,
              const Eigen::MatrixXd& L, const LmiConstants& c) {
  const Eigen::Index p = system.Aa.rows();
  if (system.Aa.cols() != p || p == 0) {
    throw common::InternalError("verify/lmi: " + std::string(function) + ": Aa is " + shape(system.Aa) +
                                ", expected a non-empty square matrix");
  }
  const Eigen::Index m = system.Ca.rows();
  if (system.Ca.cols() != p) {
    throw common::InternalError("verify/lmi: " + std::string(function) + ": Ca is " + shape(system.Ca) +
                                ", expected m x p with p = " + std::to_string(p));
  }
  if (K.rows() != p || K.cols() != p) {
    throw common::InternalError("verify/lmi: " + std::string(function) + ": K is " + shape(K) + ", expected p x p = " +
                                std::to_string(p) + " x " + std::to_string(p));
  }
  if (L.rows() != m || L.cols() != p) {
    throw common::InternalError("verify/lmi: " + std::string(function) + ": L is " + shape(L) + ", expected m x p = " +
                                std::to_string(m) + " x " + std::to_string(p));
  }
  require_finite(function, "Aa", system.Aa);
  require_finite(function, "Ca", system.Ca);
  require_finite(function, "K", K);
  require_finite(function, "L", L);
  require_finite(function, "rho", c.rho);
  require_finite(function, "beta", c.beta);
  require_finite(function, "eta", c.eta);
  require_finite(function, "epsilon1", c.epsilon1);
  require_finite(function, "epsilon2", c.epsilon2);
  require_finite(function, "nu", c.nu);
}

double lambda_max_symmetric(const Eigen::MatrixXd& X) {
  const Eigen::MatrixXd S = 0.5 * (X + X.transpose());
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(S, Eigen::EigenvaluesOnly);
  if (eig.info() != Eigen::Success) return std::numeric_limits<double>::quiet_NaN();
  return eig.eigenvalues()(S.rows() - 1);
}

// lambda_max of (36) with G = Aa - K^-1 L^T Ca; NaN when K is not positive definite (then (36) is
// not defined as the paper writes it, and (27) fails through its -K block anyway).
double lambda_max_36(const models::AugmentedSystem& system, const Eigen::MatrixXd& K,
                     const Eigen::MatrixXd& L, const LmiCoefficients& c) {
  const Eigen::Index p = K.rows();
  const Eigen::MatrixXd K_sym = 0.5 * (K + K.transpose());
  const Eigen::LLT<Eigen::MatrixXd> llt(K_sym);
  if (llt.info() != Eigen::Success) return std::numeric_limits<double>::quiet_NaN();
  const Eigen::MatrixXd gain = llt.solve(L.transpose());  // K^-1 L^T (21)
  const Eigen::MatrixXd G = system.Aa - gain * system.Ca;   // (23)
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(p, p);
  Eigen::MatrixXd W(2 * p, 2 * p);  // (36)
  W.topLeftCorner(p, p) = G.transpose() * K_sym * G - K_sym + c.c1 * I;
  W.topRightCorner(p, p) = G.transpose() * K_sym + c.c2 * I;
  W.bottomLeftCorner(p, p) = K_sym * G + c.c3 * I;
  W.bottomRightCorner(p, p) = K_sym + c.c4 * I;
  return lambda_max_symmetric(W);
}

}  // namespace

LmiCoefficients lmi_coefficients(const LmiConstants& k) {  // (35)
  LmiCoefficients c;
  c.c1 = k.nu + k.epsilon1 * k.rho + k.epsilon2 * k.beta;
  c.c2 = (k.eta * k.epsilon2 - k.epsilon1) / 2;
  c.c3 = c.c2;
  c.c4 = -k.epsilon2;
  return c;
}

Eigen::MatrixXd assemble_lmi27(const models::AugmentedSystem& system, const Eigen::MatrixXd& K,
                               const Eigen::MatrixXd& L, const LmiConstants& constants) {
  validate("assemble_lmi27", system, K, L, constants);
  const Eigen::Index p = K.rows();
  const LmiCoefficients c = lmi_coefficients(constants);
  // P = K Aa - L^T Ca, formed as two products and one subtraction (the formation bound assumes this).
  const Eigen::MatrixXd KA = K * system.Aa;
  const Eigen::MatrixXd LC = L.transpose() * system.Ca;
  const Eigen::MatrixXd P = KA - LC;
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(3 * p, 3 * p);  // (27)
  M.block(0, 0, p, p) = -K;
  M.block(0, 0, p, p).diagonal().array() += c.c1;
  M.block(0, p, p, p) = P.transpose();
  M.block(0, p, p, p).diagonal().array() += c.c2;
  M.block(0, 2 * p, p, p) = P.transpose();
  M.block(p, 0, p, p) = P;
  M.block(p, 0, p, p).diagonal().array() += c.c3;
  M.block(p, p, p, p) = K;
  M.block(p, p, p, p).diagonal().array() += c.c4;
  M.block(2 * p, 0, p, p) = P;
  M.block(2 * p, 2 * p, p, p) = -K;
  return M;
}

double lmi27_formation_error_bound(const models::AugmentedSystem& system, const Eigen::MatrixXd& K,
                                   const Eigen::MatrixXd& L, const LmiConstants& k,
                                   const Eigen::MatrixXd& L_error) {
  validate("lmi27_formation_error_bound", system, K, L, k);
  if (L_error.size() != 0 && (L_error.rows() != L.rows() || L_error.cols() != L.cols())) {
    throw common::InternalError("verify/lmi: lmi27_formation_error_bound: L_error is " + shape(L_error) + ", expected " +
                                shape(L));
  }
  if (!L_error.allFinite()) require_finite("lmi27_formation_error_bound", "L_error", L_error);
  const Eigen::Index p = K.rows();
  const double m = static_cast<double>(system.Ca.rows());
  const double u = kUnitRoundoff;
  const LmiCoefficients c = lmi_coefficients(k);
  // |fl(c_i) - c_i| (Higham Lemma 3.5 on the short sums of products of (35)); c4 = -epsilon2 is exact.
  const double e1 = gamma(3) * (std::abs(k.nu) + std::abs(k.epsilon1 * k.rho) +
                                std::abs(k.epsilon2 * k.beta)) +
                    4 * std::numeric_limits<double>::denorm_min();
  const double e2 = 0.5 * gamma(2) * (std::abs(k.eta * k.epsilon2) + std::abs(k.epsilon1)) +
                    4 * std::numeric_limits<double>::denorm_min();
  // |fl(P) - P| <= gamma_{p+1} |K||Aa| + gamma_{m+1} |L^T||Ca| entrywise (inner products of length
  // p and m, then one subtraction).
  const Eigen::MatrixXd absKA = K.cwiseAbs() * system.Aa.cwiseAbs();
  const Eigen::MatrixXd absLC = L.transpose().cwiseAbs() * system.Ca.cwiseAbs();
  // Below DBL_MIN a rounding is no longer relative: each operation may add an absolute error of
  // up to 2^-1075 (Higham (2.8)); an inner product of length n has 2n operations. certify_negative_definite
  // refuses matrices small enough for these terms to matter; they are added here all the same.
  const double underflow = std::numeric_limits<double>::denorm_min();
  Eigen::MatrixXd BP =
      (gamma(static_cast<double>(p) + 1) * absKA + gamma(m + 1) * absLC).array() +
      (static_cast<double>(p) + m + 1) * underflow;
  // A computed L: |L^T Ca - L_true^T Ca| <= |L - L_true|^T |Ca| (times 1 + u for evaluating it).
  if (L_error.size() != 0) BP += (1.0 + 4.0 * u) * (L_error.transpose().cwiseAbs() * system.Ca.cwiseAbs());
  const Eigen::MatrixXd KA = K * system.Aa;  // formed as in assemble_lmi27, for |P_ii| below
  const Eigen::MatrixXd LC = L.transpose() * system.Ca;
  const Eigen::MatrixXd P = KA - LC;
  // Entrywise bound B of |E| = |fl(M) - M|, block by block; ||E||_2 <= ||B||_2 <= ||B||_F
  // (stableNorm: entries near the underflow threshold must not square to 0).
  std::vector<double> entries;
  entries.reserve(static_cast<std::size_t>(4 * p * p + 2 * p));
  // Blocks (2,1) and (1,2): P + c3 I and its transpose; (3,1) and (1,3): P and its transpose.
  for (Eigen::Index j = 0; j < p; ++j) {
    for (Eigen::Index i = 0; i < p; ++i) {
      double b = BP(i, j);
      const double b_plain = b;
      if (i == j) b += e2 + u * (std::abs(P(i, i)) + BP(i, i) + std::abs(c.c2) + e2);
      entries.insert(entries.end(), {b, b, b_plain, b_plain});
    }
  }
  // Blocks (1,1) = -K + c1 I and (2,2) = K + c4 I: only the diagonal is rounded; (3,3) = -K exact.
  for (Eigen::Index i = 0; i < p; ++i) {
    entries.push_back(e1 + u * (std::abs(K(i, i)) + std::abs(c.c1) + e1));
    entries.push_back(u * (std::abs(K(i, i)) + std::abs(c.c4)));
  }
  const double frobenius =
      Eigen::Map<const Eigen::VectorXd>(entries.data(), static_cast<Eigen::Index>(entries.size())).stableNorm();
  return kBoundSafety * frobenius;
}

std::string to_string(ConstantSource source) {
  switch (source) {
    case ConstantSource::kDeclared: return "declared";
    case ConstantSource::kRecord: return "record";
    case ConstantSource::kAuto: return "auto";
    case ConstantSource::kSearched: return "searched";
  }
  return "declared";
}

LmiCheck check_lmi(const models::AugmentedSystem& system, const Eigen::MatrixXd& K,
                   const Eigen::MatrixXd& L, const LmiConstants& constants,
                   const LmiConstantSources& sources, const FreeMultipliers& free,
                   CholeskyBackend backend, const Eigen::MatrixXd& L_error) {
  validate("check_lmi", system, K, L, constants);
  LmiCheck out;
  out.constants = constants;
  out.sources = sources;
  if (free.any()) {
    MultiplierSearch search = search_multipliers(system, K, L, constants, free);
    out.constants = search.constants;
    if (free.epsilon1) out.sources.epsilon1 = ConstantSource::kSearched;
    if (free.epsilon2) out.sources.epsilon2 = ConstantSource::kSearched;
    if (free.nu) out.sources.nu = ConstantSource::kSearched;
    out.multiplier_search = search;
  }
  out.coefficients = lmi_coefficients(out.constants);
  const Eigen::MatrixXd M = assemble_lmi27(system, K, L, out.constants);
  const double bound = lmi27_formation_error_bound(system, K, L, out.constants, L_error);
  out.certificate = certify_negative_definite(M, bound, backend);
  switch (out.certificate.definiteness) {
    case Definiteness::kCertified: out.verdict = Verdict::kPass; break;
    case Definiteness::kViolated: out.verdict = Verdict::kFail; break;
    case Definiteness::kInconclusive: out.verdict = Verdict::kInconclusive; break;
  }
  out.margin = -out.certificate.lambda_max;
  out.lambda_max_schur = lambda_max_36(system, K, L, out.coefficients);
  return out;
}

}  // namespace spoofguard::verify
