#pragma once
// spoofguard-synth's library entry (docs/synth.md): from a model, the constants of Assumption 3,
// the margin problem of LMI (27) solved for K, L and the free multipliers, Q searched, the header
// and the record rendered, and verify's checks run on exactly the record that would be written.
#include <filesystem>
#include <iosfwd>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "spoofguard/models/model.hpp"
#include "spoofguard/codegen/emitter.hpp"
#include "spoofguard/synth/leak_objective.hpp"
#include "spoofguard/synth/margin_problem.hpp"
#include "spoofguard/synth/margin_solver.hpp"
#include "spoofguard/synth/q_search.hpp"
#include "spoofguard/verify/verification.hpp"

namespace spoofguard::synth {

/// The options a report's summary and explanation name, as the SynthesisOptions fields they are
/// (SynthesisReport::options); a tool renders each as its flag (synthesis_report_table).
inline constexpr const char* kSolver = "SynthesisOptions::solver";
inline constexpr const char* kTrustDeclaredConstants = "SynthesisOptions::trust_declared_constants";
inline constexpr const char* kExportSdpa = "SynthesisOptions::export_sdpa";
inline constexpr const char* kAcceptDeadReckoning = "SynthesisOptions::accept_dead_reckoning";
inline constexpr const char* kCertificate = "SynthesisOptions::certificate";

/// What synth tries when it refuses (docs/synth.md, "Advice"): the design quantities a user can
/// change, each trial a whole synthesis of the changed model, in a fixed order of preference, until
/// one certifies or the budget ends.
struct AdviceOptions {
  static constexpr int kMaxTrials = 12;
  bool search = true;                  ///< search on a refusal (no gains pass, or (27) infeasible)
  bool sample_time_may_change = true;  ///< dt is the user's to choose (not fixed by the hardware)
  int max_trials = 8;                  ///< in [1, kMaxTrials]
  /// no trial starts after this much time since the search began (a trial is not interrupted)
  double max_seconds = 120;
};

struct SynthesisOptions {
  static constexpr int kMaxSweepMargins = 200;
  static constexpr int kMaxLeakEvaluations = 1000000;

  Solver solver = Solver::kIpopt;
  verify::ScalarType scalar = verify::ScalarType::kDouble;
  /// Declared Assumption-3 constants that verify finds invalid are used anyway, and the output is
  /// marked NOT CERTIFIED (instead of exit 1 with the witness).
  bool trust_declared_constants = false;
  SolverOptions solver_options;
  verify::VerifyOptions verify;  ///< scalar is overwritten by `scalar`
  /// Fill SynthesisReport::sdpa with the margin problem in SDPA format.
  bool export_sdpa = false;
  /// Also minimize the leak at N margins from t*/N to t* (t* the largest; under "realizable" the
  /// Theorem R margin 1 - quotient spectral radius) and fill SynthesisReport::tradeoff: 0 (no sweep)
  /// or N in [2, kMaxSweepMargins]; with a model's [synthesis] dead_reckoning only under
  /// "realizable" (elsewhere the gains are fixed: no margin to sweep).
  int sweep_margins = 0;
  /// [synthesis] dead_reckoning: write the dead-reckoning gains although (27) cannot hold for them,
  /// marked NOT CERTIFIED (explicit consent, like trust_declared_constants).
  bool accept_dead_reckoning = false;
  /// Budget of each leak minimization (objective "leak", each sweep point): COBYLA evaluations,
  /// in [1, kMaxLeakEvaluations].
  int leak_evaluations = 6000;
  /// --certificate: overrides the model's [synthesis] certificate (docs/synth.md, "Certificates").
  std::optional<models::SynthesisCertificate> certificate;
  AdviceOptions advice;
  /// The certificate in force for `model`: `certificate` if set, else the model's. (Out of line:
  /// inlined into a caller's fresh SynthesisOptions, GCC 12 at -O1 warns falsely that the empty
  /// optional's payload may be read uninitialized.)
  models::SynthesisCertificate certificate_for(const models::Model& model) const;

  /// Throws common::InvalidOption naming the field ("SynthesisOptions::sweep_margins",
  /// "SolverOptions::relative_gap" for solver_options, ...) for a value synthesize() cannot use.
  void validate() const;
  /// validate(), then the rules that combine the options with the model they will run on
  /// (under "paper" and "both", sweep_margins and objective "leak" need a model without [synthesis]
  /// dead_reckoning). synthesize() calls it before any work.
  void validate(const models::Model& model) const;
};

/// One design: the margin its search held it to, the margin certified for it, and the leak of a unit
/// step attack per channel into the state estimate (docs/identifiability.md). Whose margin is
/// `theorem`'s: "2", LMI (27) (certificates "paper" and "both"), or "R", Theorem R (certificate
/// "realizable"; docs/math.md 10.8).
struct DesignPoint {
  /// "2": the margin problem's t (free nu at 0; the written nu takes half of it). "R": 1 - the
  /// largest spectral radius of the quotient vertex matrices (an upper bound of 1 - rate).
  double margin = 0;
  /// "2": -lambda_max(M) of (27) with the constants the record carries (nu = t/2 when free), as
  /// verify::check_lmi (and so spoofguard-verify on the record) reports it. "R": 1 - rate of check
  /// realizable (0 when it does not pass). NaN when not checked.
  double certified_margin = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> leak;
  double max_leak = 0;
  bool certified = false;  ///< "2": (27) certified by verify::check_lmi; "R": check realizable passed
  std::string theorem = "2";
};

/// A model file key and the value a change gives it, as TOML text ("sensors.A_f",
/// "[[20, 0, 0], [0, 20, 0], [0, 0, 20]]").
struct ModelSetting {
  std::string key;  ///< "table.key": model.dt, sensors.A_f, sensors.Phi, synthesis.certificate
  std::string value;
};

/// One change advice tried: the model file keys it sets and to what, and what synth said of the
/// changed model.
struct AdviceTrial {
  std::string change;  ///< in words, e.g. "A_f x 2: [sensors] A_f = [[20, 0, 0], ...]"
  std::vector<ModelSetting> settings;
  /// the SynthesisOptions field that overrides the key in this run (the certificate asked for
  /// explicitly): it must change too; empty otherwise
  std::string option;
  std::string result;   ///< to_string(outcome) of the synthesis of the changed model, or "not applicable"
  std::string summary;  ///< its summary
  bool certifies = false;
  double seconds = 0;
};

/// SynthesisReport::advice: the trials in the order run (a fixed order of preference), the first
/// that certifies, or why none can.
struct DesignAdvice {
  std::vector<AdviceTrial> trials;
  /// index into trials of the first that certifies in the order of preference (not a measured
  /// distance; the name is the JSON's `advice_nearest`), -1 when none
  int nearest = -1;
  std::string conclusion;  ///< one sentence: the change to make, or why none helps
  double seconds = 0;
};

enum class SynthesisOutcome {
  kCertified,          ///< every verify check passed on the record: written, exit 0
  kNotCertified,       ///< trusted constants or accepted dead reckoning: written, marked NOT CERTIFIED, exit 0
  kInvalidConstants,   ///< a declared constant of Assumption 3 is invalid (witness): exit 1
  kInfeasible,         ///< no certified margin within the normalization: exit 1
  kQTargetMissed,      ///< no diagonal Q reaches the attack contraction target: exit 1
  kCheckFailed,        ///< a verify check failed on the record: exit 1
  kSolverFailed,       ///< the solver stopped without converging and nothing decides feasibility: exit 2
};
std::string to_string(SynthesisOutcome outcome);
/// True for the outcomes that write the header and the record.
bool writes_output(SynthesisOutcome outcome);

struct SynthesisReport {
  std::string model_name;
  std::filesystem::path model_file;
  std::string model_sha256;
  Solver solver = Solver::kIpopt;
  verify::ScalarType scalar = verify::ScalarType::kDouble;
  bool trust_declared_constants = false;

  verify::Assumption3Check assumption3;
  verify::LmiConstants constants;          ///< rho, beta, eta in use; multipliers as found
  verify::LmiConstantSources sources;      ///< declared / auto / searched
  verify::FreeMultipliers free;
  Normalization normalization;
  Eigen::Index variables = 0;              ///< decision variables of the margin problem (t excluded)

  std::optional<MarginSolution> solution;  ///< absent when the constants stopped the run
  /// The margin problem's t at the solution (nu at 0 when free), then the margin (27) keeps after a
  /// free nu takes half of it.
  double solver_margin = 0;
  /// (27) at the found K, L with `constants` (nu included), certified by verify (double).
  std::optional<verify::LmiCheck> certificate;
  std::optional<verify::DetectabilityCheck> detectability;
  std::optional<QSearch> q_search;         ///< absent when the model fixes Q
  bool q_fixed = false;
  Eigen::MatrixXd K, L, Q;                 ///< the gains (filled once the LMI is solved)

  models::SynthesisObjective objective = models::SynthesisObjective::kMargin;
  /// Both numbers whatever the objective: the margin-optimal design, and (objective "leak") the
  /// leak-optimal one at min_margin ([synthesis] min_margin, else half the margin-optimal design's
  /// certified margin). min_margin is a certified margin of the written record, as spoofguard-verify
  /// reports it: under "paper" and "both" (27)'s (nu = t/2 when free), not the margin problem's t
  /// (nu = 0); under "realizable" Theorem R's, 1 - rate of check realizable (docs/math.md 10.8), not
  /// the search's 1 - quotient spectral radius. Under "realizable" margin_optimal is the largest
  /// margin found over every entry of M (absent for objective "margin" without a sweep).
  std::optional<DesignPoint> margin_optimal;
  std::optional<DesignPoint> leak_optimal;
  double min_margin = 0;
  std::optional<LeakSolution> leak_search;
  /// [synthesis] dead_reckoning: the paper-structure gains (K = k_max I, K^-1 L^T = [0; 0.2 (I - A_ft)]):
  /// their (27) margin (negative: infeasible for every gain of this structure) and leak (0).
  std::optional<DesignPoint> dead_reckoning;
  /// SynthesisOptions::sweep_margins: the leak-optimal design at each margin (increasing margin;
  /// the last is margin_optimal).
  std::vector<DesignPoint> tradeoff;

  /// verify_gains on the record text exactly as written (absent when the run stopped earlier).
  std::optional<verify::VerificationReport> verification;
  /// Which theorems the written gains must satisfy, and (certificate "realizable" or "both") the
  /// Theorem R check of the record.
  models::SynthesisCertificate required_certificate = models::SynthesisCertificate::kBoth;
  std::optional<verify::RealizableCheck> realizable;
  std::optional<codegen::EmittedGains> emitted;     ///< rendered, written by the tool iff writes_output()
  /// The margin problem in SDPA sparse format (SynthesisOptions::export_sdpa), with the declared
  /// constants even when they are invalid, so an SDP solver can cross-check any run.
  std::optional<std::string> sdpa;

  SynthesisOutcome outcome = SynthesisOutcome::kInfeasible;
  std::string summary;                     ///< one line: what happened
  std::string explanation;                 ///< why, and what it means (may span lines)
  /// The SynthesisOptions fields (kTrustDeclaredConstants, ...) that summary and explanation name,
  /// in the library's terms: the option that decided the outcome or would change it. A tool shows
  /// them as its flags (synthesis_report_table's `option_names`).
  std::vector<std::string> options;
  /// The refusal is the leak objective's (min_margin cannot be kept), not that no gains pass: the
  /// design is certifiable, so there is nothing to advise.
  bool objective_refused = false;
  /// On a refusal with SynthesisOptions::advice.search: what to change (docs/synth.md, "Advice").
  std::optional<DesignAdvice> advice;
  double wall_time_s = 0;
};

/// Runs the whole synthesis. Throws common::InvalidOption for options options.validate(model)
/// rejects (before any work), common::InputError for a model synth cannot work on (no outputs, no
/// attack channel, a generic model with "auto" constants) and common::NumericalError for numerical
/// trouble outside the solvers (e.g. a singular matrix while deriving the gains).
SynthesisReport synthesize(const models::Model& model, const SynthesisOptions& options = {});

/// The margin problem synthesize() solves (for the SDPA export): same constants, freedom, normalization.
/// `assumption3` is the check synthesize() ran (its tight values fill the "auto" constants).
MarginProblem margin_problem_for(const models::Model& model, const verify::Assumption3Check& assumption3);

/// SynthesisOptions::sweep_margins: the trade-off as CSV (header
/// certified_margin,certified,max_leak,leak_theta1..,margin_t,theorem; one row per point of
/// SynthesisReport::tradeoff; theorem "2" or "R" says whose margin) and a gnuplot script that draws
/// `csv` into `png` (certified margin against the largest leak).
std::string tradeoff_csv(const SynthesisReport& report);
std::string tradeoff_gnuplot_script(const SynthesisReport& report, const std::filesystem::path& csv,
                                    const std::filesystem::path& png);

/// The report as JSON (docs/synth.md lists every field) and as the table the tool prints. In the
/// table, each of report.options that `option_names` maps (a tool's field -> flag table) appears
/// under that name in the summary and the explanation; the JSON keeps the fields.
std::string synthesis_report_json(const SynthesisReport& report);
std::string synthesis_report_table(const SynthesisReport& report,
                                   const std::map<std::string, std::string>& option_names = {});

}  // namespace spoofguard::synth
