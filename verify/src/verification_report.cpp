// The report of verify_gains as JSON (docs/verify.md, "The JSON report") and as the printed table.
#include <cmath>
#include <complex>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>

#include "spoofguard/verify/verification.hpp"
#include "spoofguard/common/number_text.hpp"

namespace spoofguard::verify {
namespace {

using json = nlohmann::ordered_json;

// Non-finite numbers become null (JSON has no Inf/NaN); docs/verify.md says which fields can be null.
json num(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }
json opt(const std::optional<double>& x) { return x ? num(*x) : json(nullptr); }
json vec(const Eigen::VectorXd& v) {
  json a = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(num(v(i)));
  return a;
}

json point_json(const Assumption3Point& p, double violation) {
  return json{{"z", vec(p.z)},
              {"z_hat", vec(p.z_hat)},
              {"z_error", vec(p.z - p.z_hat)},
              {"u", vec(p.u)},
              {"violation", num(violation)}};
}

json worst_json(const WorstCase& w) {
  return json{{"value", num(w.value)}, {"evaluations", w.evaluations},
              {"witness", json{{"z", vec(w.witness.z)}, {"z_hat", vec(w.witness.z_hat)}, {"u", vec(w.witness.u)}}}};
}

json structure_json(const StructureCheck& s) {
  return json{{"name", "structure"},
              {"verdict", to_string(s.verdict)},
              {"problems", s.problems},
              {"sizes_match", s.sizes_match},
              {"all_finite", s.all_finite},
              {"k_asymmetry", num(s.k_asymmetry)},
              {"k_relative_asymmetry", num(s.k_relative_asymmetry)},
              {"q_asymmetry", num(s.q_asymmetry)},
              {"symmetry_tolerance", kSymmetryTolerance},
              {"k_min_eigenvalue", num(s.k_min_eigenvalue)},
              {"k_max_eigenvalue", num(s.k_max_eigenvalue)},
              {"q_min_eigenvalue", num(s.q_min_eigenvalue)},
              {"q_max_eigenvalue", num(s.q_max_eigenvalue)},
              {"k_condition", num(s.k_condition)}};
}

json skipped_json(const char* name, const SkippedCheck& s) {
  return json{{"name", name}, {"verdict", to_string(Verdict::kNotChecked)}, {"reason", s.reason}};
}

json lmi_json(const LmiCheck& l) {
  const auto constant = [](double value, ConstantSource source) {
    return json{{"value", num(value)}, {"source", to_string(source)}};
  };
  const NegativeDefiniteCertificate& c = l.certificate;
  json j{{"name", "lmi"},
         {"theorem", "2"},
         {"verdict", to_string(l.verdict)},
         {"definiteness", to_string(c.definiteness)},
         {"lambda_max", num(c.lambda_max)},
         {"tau", num(c.tau)},
         {"margin", num(l.margin)},
         {"lambda_max_schur", num(l.lambda_max_schur)},
         {"size", c.eigenvector.size()},
         {"formation_error_bound", num(c.formation_error_bound)},
         {"factorization_error_bound", num(c.factorization_error_bound)},
         {"eigenvalue_error_bound", num(c.eigenvalue_error_bound)},
         {"backend", c.backend == CholeskyBackend::kCholmod ? "cholmod" : "dense_llt"},
         {"factorization_completed", c.factorization_completed},
         {"nonzeros", c.nonzeros},
         {"constants", json{{"rho", constant(l.constants.rho, l.sources.rho)},
                            {"beta", constant(l.constants.beta, l.sources.beta)},
                            {"eta", constant(l.constants.eta, l.sources.eta)},
                            {"epsilon1", constant(l.constants.epsilon1, l.sources.epsilon1)},
                            {"epsilon2", constant(l.constants.epsilon2, l.sources.epsilon2)},
                            {"nu", constant(l.constants.nu, l.sources.nu)}}},
         {"coefficients", json{{"c1", num(l.coefficients.c1)}, {"c2", num(l.coefficients.c2)},
                               {"c3", num(l.coefficients.c3)}, {"c4", num(l.coefficients.c4)}}}};
  j["eigenvector"] = l.verdict == Verdict::kPass ? json(nullptr) : vec(c.eigenvector);
  j["multiplier_search"] = l.multiplier_search
                               ? json{{"lambda_max", num(l.multiplier_search->lambda_max)},
                                      {"evaluations", l.multiplier_search->evaluations}}
                               : json(nullptr);
  return j;
}

json assumption3_json(const Assumption3Check& a) {
  json j{{"name", "assumption3"},
         {"verdict", to_string(a.verdict)},
         {"reason", a.reason},
         {"rho_declared", opt(a.rho_declared)},
         {"beta_declared", opt(a.beta_declared)},
         {"eta_declared", opt(a.eta_declared)},
         {"eta_used", num(a.eta_used)}};
  if (!a.search) {
    for (const char* k : {"rho_tight", "beta_tight", "lipschitz_c", "analytic", "search", "rho_valid", "beta_valid"}) {
      j[k] = nullptr;
    }
    return j;
  }
  j["rho_tight"] = num(a.rho_tight);
  j["beta_tight"] = num(a.beta_tight);
  j["lipschitz_c"] = num(a.lipschitz_c);
  j["analytic"] = a.analytic ? json{{"rho", num(a.analytic->rho)}, {"beta", num(a.analytic->beta)},
                                    {"lipschitz_c", num(a.analytic->lipschitz)}}
                             : json(nullptr);
  j["search"] = json{{"one_sided", worst_json(a.search->one_sided)},
                     {"inner", worst_json(a.search->inner)},
                     {"lipschitz", worst_json(a.search->lipschitz)}};
  j["rho_valid"] = a.rho_valid;
  j["beta_valid"] = a.beta_valid;
  if (a.verdict == Verdict::kFail) {
    j["witness"] = json{{"one_sided", a.rho_witness ? point_json(*a.rho_witness, a.rho_violation) : json(nullptr)},
                        {"inner", a.beta_witness ? point_json(*a.beta_witness, a.beta_violation) : json(nullptr)}};
  }
  return j;
}

json detectability_json(const DetectabilityCheck& d, const std::vector<std::string>& names) {
  json modes = json::array();
  for (const UndetectableMode& m : d.modes) {
    json re = json::array(), im = json::array();
    for (Eigen::Index i = 0; i < m.direction.size(); ++i) {
      re.push_back(num(m.direction(i).real()));
      im.push_back(num(m.direction(i).imag()));
    }
    modes.push_back(json{{"eigenvalue", num(m.eigenvalue.real())},
                         {"eigenvalue_imag", num(m.eigenvalue.imag())},
                         {"eigenvalue_abs", num(std::abs(m.eigenvalue))},
                         {"direction", re},
                         {"direction_imag", im},
                         {"states", names},
                         {"pbh_sigma_min", num(m.pbh_sigma_min)},
                         {"description", m.description}});
  }
  return json{{"name", "detectability"},
              {"verdict", to_string(d.verdict)},
              {"tolerance", num(d.tolerance)},
              {"unit_circle_tolerance", num(d.unit_circle_tolerance)},
              {"undetectable_modes", modes},
              {"consequence", d.consequence}};
}

json alpha_json(const AlphaCheck& a) {
  return json{{"name", "alpha"},
              {"theorem", "2"},
              {"verdict", to_string(a.verdict)},
              {"reason", a.reason},
              {"alpha_min", num(a.alpha_min)},
              {"alpha_min_paper_mu", num(a.alpha_min_paper)},
              {"rho_G", num(a.rho_G)},
              {"rho_theta", num(a.rho_theta)},
              {"sigma_max_phi_a", num(a.sigma_max_phi_a)},
              {"sigma_min_phi_a", num(a.sigma_min_phi_a)},
              {"q_min", num(a.q_min)},
              {"q_max", num(a.q_max)},
              {"k_min", num(a.k_min)},
              {"k_max", num(a.k_max)},
              {"lipschitz_c", num(a.lipschitz_c)},
              {"nu", num(a.nu)},
              {"norm_G", num(a.norm_G)},
              {"mu", num(a.mu)},
              {"mu_paper", num(a.mu_paper)},
              {"g_contracts", a.rho_G < 1.0},
              {"theta_contracts", a.rho_theta < 1.0}};
}

json simulation_json(const ErrorSimulationCheck& s, const ErrorSimulationOptions& options) {
  json results = json::array();
  for (const ErrorDecay& e : s.results) {
    results.push_back(json{{"trajectory", e.trajectory},
                           {"system", e.system},
                           {"runs", e.runs},
                           {"steps", e.steps},
                           {"worst_final_ratio", num(e.worst_final_ratio)},
                           {"median_final_ratio", num(e.median_final_ratio)},
                           {"runs_reaching_1_percent", e.runs_reaching_1_percent},
                           {"worst_steps_to_1_percent",
                            e.worst_steps_to_1_percent ? json(*e.worst_steps_to_1_percent) : json(nullptr)},
                           {"diverged", e.diverged}});
  }
  return json{{"name", "simulation"},
              {"verdict", to_string(s.verdict)},
              {"reason", s.reason},
              {"evidence_not_proof", true},
              {"seed", options.seed},
              {"initial_error", options.initial_error},
              {"slowest_modulus", num(s.slowest_modulus)},
              {"steps_needed", s.steps_needed >= 0 ? json(s.steps_needed) : json(nullptr)},
              {"results", results}};
}

json identifiability_json(const IdentifiabilityCheck& c, const std::vector<std::string>& names) {
  json eigenvalues = json::array();
  for (const std::complex<double>& l : c.eigenvalues) {
    eigenvalues.push_back(json{{"re", num(l.real())}, {"im", num(l.imag())}, {"abs", num(std::abs(l))}});
  }
  const std::vector<std::string> state_names(names.begin(), names.begin() + c.point.x.size());
  const std::vector<std::string> filter_names(names.begin() + c.point.x.size(), names.end());
  json directions = json::array();
  for (const NeutralDirection& d : c.neutral_directions) {
    directions.push_back(json{{"eigenvalue", num(d.eigenvalue.real())},
                              {"eigenvalue_imag", num(d.eigenvalue.imag())},
                              {"state_part", vec(d.state_part)},
                              {"states", state_names},
                              {"filter_part", vec(d.filter_part)},
                              {"filters", filter_names},
                              {"attack_part", vec(d.attack_part)},
                              {"attacks", c.attack_names},
                              {"description", d.description}});
  }
  json leak = json::array(), final_errors = json::array();
  for (std::size_t j = 0; j < c.projector.leak.size(); ++j) {
    leak.push_back(num(c.projector.leak[j]));
    final_errors.push_back(vec(c.projector.final_state_error[j]));
  }
  json simulated = nullptr, steps = nullptr, settled = nullptr, ran_whole_budget = nullptr, unit_step = nullptr;
  if (c.simulated) {
    simulated = json::array();
    for (double x : c.simulated->leak) simulated.push_back(num(x));
    steps = c.simulated->steps;
    settled = c.simulated->settled;
    ran_whole_budget = json::array();
    for (std::size_t j = 0; j < c.simulated->steps.size(); ++j) ran_whole_budget.push_back(ran_budget(c, j));
  }
  if (c.simulated_unit_step) {
    unit_step = json::array();
    for (double x : c.simulated_unit_step->leak) unit_step.push_back(num(x));
  }
  return json{{"name", "identifiability"},
              {"verdict", to_string(c.verdict)},
              {"reason", c.reason},
              {"linearization", c.linearization},
              {"operating_point", json{{"x", vec(c.point.x)}, {"u", vec(c.point.u)}}},
              {"rho_joint", num(c.rho_joint)},
              {"eigenvalues", eigenvalues},
              {"eigenvalue_one_multiplicity", c.projector.eigenvalue_one_multiplicity},
              {"neutral_directions", directions},
              {"attacks", c.attack_names},
              {"leak", leak},
              {"final_state_error", final_errors},
              {"leak_simulated", simulated},
              {"leak_simulated_steps", steps},
              {"leak_simulated_settled", settled},
              {"leak_simulated_ran_budget", ran_whole_budget},
              {"leak_simulated_amplitude", num(kLeakStepAmplitude)},
              {"leak_simulated_unit_step", unit_step},
              {"leak_simulated_skipped", c.simulated ? json(nullptr) : json(c.simulated_skipped)},
              {"slowest_stable_modulus", num(c.budget.slowest_modulus)},
              {"leak_simulated_budget", c.budget.needed >= 0 ? json(c.budget.needed) : json(nullptr)},
              {"leak_simulated_cap", c.budget.cap},
              {"agreement_tolerance", num(c.agreement_tolerance)},
              {"rounding_tolerance", num(c.rounding_tolerance)},
              {"max_disagreement", num(c.max_disagreement)},
              {"leak_bound", num(c.leak_bound)}};
}

json realizable_json(const RealizableCheck& c) {
  json witnesses = json::array();
  for (const QuotientWitness& w : c.witnesses) {
    witnesses.push_back(json{{"eigenvalue", num(w.eigenvalue.real())},
                             {"eigenvalue_imag", num(w.eigenvalue.imag())},
                             {"direction", vec(w.direction)},
                             {"description", w.description}});
  }
  const auto certificate = [](const NegativeDefiniteCertificate& cert) {
    return json{{"definiteness", to_string(cert.definiteness)}, {"lambda_max", num(cert.lambda_max)}, {"tau", num(cert.tau)}};
  };
  json certificates = json::array();
  for (const NegativeDefiniteCertificate& cert : c.certificates) certificates.push_back(certificate(cert));
  return json{{"name", "realizable"},
              {"theorem", "R"},
              {"verdict", to_string(c.verdict)},
              {"reason", c.reason},
              {"route", to_string(c.route)},
              {"neutral_dimension", c.neutral_dimension},
              {"neutral_subspace", c.neutral_description},
              {"quotient_dimension", c.quotient_dimension},
              {"vertices", c.vertex_count},
              {"modes", c.mode_count},
              {"sampling_pattern", c.sampling_description},
              {"quotient_spectral_radius", num(c.quotient_spectral_radius)},
              {"vertex_spectral_radius", num(c.vertex_spectral_radius)},
              {"witnesses", witnesses},
              {"margin", num(c.margin)},
              {"rate", num(c.rate)},
              {"rate_accuracy_reached", c.rate_accuracy_reached},
              {"rate_bisection_steps", c.rate_bisection_steps},
              {"rate_undecided", c.rate_undecided},
              {"rate_lambda", num(c.rate_lambda)},
              {"rate_lyapunov_lambda_max", num(c.rate_lyapunov_lambda_max)},
              {"rate_lyapunov_lambda_min", num(c.rate_lyapunov_lambda_min)},
              {"rate_certificate_tau", num(c.rate_certificate_tau)},
              {"lyapunov_lambda_max", num(c.lyapunov_lambda_max)},
              {"lyapunov_lambda_min", num(c.lyapunov_lambda_min)},
              {"lyapunov_certificate", certificate(c.lyapunov_certificate)},
              {"multipliers", json{{"epsilon1", num(c.epsilon1)}, {"epsilon2", num(c.epsilon2)}}},
              {"certificates", certificates},
              {"solver_status", c.solver_status},
              {"solver_iterations", c.solver_iterations}};
}

std::string fmt(double x, int precision = 6) { return common::text::number(x, precision); }

}  // namespace

std::string report_json(const VerificationReport& r) {
  json checks = json::array();
  checks.push_back(structure_json(r.structure));
  json lmi = r.lmi ? lmi_json(*r.lmi) : skipped_json("lmi", *r.lmi_skipped);
  if (r.lmi) {
    json tight = nullptr;
    if (r.lmi_with_tight_constants) {
      tight = lmi_json(*r.lmi_with_tight_constants);
      tight.erase("name");
    }
    lmi["with_tight_constants"] = tight;
  }
  checks.push_back(lmi);
  checks.push_back(assumption3_json(r.assumption3));
  checks.push_back(detectability_json(*r.detectability, r.state_names));
  checks.push_back(r.alpha ? alpha_json(*r.alpha) : skipped_json("alpha", *r.alpha_skipped));
  checks.push_back(r.simulation ? simulation_json(*r.simulation, r.error_simulation_options)
                                : skipped_json("simulation", *r.simulation_skipped));
  checks.push_back(r.identifiability ? identifiability_json(*r.identifiability, r.state_names)
                                     : skipped_json("identifiability", *r.identifiability_skipped));
  checks.push_back(r.realizable ? realizable_json(*r.realizable) : skipped_json("realizable", *r.realizable_skipped));
  json scenarios = json::array();
  for (const auto& s : r.scenarios) scenarios.push_back(s.string());
  const json doc{{"tool", "spoofguard-verify"},
                 {"verdict", to_string(r.verdict)},
                 {"model", json{{"name", r.model_name}, {"file", r.model_file.string()}, {"sha256", r.model_sha256}}},
                 {"gains", json{{"file", r.gains_file.string()}, {"sha256", r.gains_sha256}}},
                 {"scalar", to_string(r.scalar)},
                 {"certificate", to_string(r.certificate)},
                 {"scenarios", scenarios},
                 {"wall_time_s", num(r.wall_time_s)},
                 {"checks", checks}};
  return doc.dump(2) + "\n";
}

/// What the failures of the table mean, in sentences (one "  <check>: ..." line each).
std::string report_explanations(const VerificationReport& r) {
  std::ostringstream details;
  for (const auto& problem : r.structure.problems) details << "  structure: " << problem << "\n";
  if (r.lmi) {
    const LmiCheck& l = *r.lmi;
    details << "  lmi: constants rho " << fmt(l.constants.rho) << " (" << to_string(l.sources.rho) << "), beta "
            << fmt(l.constants.beta) << " (" << to_string(l.sources.beta) << "), eta " << fmt(l.constants.eta)
            << " (" << to_string(l.sources.eta) << "), epsilon1 " << fmt(l.constants.epsilon1) << " ("
            << to_string(l.sources.epsilon1) << "), epsilon2 " << fmt(l.constants.epsilon2) << " ("
            << to_string(l.sources.epsilon2) << "), nu " << fmt(l.constants.nu) << " (" << to_string(l.sources.nu)
            << "); c1 = " << fmt(l.coefficients.c1) << "\n";
    if (l.verdict == Verdict::kPass) {
      details << "  lmi: M + tau I < 0 shown by a completed Cholesky factorization of -(M + tau I) ("
              << (l.certificate.backend == CholeskyBackend::kCholmod ? "CHOLMOD" : "dense LLT")
              << "): (27) holds despite rounding\n";
    }
  }
  if (r.assumption3.verdict != Verdict::kPass) details << "  assumption3: " << r.assumption3.reason << "\n";
  const DetectabilityCheck& d = *r.detectability;
  for (const UndetectableMode& m : d.modes) details << "  detectability: " << m.description << "\n";
  if (!d.modes.empty()) details << "  detectability: " << d.consequence << "\n";
  if (r.alpha && r.alpha->verdict != Verdict::kPass) details << "  alpha: " << r.alpha->reason << "\n";
  if (r.simulation) details << "  simulation: " << r.simulation->reason << "\n";
  if (r.realizable && r.realizable->verdict != Verdict::kPass) {
    details << "  realizable: " << r.realizable->reason << "\n";
  }
  if (r.realizable) details << "  realizable: " << r.realizable->neutral_description << "\n";
  if (r.identifiability) {
    details << "  identifiability: " << r.identifiability->reason << "\n";
    for (const NeutralDirection& n : r.identifiability->neutral_directions) {
      details << "  identifiability: " << n.description << "\n";
    }
  }
  return details.str();
}

std::string report_table(const VerificationReport& r) {
  std::ostringstream out;
  out << "spoofguard-verify: model " << r.model_name << " (" << r.model_file.string() << "), gains "
      << r.gains_file.string() << ", scalar " << to_string(r.scalar) << "\n\n";
  const auto row = [&](const std::string& name, Verdict v, const std::string& numbers) {
    out << "  " << std::left << std::setw(15) << name << std::setw(14) << to_string(v) << numbers << "\n";
  };
  out << "  " << std::left << std::setw(15) << "check" << std::setw(14) << "verdict" << "deciding numbers\n";
  const StructureCheck& s = r.structure;
  row("structure", s.verdict,
      s.sizes_match && s.all_finite
          ? "min eig K " + fmt(s.k_min_eigenvalue) + ", min eig Q " + fmt(s.q_min_eigenvalue) +
                ", asymmetry K " + fmt(s.k_asymmetry)
          : (s.problems.empty() ? "" : s.problems.front()));
  if (r.lmi) {
    const LmiCheck& l = *r.lmi;
    row("lmi (27)", l.verdict,
        "lambda_max " + fmt(l.certificate.lambda_max) + ", tau " + fmt(l.certificate.tau, 3) + " (" +
            to_string(l.certificate.definiteness) + ", margin " + fmt(l.margin) + ")");
  } else {
    row("lmi (27)", Verdict::kNotChecked, r.lmi_skipped->reason);
  }
  if (r.lmi_with_tight_constants) {
    const LmiCheck& t = *r.lmi_with_tight_constants;
    out << "  " << std::left << std::setw(15) << "  valid consts" << std::setw(14)
        << to_string(t.certificate.definiteness)
        << "(27) with rho* " + fmt(t.constants.rho) + ", beta* " + fmt(t.constants.beta) +
               ", multipliers searched: lambda_max " + fmt(t.certificate.lambda_max)
        << "\n";
  }
  const Assumption3Check& a = r.assumption3;
  if (a.search) {
    row("assumption3", a.verdict,
        "rho " + (a.rho_declared ? fmt(*a.rho_declared) : std::string("auto")) + " vs rho* " + fmt(a.rho_tight) +
            ", beta " + (a.beta_declared ? fmt(*a.beta_declared) : std::string("auto")) + " vs beta* " +
            fmt(a.beta_tight) + " (eta " + fmt(a.eta_used) + ")");
  } else {
    row("assumption3", a.verdict, a.reason);
  }
  const DetectabilityCheck& d = *r.detectability;
  row("detectability", d.verdict,
      d.modes.empty() ? "no undetectable mode with |lambda| >= 1"
                      : std::to_string(d.modes.size()) + " undetectable mode(s): " + d.modes.front().description);
  if (r.alpha) {
    const AlphaCheck& al = *r.alpha;
    row("alpha (32)", al.verdict,
        "alpha_min " + fmt(al.alpha_min) + ", rho(G) " + fmt(al.rho_G) + ", rho(I - Phi_a^T Xi Phi_a) " +
            fmt(al.rho_theta));
  } else {
    row("alpha (32)", Verdict::kNotChecked, r.alpha_skipped->reason);
  }
  if (r.simulation) {
    const ErrorSimulationCheck& sim = *r.simulation;
    std::string numbers;
    for (const ErrorDecay& e : sim.results) {
      if (!numbers.empty()) numbers += "; ";
      numbers += e.trajectory + " " + (e.system == "printed (25)-(26)" ? "printed" : "realizable") +
                 ": worst final/initial " + fmt(e.worst_final_ratio, 3);
    }
    row("simulation", sim.verdict, numbers.empty() ? sim.reason : numbers);
  } else {
    row("simulation", Verdict::kNotChecked, r.simulation_skipped->reason);
  }
  if (r.identifiability) {
    const IdentifiabilityCheck& c = *r.identifiability;
    std::string leaks;
    for (std::size_t j = 0; j < c.projector.leak.size(); ++j) {
      leaks += (leaks.empty() ? "" : ", ") + c.attack_names[j] + " " + fmt(c.projector.leak[j], 3);
      if (c.simulated) leaks += " (sim " + fmt(c.simulated->leak[j], 3) + ")";
    }
    row("identifiab.", c.verdict, "rho_joint " + fmt(c.rho_joint) + ", leak " + leaks + ", bound " + fmt(c.leak_bound, 3));
  } else {
    row("identifiab.", Verdict::kNotChecked, r.identifiability_skipped->reason);
  }
  if (r.realizable) {
    const RealizableCheck& c = *r.realizable;
    row("realizable", c.verdict,
        "Theorem R (" + to_string(c.route) + "): dim N " + std::to_string(c.neutral_dimension) + ", rho(quotient) " +
            fmt(c.quotient_spectral_radius, 3) + ", rate " + fmt(c.rate, 3) + ", margin " + fmt(c.margin, 3));
  } else {
    row("realizable", Verdict::kNotChecked, r.realizable_skipped->reason);
  }
  out << "\n  Theorem 2 (the printed (22)): lmi (27), alpha (32), with assumption3 and detectability;\n"
         "  Theorem R (the realizable (22), the observer that runs): realizable;\n"
         "  the observer that runs, measured: simulation, identifiab.\n";
  out << "\nverdict: " << to_string(r.verdict) << " (certificate: " << to_string(r.certificate) << ")\n";

  const std::string explanations = report_explanations(r);
  if (!explanations.empty()) out << "\n" << explanations;
  return out.str();
}

}  // namespace spoofguard::verify
