#pragma once
// spoofguard-verify's library entry: every check of Theorem 2 and Assumption 3 on candidate gains
// (docs/verify.md). synth calls the same function on what it writes.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "spoofguard/models/model.hpp"
#include "spoofguard/verify/alpha_check.hpp"
#include "spoofguard/verify/assumption3.hpp"
#include "spoofguard/verify/detectability.hpp"
#include "spoofguard/verify/error_simulation.hpp"
#include "spoofguard/models/gains_record.hpp"
#include "spoofguard/verify/identifiability.hpp"
#include "spoofguard/verify/lmi.hpp"
#include "spoofguard/verify/realizable.hpp"
#include "spoofguard/verify/structure_check.hpp"
#include "spoofguard/verify/verdict.hpp"

namespace spoofguard::verify {

enum class ScalarType { kDouble, kFloat };
std::string to_string(ScalarType scalar);

/// Which theorem a record's verdict rests on (docs/verify.md, "Verdict"):
///   kPaper:      Theorem 2 for the printed (22): (27), Assumption 3, detectability, alpha (32), and
///                the simulation and identifiability checks of the observer that runs;
///   kRealizable: Theorem R for the realizable (22) (docs/math.md 10): structure, Assumption 3,
///                `realizable`, identifiability;
///   kBoth:       every check.
/// Every check runs and is reported whichever is asked for; only the verdict differs.
enum class Certificate { kPaper, kRealizable, kBoth };
std::string to_string(Certificate certificate);  ///< "paper", "realizable", "both"

struct VerifyOptions {
  ScalarType scalar = ScalarType::kDouble;
  std::vector<models::Scenario> scenarios;  ///< loaded; each must run the model verified
  Assumption3SearchOptions assumption3;
  ErrorSimulationOptions error_simulation;
  CholeskyBackend backend = CholeskyBackend::kAutomatic;
  Certificate certificate = Certificate::kPaper;
};

/// The gains as a runtime of the chosen scalar holds them, and the matrices (27) is checked with.
/// The runtime never holds K, L, Q: it holds the correction gain M = K^-1 L^T and the attack gain
/// Phi_a^T Xi, derived in double from the record (as spoofguard-emit does) and, for float, rounded to
/// float once. (27) is a statement about G = Aa - M Ca with Lyapunov matrix K, so it is checked with
/// the symmetric part K_s of K and L_eff = fl(K_s M_held)^T, whose rounding (at most
/// gamma_p |K_s||M_held| entrywise, Higham Lemma 3.5) enters the certificate's bound as L_error, so
/// the certificate is about exactly the G = Aa - M_held Ca that runs.
struct HeldGains {
  Eigen::MatrixXd K;                ///< symmetric part of the record's K (the Lyapunov matrix)
  Eigen::MatrixXd L;                ///< L_eff
  Eigen::MatrixXd L_error;          ///< entrywise bound on |L_eff - (K_s M_held)^T| (m x p)
  Eigen::MatrixXd Q;                ///< symmetric part of the record's Q
  Eigen::MatrixXd correction_gain;  ///< M as held (p x m)
  Eigen::MatrixXd attack_gain;      ///< Phi_a^T Xi as held (q x p)
  Eigen::MatrixXd initial_state_map;  ///< C^+ as held (n x m)

  /// The held correction gain, attack gain and C^+ as models::ObserverMatrices (xi is not held):
  /// what models::make_runtime_gains turns into the runtime's gains.
  models::ObserverMatrices observer_matrices() const;
};
/// Throws common::NumericalError when the observer matrices cannot be derived (singular or
/// ill-conditioned K, Phi_a Phi_a^T + Q) or a held value overflows the scalar.
HeldGains gains_as_held(const models::Model& model, const models::GainsRecord& gains, ScalarType scalar);

/// A check that did not run (an earlier one failed, or it does not apply), with the reason.
struct SkippedCheck {
  std::string reason;
};

struct VerificationReport {
  std::string model_name;
  std::filesystem::path model_file;
  std::string model_sha256;
  std::filesystem::path gains_file;
  std::string gains_sha256;
  ScalarType scalar = ScalarType::kDouble;
  std::vector<std::filesystem::path> scenarios;    ///< the scenario files used by check 6
  std::vector<std::string> state_names;            ///< of z = [x; w], for the directions
  ErrorSimulationOptions error_simulation_options; ///< seed and sizes the simulation check used

  StructureCheck structure;
  std::optional<LmiCheck> lmi;                  ///< absent when skipped (lmi_skipped says why)
  std::optional<SkippedCheck> lmi_skipped;
  /// When check 3 finds a declared constant invalid: (27) again with the tight rho, beta (eta kept)
  /// and every multiplier searched, so the report shows what the gains give with valid constants.
  /// Informative: the verdict already fails on assumption3.
  std::optional<LmiCheck> lmi_with_tight_constants;
  Assumption3Check assumption3;
  std::optional<DetectabilityCheck> detectability;
  std::optional<AlphaCheck> alpha;
  std::optional<SkippedCheck> alpha_skipped;
  std::optional<ErrorSimulationCheck> simulation;
  std::optional<SkippedCheck> simulation_skipped;
  std::optional<IdentifiabilityCheck> identifiability;  ///< check 7 (docs/identifiability.md)
  std::optional<SkippedCheck> identifiability_skipped;
  std::optional<RealizableCheck> realizable;            ///< Theorem R (docs/math.md 10)
  std::optional<SkippedCheck> realizable_skipped;
  Certificate certificate = Certificate::kPaper;        ///< what the verdict asks for

  Verdict verdict = Verdict::kFail;  ///< pass iff no check the certificate asks for failed or was inconclusive
  double wall_time_s = 0;  ///< of verify_gains, check 3 included unless it was given
};

/// Runs checks 1-7 and `realizable`. The constants of (27): rho, beta, eta as declared, or the tight values of the
/// Assumption-3 search for "auto"; epsilon1, epsilon2, nu as declared, else from the gains record,
/// else searched for these gains. Throws common::InputError for scenarios of another model
/// (require_scenario_of), before any check runs.
VerificationReport verify_gains(const models::Model& model, const models::GainsRecord& gains,
                                const VerifyOptions& options = {});

/// The same, with check 3 already run by the caller: `assumption3` must be
/// check_assumption3(model, options.assumption3), which depends on nothing else (synth runs it
/// first for its constants, and verifies each record it writes without searching again). Throws
/// common::InternalError when it was computed from other inputs (Assumption3Check::computed_from
/// against assumption3_inputs(model, options.assumption3)) or its declared constants are not the
/// model's. wall_time_s then leaves out check 3, which ran in the caller's time.
VerificationReport verify_gains(const models::Model& model, const models::GainsRecord& gains,
                                const VerifyOptions& options, const Assumption3Check& assumption3);

/// The semidefinite program of Theorem R (RealizableProblem::sdp) for the gains as held, as SDPA
/// text with a comment naming the model, the route and the variables (spoofguard-verify --export-sdpa).
std::string realizable_sdpa_text(const models::Model& model, const models::GainsRecord& gains, ScalarType scalar);

/// The report as the JSON document of docs/verify.md (2-space indented, numbers to 17 digits).
std::string report_json(const VerificationReport& report);
/// The report as the table spoofguard-verify prints: one line per check (check, verdict, the
/// numbers that decide it), then the details of failures and what they mean.
std::string report_table(const VerificationReport& report);

}  // namespace spoofguard::verify
