// The synthesis report as JSON and as the table spoofguard-synth prints (docs/synth.md, "Reading
// the report"). Formatting only: every number comes from synthesize().
#include <cmath>
#include <nlohmann/json.hpp>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "spoofguard/synth/synthesis.hpp"
#include "spoofguard/common/gnuplot.hpp"
#include "spoofguard/common/number_text.hpp"

namespace spoofguard::synth {
namespace {

using json = nlohmann::ordered_json;

json number_or_null(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

json matrix_json(const Eigen::MatrixXd& X) {
  json rows = json::array();
  for (Eigen::Index i = 0; i < X.rows(); ++i) {
    json row = json::array();
    for (Eigen::Index j = 0; j < X.cols(); ++j) row.push_back(X(i, j));
    rows.push_back(std::move(row));
  }
  return rows;
}

std::string g(double x, int digits = 6) { return common::text::number(x, digits); }

json design_json(const std::optional<DesignPoint>& d) {
  if (!d) return nullptr;
  json leak = json::array();
  for (double l : d->leak) leak.push_back(number_or_null(l));
  return json{{"margin", number_or_null(d->margin)}, {"certified_margin", number_or_null(d->certified_margin)},
              {"leak", leak}, {"max_leak", number_or_null(d->max_leak)},
              {"certified", d->certified}, {"theorem", d->theorem}};
}

json constant(double value, verify::ConstantSource source) {
  return {{"value", value}, {"source", verify::to_string(source)}};
}

json solve_json(const std::optional<MarginSolution>& solution) {
  if (!solution) return nullptr;
  const MarginSolution& s = *solution;
  return {{"solver", to_string(s.solver)},
          {"status", to_string(s.status)},
          {"solver_status", s.solver_status},
          {"margin", number_or_null(s.margin)},
          {"margin_upper_estimate", number_or_null(s.margin_upper_estimate)},
          {"iterations", s.iterations},
          {"stages", s.stages},
          {"seconds", s.seconds}};
}

json certificate_json(const std::optional<verify::LmiCheck>& certificate) {
  if (!certificate) return nullptr;
  const verify::LmiCheck& c = *certificate;
  return {{"verdict", verify::to_string(c.verdict)},
          {"definiteness", verify::to_string(c.certificate.definiteness)},
          {"margin", c.margin},
          {"lambda_max", c.certificate.lambda_max},
          {"tau", c.certificate.tau}};
}

json detectability_json(const std::optional<verify::DetectabilityCheck>& detectability) {
  if (!detectability) return nullptr;
  json modes = json::array();
  for (const verify::UndetectableMode& m : detectability->modes) {
    modes.push_back({{"eigenvalue_real", m.eigenvalue.real()},
                     {"eigenvalue_imag", m.eigenvalue.imag()},
                     {"description", m.description}});
  }
  return {{"verdict", verify::to_string(detectability->verdict)},
          {"modes", std::move(modes)},
          {"consequence", detectability->consequence}};
}

json q_json(const SynthesisReport& r) {
  if (!r.q_fixed && !r.q_search) return nullptr;
  json q = {{"fixed", r.q_fixed}};
  if (r.q_search) {
    const QSearch& s = *r.q_search;
    q["method"] = s.method;
    q["target"] = s.target;
    q["target_met"] = s.target_met;
    q["contraction"] = s.contraction;
    q["alpha_factor"] = s.alpha_factor;
    q["evaluations"] = s.evaluations;
  }
  return q;
}

json gains_json(const SynthesisReport& r) {
  if (r.K.size() == 0) return nullptr;
  json gains = {{"K", matrix_json(r.K)}, {"L", matrix_json(r.L)}};
  gains["Q"] = r.Q.size() > 0 ? matrix_json(r.Q) : json(nullptr);
  return gains;
}

// `text` with each of `options` (SynthesisOptions fields) that `names` maps replaced by its name there.
std::string with_option_names(std::string text, const std::vector<std::string>& options,
                              const std::map<std::string, std::string>& names) {
  for (const std::string& option : options) {
    const auto name = names.find(option);
    if (name == names.end()) continue;
    for (std::size_t at = text.find(option); at != std::string::npos; at = text.find(option, at + name->second.size())) {
      text.replace(at, option.size(), name->second);
    }
  }
  return text;
}

const char* required_certificate_text(models::SynthesisCertificate c) {
  switch (c) {
    case models::SynthesisCertificate::kPaper: return "paper";
    case models::SynthesisCertificate::kRealizable: return "realizable";
    case models::SynthesisCertificate::kBoth: break;
  }
  return "both";
}

// Theorem R on the record (check realizable of verify): null when it did not run.
json realizable_json(const std::optional<verify::RealizableCheck>& c) {
  if (!c) return nullptr;
  return {{"verdict", verify::to_string(c->verdict)}, {"reason", c->reason},
          {"neutral_dimension", c->neutral_dimension}, {"quotient_spectral_radius", c->quotient_spectral_radius},
          {"rate", c->rate}, {"margin", c->margin}};
}

// The advice on a refusal: every change tried with its result, in the order of preference; null when none ran.
json advice_json(const std::optional<DesignAdvice>& advice) {
  if (!advice) return nullptr;
  json trials = json::array();
  for (const AdviceTrial& t : advice->trials) {
    json settings = json::array();
    for (const ModelSetting& s : t.settings) settings.push_back({{"key", s.key}, {"value", s.value}});
    trials.push_back({{"change", t.change}, {"result", t.result}, {"certifies", t.certifies},
                      {"settings", settings}, {"option", t.option.empty() ? json(nullptr) : json(t.option)},
                      {"summary", t.summary}, {"seconds", t.seconds}});
  }
  return trials;
}

// The advice lines of the table: the conclusion, then each change tried (`*` the one advised).
std::string advice_table(const DesignAdvice& advice, const std::map<std::string, std::string>& option_names) {
  const std::vector<std::string> advised = {kCertificate};
  std::ostringstream t;
  t << "  advice         " << with_option_names(advice.conclusion, advised, option_names) << "\n";
  for (std::size_t i = 0; i < advice.trials.size(); ++i) {
    const AdviceTrial& trial = advice.trials[i];
    t << "    " << (static_cast<int>(i) == advice.nearest ? "* " : "- ")
      << with_option_names(trial.change, advised, option_names) << " -> " << trial.result << " (" << g(trial.seconds, 3)
      << " s)\n";
  }
  return t.str();
}

}  // namespace

std::string synthesis_report_json(const SynthesisReport& r) {
  json d;
  d["tool"] = codegen::synth_generator_string();
  d["model"] = {{"name", r.model_name}, {"file", r.model_file.string()}, {"sha256", r.model_sha256}};
  d["solver"] = to_string(r.solver);
  d["scalar"] = verify::to_string(r.scalar);
  d["trust_declared_constants"] = r.trust_declared_constants;
  d["outcome"] = to_string(r.outcome);
  d["summary"] = r.summary;
  d["explanation"] = r.explanation;
  d["options"] = r.options;
  d["constants"] = {{"rho", constant(r.constants.rho, r.sources.rho)},
                    {"beta", constant(r.constants.beta, r.sources.beta)},
                    {"eta", constant(r.constants.eta, r.sources.eta)},
                    {"epsilon1", constant(r.constants.epsilon1, r.sources.epsilon1)},
                    {"epsilon2", constant(r.constants.epsilon2, r.sources.epsilon2)},
                    {"nu", constant(r.constants.nu, r.sources.nu)}};
  d["normalization"] = {{"k_min", r.normalization.k_min},
                        {"k_max", r.normalization.k_max},
                        {"multiplier_min", r.normalization.multiplier_min},
                        {"multiplier_max", r.normalization.multiplier_max}};
  const verify::Assumption3Check& a3 = r.assumption3;
  d["assumption3"] = {{"verdict", verify::to_string(a3.verdict)},
                      {"reason", a3.reason},
                      {"rho_tight", a3.rho_tight},
                      {"beta_tight", a3.beta_tight},
                      {"eta_used", a3.eta_used},
                      {"lipschitz_c", a3.lipschitz_c}};
  d["margin_problem"] = {{"variables", r.variables}};
  d["solve"] = solve_json(r.solution);
  d["certificate"] = certificate_json(r.certificate);
  d["detectability"] = detectability_json(r.detectability);
  d["q"] = q_json(r);
  d["gains"] = gains_json(r);
  d["objective"] = r.objective == models::SynthesisObjective::kLeak ? "leak" : "margin";
  d["certificate_required"] = required_certificate_text(r.required_certificate);
  d["realizable"] = realizable_json(r.realizable);
  d["margin_optimal"] = design_json(r.margin_optimal);
  d["leak_optimal"] = design_json(r.leak_optimal);
  d["dead_reckoning"] = design_json(r.dead_reckoning);
  d["min_margin"] = r.objective == models::SynthesisObjective::kLeak ? number_or_null(r.min_margin) : json(nullptr);
  if (r.leak_search) {
    d["leak_search"] = {{"evaluations", r.leak_search->evaluations}, {"status", r.leak_search->status}};
  } else {
    d["leak_search"] = nullptr;
  }
  json tradeoff = json::array();
  for (const DesignPoint& p : r.tradeoff) tradeoff.push_back(design_json(p));
  d["tradeoff"] = tradeoff;
  d["verification"] = r.verification ? json::parse(verify::report_json(*r.verification)) : json(nullptr);
  if (r.emitted && writes_output(r.outcome)) {
    d["outputs"] = {{"header", r.emitted->header_filename}, {"record", r.emitted->record_filename}};
  } else {
    d["outputs"] = nullptr;
  }
  d["advice"] = advice_json(r.advice);
  d["advice_conclusion"] = r.advice ? json(r.advice->conclusion) : json(nullptr);
  d["advice_nearest"] = r.advice && r.advice->nearest >= 0 ? json(r.advice->nearest) : json(nullptr);
  d["wall_time_s"] = r.wall_time_s;
  return d.dump(2) + "\n";
}

std::string tradeoff_csv(const SynthesisReport& r) {
  using common::text::exact;
  // x axis: the certified margin (verify's, with the nu the record carries); margin_t is the
  // margin problem's t (nu = 0) the leak search was held to.
  std::string out = "certified_margin,certified,max_leak";
  const std::size_t channels = r.tradeoff.empty() ? 0 : r.tradeoff.front().leak.size();
  for (std::size_t j = 1; j <= channels; ++j) out += ",leak_theta" + std::to_string(j);
  // theorem: whose margin, "2" ((27)) or "R" (Theorem R: certified 1 - rate, margin_t the search's
  // 1 - quotient spectral radius).
  out += ",margin_t,theorem\n";
  for (const DesignPoint& p : r.tradeoff) {
    out += exact(p.certified_margin) + "," + (p.certified ? "1" : "0") + "," + exact(p.max_leak);
    for (double l : p.leak) out += "," + exact(l);
    out += "," + exact(p.margin) + "," + p.theorem + "\n";
  }
  return out;
}

std::string tradeoff_gnuplot_script(const SynthesisReport& r, const std::filesystem::path& csv,
                                    const std::filesystem::path& png) {
  const auto& quoted = common::gnuplot_quoted;
  std::ostringstream s;
  s << "set terminal pngcairo size 900,560 noenhanced\n"
    << "set output " << quoted(png.string()) << "\n"
    << "set datafile separator ','\n"
    << "set key autotitle columnhead\n"
    << "set title " << quoted("certified margin against leak: " + r.model_name) << "\n"
    << (r.required_certificate == models::SynthesisCertificate::kRealizable
            ? "set xlabel 'certified margin of Theorem R: 1 - rate of check realizable'\n"
            : "set xlabel 'certified margin of LMI (27): -lambda_max(M) with the written nu (relative to k_max)'\n")
    << "set ylabel 'largest leak of a unit step attack into the state estimate'\n"
    << "set grid\n"
    << "plot " << quoted(csv.string()) << " using 1:3 with linespoints lw 2 pt 7 title 'leak-optimal gains at that margin'\n";
  return s.str();
}

std::string synthesis_report_table(const SynthesisReport& r, const std::map<std::string, std::string>& option_names) {
  std::ostringstream t;
  const verify::LmiConstants& c = r.constants;
  const verify::LmiConstantSources& s = r.sources;
  auto src = [](verify::ConstantSource x) { return verify::to_string(x); };
  // Under "realizable" (27) is not solved: name what searched the gains (realizable_synthesis.cpp).
  const bool realizable = r.required_certificate == models::SynthesisCertificate::kRealizable;
  const bool leak_searched = r.objective == models::SynthesisObjective::kLeak || !r.tradeoff.empty();
  const std::string solver =
      realizable ? std::string("nlopt Nelder-Mead on the quotient's spectral radius") +
                       (leak_searched ? ", COBYLA on the leak" : "") + " ((27) not solved)"
                 : to_string(r.solver);
  t << "spoofguard-synth: model " << r.model_name << " (" << r.model_file.string() << "), solver " << solver
    << ", scalar " << verify::to_string(r.scalar) << "\n";
  t << "  constants      rho " << g(c.rho) << " (" << src(s.rho) << "), beta " << g(c.beta) << " (" << src(s.beta)
    << "), eta " << g(c.eta) << " (" << src(s.eta) << "); assumption3 " << verify::to_string(r.assumption3.verdict)
    << "\n";
  if (r.solution) {
    const MarginSolution& sol = *r.solution;
    t << "  multipliers    epsilon1 " << g(c.epsilon1) << " (" << src(s.epsilon1) << "), epsilon2 " << g(c.epsilon2)
      << " (" << src(s.epsilon2) << "), nu " << g(c.nu) << " (" << src(s.nu)
      << (r.free.nu ? ": half the margin" : "") << ")\n";
    t << "  normalization  " << g(r.normalization.k_min) << " I <= K <= " << g(r.normalization.k_max)
      << " I, free multipliers in [" << g(r.normalization.multiplier_min) << ", "
      << g(r.normalization.multiplier_max) << "]; " << std::to_string(r.variables) << " variables\n";
    t << "  solve          " << to_string(sol.solver) << " " << to_string(sol.status) << " (" << sol.solver_status
      << "): margin t = " << g(sol.margin);
    if (std::isfinite(sol.margin_upper_estimate)) t << " (optimum <= ~" << g(sol.margin_upper_estimate) << ")";
    t << ", " << std::to_string(sol.iterations) << (sol.solver == Solver::kIpopt ? " iterations" : " evaluations") << ", "
      << std::to_string(sol.stages) << " stages, " << g(sol.seconds, 3) << " s\n";
  }
  if (r.certificate) {
    const verify::LmiCheck& k = *r.certificate;
    t << "  (27)           " << verify::to_string(k.certificate.definiteness) << ": lambda_max = "
      << g(k.certificate.lambda_max) << ", rounding bound tau = " << g(k.certificate.tau, 3) << "\n";
  }
  if (r.detectability && !r.detectability->modes.empty()) {
    t << "  detectability  fail: " << std::to_string(r.detectability->modes.size()) << " undetectable mode(s)\n";
  }
  if (r.q_fixed) {
    t << "  Q              fixed by the model file\n";
  } else if (r.q_search) {
    const QSearch& q = *r.q_search;
    t << "  Q              diagonal, " << q.method << ": rho(I - Phi_a^T Xi Phi_a) = " << g(q.contraction)
      << " (target " << g(q.target) << "), alpha factor " << g(q.alpha_factor) << "\n";
  }
  const auto leak_text = [&](const DesignPoint& p) {
    std::string out;
    for (std::size_t j = 0; j < p.leak.size(); ++j) out += (j ? ", " : "") + g(p.leak[j], 3);
    const std::string margin = p.theorem == "R" ? "Theorem R margin 1 - rho = " + g(p.margin) + " (certified 1 - rate = " +
                                                      (std::isnan(p.certified_margin) ? std::string("not checked")
                                                                                      : g(p.certified_margin)) + ")"
                                                : "margin t = " + g(p.margin) + " (certified " + g(p.certified_margin) + ")";
    return margin + ", leak " + out + " (largest " + g(p.max_leak, 3) + ")";
  };
  if (r.margin_optimal) t << "  margin-optimal " << leak_text(*r.margin_optimal) << "\n";
  if (r.dead_reckoning) t << "  dead reckoning " << leak_text(*r.dead_reckoning) << " (NOT CERTIFIABLE)\n";
  if (r.leak_optimal) {
    t << "  leak-optimal   " << leak_text(*r.leak_optimal) << " at min_margin " << g(r.min_margin);
    if (r.leak_search) t << " (COBYLA, " << std::to_string(r.leak_search->evaluations) << " evaluations, " << r.leak_search->status << ")";
    t << "\n";
  }
  if (r.verification) {
    const verify::VerificationReport& v = *r.verification;
    t << "  verify         " << verify::to_string(v.verdict) << " on the record as written (" << verify::to_string(v.scalar)
      << "): structure " << verify::to_string(v.structure.verdict);
    if (v.lmi) t << ", lmi " << verify::to_string(v.lmi->verdict) << " (margin " << g(v.lmi->margin) << ")";
    t << ", assumption3 " << verify::to_string(v.assumption3.verdict);
    if (v.detectability) t << ", detectability " << verify::to_string(v.detectability->verdict);
    if (v.alpha) t << ", alpha " << verify::to_string(v.alpha->verdict) << " (alpha_min " << g(v.alpha->alpha_min) << ")";
    if (v.simulation) t << ", simulation " << verify::to_string(v.simulation->verdict);
    if (v.identifiability) t << ", identifiability " << verify::to_string(v.identifiability->verdict);
    t << "\n";
  }
  t << "  certificate    " << required_certificate_text(r.required_certificate) << " (paper: Theorem 2, (27) and (32); "
       "realizable: Theorem R, docs/math.md 10; both: both)\n";
  if (r.realizable) {
    t << "  Theorem R      " << verify::to_string(r.realizable->verdict) << ": dim N " << r.realizable->neutral_dimension
      << ", rho(quotient) " << g(r.realizable->quotient_spectral_radius, 3) << ", rate " << g(r.realizable->rate, 3)
      << ", margin " << g(r.realizable->margin, 3) << "\n";
  }
  t << "  outcome        " << to_string(r.outcome) << ": " << with_option_names(r.summary, r.options, option_names)
    << " (" << g(r.wall_time_s, 3) << " s)\n";
  if (!r.explanation.empty()) {
    std::istringstream lines(with_option_names(r.explanation, r.options, option_names));
    std::string line;
    while (std::getline(lines, line)) t << "  | " << line << "\n";
  }
  if (r.advice) t << advice_table(*r.advice, option_names);
  return t.str();
}

}  // namespace spoofguard::synth
