#include "spoofguard/verify/verification.hpp"

#include <chrono>
#include <limits>

#include "spoofguard/common/error.hpp"

namespace spoofguard::verify {
namespace {

Eigen::MatrixXd round_to_float(const Eigen::MatrixXd& m) { return m.cast<float>().cast<double>(); }

bool blocks_pass(Verdict v) { return v == Verdict::kPass || v == Verdict::kNotChecked; }

// The constants (27) is checked with, where each came from, which multipliers are free, and the
// names of the constants nothing provides.
struct ResolvedConstants {
  LmiConstants constants;
  LmiConstantSources sources;
  FreeMultipliers free;
  std::string missing;
};

// rho, beta, eta: declared, else "auto" from the Assumption-3 search, else from the record.
// epsilon1, epsilon2, nu: declared, else from the record, else searched (starting at 1).
ResolvedConstants resolve_constants(const models::Model& model, const models::GainsRecord& gains,
                                    const Assumption3Check& a3) {
  ResolvedConstants r;
  const bool f_known = a3.search.has_value();
  const auto constant = [&](const std::optional<double>& declared, const std::optional<double>& recorded,
                            std::optional<double> automatic, double& value, ConstantSource& source,
                            const char* name) {
    if (declared) {
      value = *declared;
      source = ConstantSource::kDeclared;
    } else if (automatic) {
      value = *automatic;
      source = ConstantSource::kAuto;
    } else if (recorded) {
      value = *recorded;
      source = ConstantSource::kRecord;
    } else {
      r.missing += std::string(r.missing.empty() ? "" : ", ") + name;
    }
  };
  constant(model.assumption3.rho, gains.rho, f_known ? std::optional<double>(a3.rho_tight) : std::nullopt,
           r.constants.rho, r.sources.rho, "rho");
  constant(model.assumption3.beta, gains.beta, f_known ? std::optional<double>(a3.beta_tight) : std::nullopt,
           r.constants.beta, r.sources.beta, "beta");
  constant(model.assumption3.eta, gains.eta, f_known ? std::optional<double>(a3.eta_used) : std::nullopt,
           r.constants.eta, r.sources.eta, "eta");
  const auto multiplier = [&](const std::optional<double>& declared, const std::optional<double>& recorded,
                              double& value, ConstantSource& source, bool& is_free) {
    if (declared) {
      value = *declared;
      source = ConstantSource::kDeclared;
    } else if (recorded) {
      value = *recorded;
      source = ConstantSource::kRecord;
    } else {
      value = 1.0;  // start of the search
      source = ConstantSource::kSearched;
      is_free = true;
    }
  };
  multiplier(model.lmi.epsilon1, gains.epsilon1, r.constants.epsilon1, r.sources.epsilon1, r.free.epsilon1);
  multiplier(model.lmi.epsilon2, gains.epsilon2, r.constants.epsilon2, r.sources.epsilon2, r.free.epsilon2);
  multiplier(model.lmi.nu, gains.nu, r.constants.nu, r.sources.nu, r.free.nu);
  return r;
}

// What identifies the report: the files, the scalar, the scenarios (each of this model) and the names.
VerificationReport start_report(const models::Model& model, const models::GainsRecord& gains,
                                const VerifyOptions& options) {
  VerificationReport report;
  report.model_name = model.name;
  report.model_file = model.source;
  report.model_sha256 = model.source_sha256;
  report.gains_file = gains.source;
  report.gains_sha256 = gains.source_sha256;
  report.scalar = options.scalar;
  for (const models::Scenario& scenario : options.scenarios) {
    require_scenario_of(model, scenario);
    report.scenarios.push_back(scenario.source);
  }
  report.state_names = augmented_state_names(model);
  report.error_simulation_options = options.error_simulation;
  report.certificate = options.certificate;
  return report;
}

// 1. Structure of the record's gains; then the matrices the runtime holds (docs/verify.md).
// Returns whether both succeeded.
bool check_structure_and_hold(VerificationReport& report, const models::Model& model,
                              const models::GainsRecord& gains, ScalarType scalar, HeldGains& held) {
  report.structure = check_structure(model, gains.K, gains.L, gains.Q);
  if (report.structure.verdict != Verdict::kPass) return false;
  try {
    held = gains_as_held(model, gains, scalar);
  } catch (const common::NumericalError& e) {
    report.structure.problems.push_back(std::string("the observer matrices cannot be formed: ") + e.what());
    report.structure.verdict = Verdict::kFail;
    return false;
  }
  return true;
}

// 2. LMI (27); and, when check 3 found a declared constant invalid, (27) again with the tight ones.
void check_lmi_blocks(VerificationReport& report, const models::AugmentedSystem& system, const HeldGains& held,
                      const ResolvedConstants& resolved, bool structure_ok, CholeskyBackend backend) {
  const Assumption3Check& a3 = report.assumption3;
  if (!structure_ok) {
    report.lmi_skipped = SkippedCheck{"not checked: the structure check failed"};
  } else if (!resolved.missing.empty()) {
    report.lmi_skipped = SkippedCheck{"not checked: " + resolved.missing +
                                      " \"auto\" but f is unknown for this model kind and the gains "
                                      "record does not carry them"};
  } else {
    report.lmi = check_lmi(system, held.K, held.L, resolved.constants, resolved.sources, resolved.free, backend,
                           held.L_error);
  }
  if (structure_ok && a3.search.has_value() && a3.verdict == Verdict::kFail) {
    LmiConstants tight = resolved.constants;
    LmiConstantSources tight_sources = resolved.sources;
    tight.rho = a3.rho_tight;
    tight.beta = a3.beta_tight;
    tight.eta = a3.eta_used;
    tight_sources.rho = tight_sources.beta = tight_sources.eta = ConstantSource::kAuto;
    report.lmi_with_tight_constants = check_lmi(system, held.K, held.L, tight, tight_sources,
                                                FreeMultipliers{true, true, true}, backend, held.L_error);
  }
}

// 5.-7. alpha (32), the error dynamics by simulation (on runtime::Observer), identifiability.
void check_gain_blocks(VerificationReport& report, const models::Model& model, const models::GainsRecord& gains,
                       const models::AugmentedSystem& system, const HeldGains& held,
                       const ResolvedConstants& resolved, bool structure_ok, const VerifyOptions& options) {
  const Assumption3Check& a3 = report.assumption3;
  const SkippedCheck structure_failed{"not checked: the structure check failed"};
  // 5. alpha (32).
  if (!structure_ok) {
    report.alpha_skipped = structure_failed;
  } else if (!a3.search.has_value()) {
    report.alpha_skipped = SkippedCheck{"not checked: the Lipschitz constant c of (30) is unknown for this f"};
  } else {
    const double nu = report.lmi ? report.lmi->constants.nu : resolved.constants.nu;
    report.alpha = check_alpha(system, held.K, held.Q, held.correction_gain, held.attack_gain, nu, a3.lipschitz_c);
  }
  // 6. Error dynamics by simulation: the record drives the scenarios' closed loops; the held
  // matrices are the observer under test.
  if (!structure_ok) {
    report.simulation_skipped = structure_failed;
  } else {
    report.simulation = check_error_simulation(model, gains, held.observer_matrices(), options.scenarios,
                                               options.error_simulation);
  }
  // 7. Attack identifiability of the realizable observer, with the gains as the runtime holds them.
  if (!structure_ok) {
    report.identifiability_skipped = structure_failed;
  } else {
    report.identifiability = check_identifiability(model, held.correction_gain, held.attack_gain);
  }
  // Theorem R for the realizable (22), with the gains as held and the constants (27) uses.
  if (!structure_ok) {
    report.realizable_skipped = structure_failed;
  } else if (!resolved.missing.empty()) {
    report.realizable_skipped = SkippedCheck{"not checked: " + resolved.missing + " unknown for this model kind"};
  } else {
    report.realizable = check_realizable(model, held.correction_gain, held.attack_gain, resolved.constants);
  }
}

// Theorem 2's checks (the printed (22)) and the simulation evidence on the observer that runs.
bool paper_checks_pass(const VerificationReport& report) {
  bool pass = report.detectability->verdict == Verdict::kPass;
  pass = pass && report.lmi && report.lmi->verdict == Verdict::kPass;
  pass = pass && (!report.alpha || report.alpha->verdict == Verdict::kPass);
  return pass && (!report.simulation || blocks_pass(report.simulation->verdict));
}

Verdict overall_verdict(const VerificationReport& report, bool structure_ok) {
  bool pass = structure_ok && blocks_pass(report.assumption3.verdict);
  pass = pass && (!report.identifiability || blocks_pass(report.identifiability->verdict));
  if (report.certificate != Certificate::kRealizable) pass = pass && paper_checks_pass(report);
  if (report.certificate != Certificate::kPaper) {
    pass = pass && report.realizable && report.realizable->verdict == Verdict::kPass;
  }
  return pass ? Verdict::kPass : Verdict::kFail;
}

}  // namespace

std::string to_string(ScalarType scalar) { return scalar == ScalarType::kFloat ? "float" : "double"; }

std::string to_string(Certificate certificate) {
  switch (certificate) {
    case Certificate::kPaper: return "paper";
    case Certificate::kRealizable: return "realizable";
    case Certificate::kBoth: return "both";
  }
  return "paper";
}

models::ObserverMatrices HeldGains::observer_matrices() const {
  models::ObserverMatrices m;
  m.correction_gain = correction_gain;
  m.attack_gain = attack_gain;
  m.initial_state_map = initial_state_map;
  return m;  // xi: not held by the runtime
}

HeldGains gains_as_held(const models::Model& model, const models::GainsRecord& gains, ScalarType scalar) {
  HeldGains held;
  held.K = 0.5 * (gains.K + gains.K.transpose());
  held.Q = 0.5 * (gains.Q + gains.Q.transpose());
  const models::ObserverMatrices om = models::derive_observer_matrices(model, gains.K, gains.L, gains.Q);
  held.correction_gain = om.correction_gain;
  held.attack_gain = om.attack_gain;
  held.initial_state_map = om.initial_state_map;
  if (scalar == ScalarType::kFloat) {
    const double float_max = static_cast<double>(std::numeric_limits<float>::max());
    if (held.correction_gain.cwiseAbs().maxCoeff() > float_max || held.attack_gain.cwiseAbs().maxCoeff() > float_max ||
        held.initial_state_map.cwiseAbs().maxCoeff() > float_max) {
      throw common::NumericalError("the correction or attack gain overflows float");
    }
    held.correction_gain = round_to_float(held.correction_gain);
    held.attack_gain = round_to_float(held.attack_gain);
    held.initial_state_map = round_to_float(held.initial_state_map);
  }
  held.L = (held.K * held.correction_gain).transpose();
  const double p = static_cast<double>(held.K.rows());
  const double gamma_p = p * 0x1.0p-53 / (1.0 - p * 0x1.0p-53);
  held.L_error = gamma_p * (held.K.cwiseAbs() * held.correction_gain.cwiseAbs()).transpose();
  held.L_error.array() += p * std::numeric_limits<double>::denorm_min();  // underflow, see lmi.cpp
  return held;
}

std::string realizable_sdpa_text(const models::Model& model, const models::GainsRecord& gains, ScalarType scalar) {
  const HeldGains held = gains_as_held(model, gains, scalar);
  Assumption3SearchOptions search;
  const ResolvedConstants resolved = resolve_constants(model, gains, check_assumption3(model, search));
  const RealizableProblem problem = realizable_problem(model, held.correction_gain, held.attack_gain, resolved.constants);
  // A pattern the program does not treat would be exported as if every channel were sampled every
  // step: a program that certifies nothing the model declares.
  if (!problem.sampling_trouble.empty()) {
    throw common::InputError("model '" + model.name + "'", "sensors.sample_period",
                             "expected a sampling pattern that Theorem R's program treats, for the SDPA export: " +
                                 problem.sampling_trouble);
  }
  const int d = problem.quotient_dimension();
  const std::string comment =
      "spoofguard Theorem R (docs/math.md 10) for model " + model.name + ", route " + to_string(problem.route) +
      "\nmaximize t: per LMI block -(decrease condition) - t I >= 0, P >= 0, I - P >= 0" +
      (problem.route == RealizableRoute::kSProcedure ? ", 0 <= epsilon_j <= 1000" : "") +
      (problem.mode_count > 1 ? "\nsampling pattern: " + problem.sampling_description + "; " +
                                    std::to_string(problem.mode_count) +
                                    " modes, one P_g each, blocks -(J^T P_to J - P_from) - t I (docs/math.md 10.9)"
                              : std::string()) +
      "\ny: P's upper triangle row by row (y_1 .. y_" + std::to_string(d * (d + 1) / 2) + ")" +
      (problem.mode_count > 1 ? ", then P_1's, ... in the same order" : "") +
      (problem.route == RealizableRoute::kSProcedure ? ", epsilon1, epsilon2" : "") + ", t last (y_" +
      std::to_string(problem.variable_count()) + "); t > 0 iff Theorem R holds at a rate below 1";
  return sdpa_text(problem.sdp(), comment);
}

namespace {

// Checks 1-7 and `realizable` with check 3 given; the wall time counts from `start`.
VerificationReport verify_with(const models::Model& model, const models::GainsRecord& gains, const VerifyOptions& options,
                               const Assumption3Check& assumption3, std::chrono::steady_clock::time_point start) {
  // The check must be check_assumption3(model, options.assumption3): the same inputs (model data,
  // [lmi] epsilons, search options) and the declared constants it reports not edited since.
  if (assumption3.computed_from != assumption3_inputs(model, options.assumption3) ||
      assumption3.rho_declared != model.assumption3.rho || assumption3.beta_declared != model.assumption3.beta ||
      assumption3.eta_declared != model.assumption3.eta ||
      assumption3.search.has_value() != (model.kind != models::ModelKind::kGeneric)) {
    throw common::InternalError("verify/verification: the Assumption-3 check passed in was not computed from model '" +
                                model.name + "' and these search options");
  }
  VerificationReport report = start_report(model, gains, options);
  const models::AugmentedSystem system = models::augment(model);

  HeldGains held;
  const bool structure_ok = check_structure_and_hold(report, model, gains, options.scalar, held);  // 1.
  report.assumption3 = assumption3;  // 3.
  const ResolvedConstants resolved = resolve_constants(model, gains, report.assumption3);
  check_lmi_blocks(report, system, held, resolved, structure_ok, options.backend);  // 2.
  const double c1 = report.lmi ? report.lmi->coefficients.c1 : lmi_coefficients(resolved.constants).c1;
  report.detectability = check_detectability(model, system, c1);  // 4. (needs only the model)
  check_gain_blocks(report, model, gains, system, held, resolved, structure_ok, options);  // 5.-7.

  report.verdict = overall_verdict(report, structure_ok);
  report.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace

VerificationReport verify_gains(const models::Model& model, const models::GainsRecord& gains,
                                const VerifyOptions& options) {
  const auto start = std::chrono::steady_clock::now();  // check 3 included
  // 3. Assumption 3 first: "auto" constants of (27) come from it; the scenarios are checked before.
  for (const models::Scenario& scenario : options.scenarios) require_scenario_of(model, scenario);
  return verify_with(model, gains, options, check_assumption3(model, options.assumption3), start);
}

VerificationReport verify_gains(const models::Model& model, const models::GainsRecord& gains,
                                const VerifyOptions& options, const Assumption3Check& assumption3) {
  const auto start = std::chrono::steady_clock::now();  // check 3 ran before, in the caller's time
  for (const models::Scenario& scenario : options.scenarios) require_scenario_of(model, scenario);
  return verify_with(model, gains, options, assumption3, start);
}

}  // namespace spoofguard::verify
