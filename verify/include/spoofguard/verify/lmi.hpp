#pragma once
// LMI (27) of Theorem 2: assembly, a rounding-proof negative-definiteness certificate, and the
// search of the multipliers epsilon1, epsilon2, nu for fixed gains (docs/verify.md, docs/math.md 6).
#include <Eigen/Dense>
#include <optional>
#include <string>

#include "spoofguard/models/model.hpp"
#include "spoofguard/verify/verdict.hpp"

namespace spoofguard::verify {

/// The constants of (13)-(14) and the S-procedure multipliers of (35).
struct LmiConstants {
  double rho = 0;
  double beta = 0;
  double eta = 0;
  double epsilon1 = 0;
  double epsilon2 = 0;
  double nu = 0;
};

/// c1 = nu + epsilon1 rho + epsilon2 beta, c2 = c3 = (eta epsilon2 - epsilon1) / 2, c4 = -epsilon2 (35).
struct LmiCoefficients {
  double c1 = 0, c2 = 0, c3 = 0, c4 = 0;
};
LmiCoefficients lmi_coefficients(const LmiConstants& constants);

/// M(K, L, ...) of (27), 3p x 3p, with P = K Aa - L^T Ca:
///   [ -K + c1 I   P^T + c2 I   P^T ]
///   [  P + c3 I   K + c4 I     0   ]
///   [  P          0           -K   ]
/// K must be p x p, L m x p (sizes of `system`; the gains record is checked against the model when
/// read); throws common::InternalError otherwise, and
/// common::NumericalError for a non-finite entry or constant. The result is exactly symmetric when K is.
Eigen::MatrixXd assemble_lmi27(const models::AugmentedSystem& system, const Eigen::MatrixXd& K,
                               const Eigen::MatrixXd& L, const LmiConstants& constants);

/// An upper bound on ||M_computed - M_exact||_2 for the matrix assemble_lmi27 returns: the
/// floating-point error of forming K Aa, L^T Ca and the c_i from the given data (docs/verify.md
/// states the bound and its source). The data themselves (K, L, the constants) are taken as exact.
/// `L_error` (m x p, optional): an entrywise bound on |L - L_true| when L was itself computed (e.g.
/// L_eff = (K M)^T in verify_gains); then the bound is on ||M_computed - M(L_true)||_2.
double lmi27_formation_error_bound(const models::AugmentedSystem& system, const Eigen::MatrixXd& K,
                                   const Eigen::MatrixXd& L, const LmiConstants& constants,
                                   const Eigen::MatrixXd& L_error = Eigen::MatrixXd());

enum class CholeskyBackend {
  kAutomatic,  ///< dense up to 300 rows, CHOLMOD above
  kDense,      ///< Eigen::LLT
  kCholmod,    ///< SuiteSparse CHOLMOD on the sparse matrix
};

enum class Definiteness {
  kCertified,     ///< M + tau I < 0 proven by a completed Cholesky factorization of -(M + tau I)
  kViolated,      ///< lambda_max(M) > tau: M is not negative definite (eigenvector given)
  kInconclusive,  ///< |lambda_max(M)| <= tau, or the factorization failed although lambda_max < -tau
};
std::string to_string(Definiteness definiteness);

/// The result of certify_negative_definite.
struct NegativeDefiniteCertificate {
  Definiteness definiteness = Definiteness::kInconclusive;
  double lambda_max = 0;            ///< largest eigenvalue of the computed M (dense symmetric solver)
  Eigen::VectorXd eigenvector;      ///< its unit eigenvector (always filled)
  /// The shift: exactly formation_error_bound + factorization_error_bound + eigenvalue_error_bound.
  /// kCertified: lambda < -tau and Cholesky of -(M + tau I) completed; kViolated: lambda > tau.
  double tau = 0;
  double formation_error_bound = 0; ///< given by the caller (e.g. lmi27_formation_error_bound)
  /// g/(1-g) sum_i max(0, -M_ii) with g = gamma_{N+1} (Higham Thm 10.3, ||Delta||_2 <= g tr(R^T R)),
  /// plus the rounding of forming -(M + tau I) (and of symmetrizing M, if it was not exactly symmetric).
  double factorization_error_bound = 0;
  /// A posteriori: ||M v - lambda v||_2 / ||v||_2 with its own rounding; M has an eigenvalue within
  /// this distance of lambda, so lambda_max(M) >= lambda - eigenvalue_error_bound.
  double eigenvalue_error_bound = 0;
  CholeskyBackend backend = CholeskyBackend::kDense;  ///< the one actually used (never kAutomatic)
  bool factorization_completed = false;  ///< Cholesky of -(M + tau I) succeeded (only tried if lambda < -tau)
  /// Entries (lower triangle with the diagonal) of -(M + tau I) passed to CHOLMOD; 0 when the
  /// dense backend was used or no factorization was attempted.
  long long nonzeros = 0;
};

/// Decides M < 0 for a symmetric M in a way that survives rounding (docs/verify.md, "LMI (27)"):
/// kCertified implies that M_exact is negative definite for every M_exact with
/// ||M_exact - M||_2 <= formation_error_bound; kViolated implies lambda_max(M_exact) > 0.
/// Throws common::NumericalError if M is empty, not square, not symmetric to rounding
/// (|M_ij - M_ji| > 64 N u ||M||_F), or not finite; common::InternalError if formation_error_bound
/// is negative or not finite.
NegativeDefiniteCertificate certify_negative_definite(const Eigen::MatrixXd& M,
                                                      double formation_error_bound,
                                                      CholeskyBackend backend = CholeskyBackend::kAutomatic);

/// Where a constant of the check came from.
enum class ConstantSource { kDeclared, kRecord, kAuto, kSearched };
std::string to_string(ConstantSource source);

struct LmiConstantSources {
  ConstantSource rho = ConstantSource::kDeclared, beta = ConstantSource::kDeclared,
                 eta = ConstantSource::kDeclared, epsilon1 = ConstantSource::kDeclared,
                 epsilon2 = ConstantSource::kDeclared, nu = ConstantSource::kDeclared;
};

/// Which multipliers are free in a multiplier search (the others keep their value in `start`).
struct FreeMultipliers {
  bool epsilon1 = false, epsilon2 = false, nu = false;
  bool any() const { return epsilon1 || epsilon2 || nu; }
};

/// The multipliers that maximize the margin -lambda_max(M) of (27) for fixed K, L, rho, beta, eta
/// (lambda_max is convex in them, so this is a small convex problem; NLopt, derivative-free).
/// Free multipliers stay in [1e-8, 1e8]. A free nu is then raised by half the margin found (nu
/// only costs margin, and alpha_min of (32) divides by it), so the returned lambda_max is about half
/// the best. Returns the constants with the free ones replaced.
struct MultiplierSearch {
  LmiConstants constants;
  double lambda_max = 0;
  int evaluations = 0;
};
MultiplierSearch search_multipliers(const models::AugmentedSystem& system, const Eigen::MatrixXd& K,
                                    const Eigen::MatrixXd& L, const LmiConstants& start,
                                    const FreeMultipliers& free);

/// Check 2 of spoofguard-verify: (27) with the given constants, certified or not. When `free`
/// names multipliers, they are first searched (search_multipliers from `constants`) and their
/// sources become kSearched; the certificate is then for the multipliers found.
struct LmiCheck {
  Verdict verdict = Verdict::kInconclusive;  ///< pass = certified, fail = violated
  LmiConstants constants;
  LmiConstantSources sources;
  LmiCoefficients coefficients;
  NegativeDefiniteCertificate certificate;
  double margin = 0;               ///< -lambda_max(M): positive when (27) holds
  /// lambda_max of (36) with G = Aa - K^-1 L^T Ca, the equivalent form before the Schur step (an
  /// independent second route, not rounding-certified); NaN when K is not positive definite.
  double lambda_max_schur = 0;
  std::optional<MultiplierSearch> multiplier_search;  ///< when some multipliers were searched
};
LmiCheck check_lmi(const models::AugmentedSystem& system, const Eigen::MatrixXd& K,
                   const Eigen::MatrixXd& L, const LmiConstants& constants,
                   const LmiConstantSources& sources, const FreeMultipliers& free = {},
                   CholeskyBackend backend = CholeskyBackend::kAutomatic,
                   const Eigen::MatrixXd& L_error = Eigen::MatrixXd());

}  // namespace spoofguard::verify
