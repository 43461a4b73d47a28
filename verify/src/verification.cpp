#include "spoofguard/verify/verification.hpp"

#include <chrono>
#include <limits>

#include "spoofguard/common/error.hpp"

namespace spoofguard::verify {
namespace {

Eigen::MatrixXd round_to_float(const Eigen::MatrixXd& m) { return m.cast<float>().cast<double>(); }

bool blocks_pass(Verdict v) { return v == Verdict::kPass || v == Verdict::kNotChecked; }

}  // namespace

std::string to_string(ScalarType scalar) { return scalar == ScalarType::kFloat ? "float" : "double"; }

HeldGains gains_as_held(const models::Model& model, const models::GainsRecord& gains, ScalarType scalar) {
  HeldGains held;
  held.K = 0.5 * (gains.K + gains.K.transpose());
  held.Q = 0.5 * (gains.Q + gains.Q.transpose());
  const models::ObserverMatrices om = models::derive_observer_matrices(model, gains.K, gains.L, gains.Q);
  held.correction_gain = om.correction_gain;
  held.attack_gain = om.attack_gain;
  if (scalar == ScalarType::kFloat) {
    const double float_max = static_cast<double>(std::numeric_limits<float>::max());
    if (held.correction_gain.cwiseAbs().maxCoeff() > float_max || held.attack_gain.cwiseAbs().maxCoeff() > float_max) {
      throw common::NumericalError("the correction or attack gain overflows float");
    }
    held.correction_gain = round_to_float(held.correction_gain);
    held.attack_gain = round_to_float(held.attack_gain);
  }
  held.L = (held.K * held.correction_gain).transpose();
  const double p = static_cast<double>(held.K.rows());
  const double gamma_p = p * 0x1.0p-53 / (1.0 - p * 0x1.0p-53);
  held.L_error = gamma_p * (held.K.cwiseAbs() * held.correction_gain.cwiseAbs()).transpose();
  held.L_error.array() += p * std::numeric_limits<double>::denorm_min();  // underflow, see lmi.cpp
  return held;
}

VerificationReport verify_gains(const models::Model& model, const models::GainsRecord& gains,
                                const VerifyOptions& options) {
  const auto start = std::chrono::steady_clock::now();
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

  const models::AugmentedSystem system = models::augment(model);

  // 1. Structure of the record's gains; then the matrices the runtime holds (docs/verify.md).
  report.structure = check_structure(model, gains.K, gains.L, gains.Q);
  bool structure_ok = report.structure.verdict == Verdict::kPass;
  HeldGains held;
  if (structure_ok) {
    try {
      held = gains_as_held(model, gains, options.scalar);
    } catch (const common::NumericalError& e) {
      report.structure.problems.push_back(std::string("the observer matrices cannot be formed: ") + e.what());
      report.structure.verdict = Verdict::kFail;
      structure_ok = false;
    }
  }

  // 3. Assumption 3 first: "auto" constants of (27) come from it.
  report.assumption3 = check_assumption3(model, options.assumption3);
  const Assumption3Check& a3 = report.assumption3;
  const bool f_known = a3.search.has_value();

  LmiConstants constants;
  LmiConstantSources sources;
  FreeMultipliers free;
  std::string missing;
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
      missing += std::string(missing.empty() ? "" : ", ") + name;
    }
  };
  constant(model.assumption3.rho, gains.rho, f_known ? std::optional<double>(a3.rho_tight) : std::nullopt,
           constants.rho, sources.rho, "rho");
  constant(model.assumption3.beta, gains.beta, f_known ? std::optional<double>(a3.beta_tight) : std::nullopt,
           constants.beta, sources.beta, "beta");
  constant(model.assumption3.eta, gains.eta, f_known ? std::optional<double>(a3.eta_used) : std::nullopt,
           constants.eta, sources.eta, "eta");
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
  multiplier(model.lmi.epsilon1, gains.epsilon1, constants.epsilon1, sources.epsilon1, free.epsilon1);
  multiplier(model.lmi.epsilon2, gains.epsilon2, constants.epsilon2, sources.epsilon2, free.epsilon2);
  multiplier(model.lmi.nu, gains.nu, constants.nu, sources.nu, free.nu);

  // 2. LMI (27).
  if (!structure_ok) {
    report.lmi_skipped = SkippedCheck{"not checked: the structure check failed"};
  } else if (!missing.empty()) {
    report.lmi_skipped = SkippedCheck{"not checked: " + missing +
                                      " \"auto\" but f is unknown for this model kind and the gains "
                                      "record does not carry them"};
  } else {
    report.lmi = check_lmi(system, held.K, held.L, constants, sources, free, options.backend, held.L_error);
  }
  if (structure_ok && f_known && a3.verdict == Verdict::kFail) {
    LmiConstants tight = constants;
    LmiConstantSources tight_sources = sources;
    tight.rho = a3.rho_tight;
    tight.beta = a3.beta_tight;
    tight.eta = a3.eta_used;
    tight_sources.rho = tight_sources.beta = tight_sources.eta = ConstantSource::kAuto;
    report.lmi_with_tight_constants =
        check_lmi(system, held.K, held.L, tight, tight_sources, FreeMultipliers{true, true, true}, options.backend,
                  held.L_error);
  }
  const double c1 = report.lmi ? report.lmi->coefficients.c1 : lmi_coefficients(constants).c1;

  // 4. Detectability (needs only the model).
  report.detectability = check_detectability(model, system, c1);

  // 5. alpha (32).
  if (!structure_ok) {
    report.alpha_skipped = SkippedCheck{"not checked: the structure check failed"};
  } else if (!f_known) {
    report.alpha_skipped = SkippedCheck{"not checked: the Lipschitz constant c of (30) is unknown for this f"};
  } else {
    const double nu = report.lmi ? report.lmi->constants.nu : constants.nu;
    report.alpha = check_alpha(system, held.K, held.Q, held.correction_gain, held.attack_gain, nu, a3.lipschitz_c);
  }

  // 6. Error dynamics by simulation.
  if (!structure_ok) {
    report.simulation_skipped = SkippedCheck{"not checked: the structure check failed"};
  } else {
    // The record drives the scenarios' closed loops; the held matrices are the observer under test.
    report.simulation = check_error_simulation(model, gains, held.correction_gain, held.attack_gain,
                                               options.scenarios, options.error_simulation);
  }

  // 7. Attack identifiability of the realizable observer, with the gains as the runtime holds them.
  if (!structure_ok) {
    report.identifiability_skipped = SkippedCheck{"not checked: the structure check failed"};
  } else {
    report.identifiability = check_identifiability(model, held.correction_gain, held.attack_gain);
  }

  bool pass = structure_ok && blocks_pass(a3.verdict) && report.detectability->verdict == Verdict::kPass;
  pass = pass && report.lmi && report.lmi->verdict == Verdict::kPass;
  pass = pass && (!report.alpha || report.alpha->verdict == Verdict::kPass);
  pass = pass && (!report.simulation || blocks_pass(report.simulation->verdict));
  pass = pass && (!report.identifiability || blocks_pass(report.identifiability->verdict));
  report.verdict = pass ? Verdict::kPass : Verdict::kFail;
  report.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace spoofguard::verify
