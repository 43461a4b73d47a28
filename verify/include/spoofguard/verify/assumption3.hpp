#pragma once
// Assumption 3 of the paper: the one-sided Lipschitz condition (13), the quadratic
// inner-boundedness (14), and the Lipschitz constant c of (30)-(32), searched over the model's
// operating envelope with NLopt (docs/verify.md "Assumption 3", docs/math.md 5).
#include <Eigen/Dense>
#include <optional>
#include <string>

#include "spoofguard/models/model.hpp"
#include "spoofguard/verify/verdict.hpp"

namespace spoofguard::verify {

/// A point of the search: true augmented state z, estimate z^, input u (both use the same u).
struct Assumption3Point {
  Eigen::VectorXd z;      ///< p = n + m
  Eigen::VectorXd z_hat;  ///< p
  Eigen::Vector2d u;      ///< [v, delta]
};

/// The three ratios whose suprema are the tight constants, at one point (z~ = z - z^ != 0,
/// Delta f = f_a(z, u) - f_a(z^, u)):
///   one_sided = z~^T Delta f / |z~|^2                          (13): rho  >= sup
///   inner     = (|Delta f|^2 - eta z~^T Delta f) / |z~|^2      (14): beta >= sup, for this eta
///   lipschitz = |Delta f| / |z~|                               (30): c    >= sup
struct Assumption3Ratios {
  double one_sided = 0, inner = 0, lipschitz = 0;
};
/// Throws common::InternalError for a model whose f is unknown (kind generic; callers check the
/// kind first), for a point of the wrong size, and when z = z^.
Assumption3Ratios assumption3_ratios(const models::Model& model, const Assumption3Point& point,
                                     double eta);

/// The envelope searched: v in [0, v_max], |delta| <= delta_max, any heading, each component of
/// z~ up to max_state_error in magnitude (model [vehicle] and [envelope]).
struct Assumption3Envelope {
  double v_max = 0;
  double delta_max = 0;
  double max_state_error = 0;
};
Assumption3Envelope assumption3_envelope(const models::Model& model);

struct Assumption3SearchOptions {
  unsigned seed = 20261212;
  // Budgets per ratio. The defaults find the car-like suprema to ~1e-9 relative (the gap left by
  // min_error) in ~0.1 s for the three ratios (release build); see docs/verify.md.
  int random_starts = 8;           ///< random multistart local refinements (LN_BOBYQA)
  int global_evaluations = 5000;   ///< budget of the global algorithm (GN_DIRECT_L) per ratio
  int local_evaluations = 1000;    ///< budget of each local refinement (LN_BOBYQA)
  /// Smallest error magnitude searched (max_i |z~_i|, log-scale from max_state_error down to it). The
  /// suprema are approached as z~ -> 0; below ~1e-4 the rounding of Delta f = f(z) - f(z^) in double
  /// precision (relative 1e-16 / |z~|) exceeds the remaining gap to the supremum (~|z~|^2).
  double min_error = 1e-4;
  int witness_starts = 4;          ///< random starts of the worst-violation search (invalid constants)
  /// Budgets >= 0 (local_evaluations >= 1), a finite min_error > 0; otherwise throws
  /// common::InvalidOption naming the field ("Assumption3SearchOptions::min_error").
  void validate() const;
};

/// The supremum found of one ratio, and where.
struct WorstCase {
  double value = 0;
  Assumption3Point witness;
  int evaluations = 0;
};

/// Analytic tight constants, when spoofguard knows them (car_like: docs/math.md D19-D21):
/// rho* = a/2, beta*(eta) = a (a + sqrt(a^2 + eta^2)) / 2, c* = a, with a = dt v_max.
struct AnalyticConstants {
  double rho = 0, beta = 0, lipschitz = 0;
};
std::optional<AnalyticConstants> analytic_constants(const models::Model& model, double eta);

/// The searches of the three suprema (for a known f). eta is the value used in (14).
struct Assumption3Search {
  WorstCase one_sided;  ///< sup z~^T Delta f / |z~|^2 -> rho_tight
  WorstCase inner;      ///< sup (|Delta f|^2 - eta z~^T Delta f)/|z~|^2 -> beta_tight
  WorstCase lipschitz;  ///< sup |Delta f| / |z~| -> c
  double eta = 0;
};
/// Throws common::InternalError for a model whose f is unknown, common::NumericalError for a
/// non-finite eta.
Assumption3Search search_assumption3(const models::Model& model, double eta,
                                     const Assumption3SearchOptions& options = {});

/// Check 3 of spoofguard-verify.
struct Assumption3Check {
  Verdict verdict = Verdict::kNotChecked;  ///< pass: declared constants valid; not_checked: f unknown
  std::string reason;                      ///< one sentence, always filled
  std::optional<double> rho_declared, beta_declared, eta_declared;  ///< nullopt = "auto"
  double eta_used = 0;                     ///< the eta of (14) (declared, or the auto choice)
  std::optional<Assumption3Search> search; ///< absent when f is unknown
  std::optional<AnalyticConstants> analytic;
  double rho_tight = 0;    ///< max(search, analytic): a valid rho; the smallest one up to the search
  double beta_tight = 0;   ///< same for beta at eta_used
  double lipschitz_c = 0;  ///< same for c
  bool rho_valid = true, beta_valid = true;
  /// Points where the declared constant is violated, evaluated: (13) z~^T Delta f - rho |z~|^2 > 0,
  /// (14) |Delta f|^2 - beta |z~|^2 - eta z~^T Delta f > 0, by more than a bound on the rounding of that
  /// evaluation. Empty when the constant is valid, or when it is invalid (below the analytic supremum)
  /// by so little that no point shows it; `reason` then says so.
  std::optional<Assumption3Point> rho_witness, beta_witness;
  double rho_violation = 0, beta_violation = 0;  ///< the positive amount at the witness (0 if none)
  /// assumption3_inputs(model, options) of the call that computed the check (empty when it was not
  /// computed by check_assumption3): verify_gains refuses a check given for other inputs.
  std::string computed_from;
};

/// Everything check_assumption3(model, options) reads, exactly, as text: the model's name, kind, dt,
/// sizes, [vehicle], [envelope], declared [assumption3] constants and the [lmi] epsilons (which
/// choose eta "auto"), and every search option. Equal texts, equal checks.
std::string assumption3_inputs(const models::Model& model, const Assumption3SearchOptions& options);
/// Searches the envelope and compares with the model's declared constants. "auto" constants are
/// valid by construction (they are filled from rho_tight, beta_tight); eta "auto" uses
/// epsilon1/epsilon2 when both are declared (c2 = c3 = 0), otherwise 0 (docs/verify.md).
Assumption3Check check_assumption3(const models::Model& model,
                                   const Assumption3SearchOptions& options = {});

}  // namespace spoofguard::verify
