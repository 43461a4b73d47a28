// synthesize(): the pipeline of spoofguard-synth (docs/synth.md, "What synth does").
#include "spoofguard/synth/synthesis.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "spoofguard/common/error.hpp"
#include "spoofguard/common/number_text.hpp"
#include "realizable_synthesis.hpp"
#include "synthesized_record.hpp"
#include "spoofguard/synth/design_advice.hpp"
#include "spoofguard/synth/sdpa_export.hpp"
#include "spoofguard/models/gains_record.hpp"
#include "spoofguard/common/number_text.hpp"

namespace spoofguard::synth {
namespace {

using verify::ConstantSource;

using common::text::number;

struct ConstantChoice {
  verify::LmiConstants values;
  verify::LmiConstantSources sources;
  verify::FreeMultipliers free;
};

// rho, beta, eta: declared, or the tight values of verify's Assumption-3 search ("auto");
// epsilon1, epsilon2, nu: declared, or free ("search").
ConstantChoice choose_constants(const models::Model& model, const verify::Assumption3Check& a3) {
  ConstantChoice c;
  const models::Assumption3Section& d = model.assumption3;
  c.values.rho = d.rho.value_or(a3.rho_tight);
  c.values.beta = d.beta.value_or(a3.beta_tight);
  c.values.eta = d.eta.value_or(a3.eta_used);
  c.sources.rho = d.rho ? ConstantSource::kDeclared : ConstantSource::kAuto;
  c.sources.beta = d.beta ? ConstantSource::kDeclared : ConstantSource::kAuto;
  c.sources.eta = d.eta ? ConstantSource::kDeclared : ConstantSource::kAuto;
  const models::LmiSection& l = model.lmi;
  c.free.epsilon1 = !l.epsilon1.has_value();
  c.free.epsilon2 = !l.epsilon2.has_value();
  c.free.nu = !l.nu.has_value();
  c.values.epsilon1 = l.epsilon1.value_or(0.0);
  c.values.epsilon2 = l.epsilon2.value_or(0.0);
  c.values.nu = l.nu.value_or(0.0);
  c.sources.epsilon1 = c.free.epsilon1 ? ConstantSource::kSearched : ConstantSource::kDeclared;
  c.sources.epsilon2 = c.free.epsilon2 ? ConstantSource::kSearched : ConstantSource::kDeclared;
  c.sources.nu = c.free.nu ? ConstantSource::kSearched : ConstantSource::kDeclared;
  return c;
}

Normalization normalization_of(const models::Model& model) {
  Normalization n;
  n.k_min = model.synthesis.k_min;
  n.k_max = model.synthesis.k_max;
  n.multiplier_min = model.synthesis.multiplier_min;
  n.multiplier_max = model.synthesis.multiplier_max;
  return n;
}

std::string searched_list(const verify::FreeMultipliers& free) {
  std::vector<std::string> names;
  if (free.epsilon1) names.emplace_back("epsilon1");
  if (free.epsilon2) names.emplace_back("epsilon2");
  if (free.nu) names.emplace_back("nu");
  if (names.empty()) return "none (all declared)";
  std::string s;
  for (std::size_t i = 0; i < names.size(); ++i) s += (i ? ", " : "") + names[i];
  return s;
}

std::string sources_text(const verify::LmiConstants& c, const verify::LmiConstantSources& s) {
  return "rho " + number(c.rho) + " (" + verify::to_string(s.rho) + "), beta " + number(c.beta) + " (" +
         verify::to_string(s.beta) + "), eta " + number(c.eta) + " (" + verify::to_string(s.eta) +
         "), epsilon1 " + number(c.epsilon1) + " (" + verify::to_string(s.epsilon1) + "), epsilon2 " +
         number(c.epsilon2) + " (" + verify::to_string(s.epsilon2) + "), nu " + number(c.nu) + " (" +
         verify::to_string(s.nu) + ")";
}

void explain_infeasible(SynthesisReport& r) {
  const MarginSolution& sol = *r.solution;
  std::ostringstream e;
  if (r.detectability && !r.detectability->modes.empty()) {
    r.summary = "LMI (27) is infeasible: (Aa, Ca) has an undetectable mode";
    for (const verify::UndetectableMode& mode : r.detectability->modes) {
      e << "Undetectable mode: " << mode.description << ".\n";
    }
    e << r.detectability->consequence << "\n";
  } else if (sol.margin > 0 && r.certificate) {
    r.summary = "LMI (27): the best margin is not above the rounding bound of its certificate";
    e << "The best margin found, t = " << number(sol.margin) << ", is not above the bound tau = "
      << number(r.certificate->certificate.tau)
      << " on the rounding of the check, so (27) cannot be certified for these gains.\n";
  } else {
    r.summary = "LMI (27) is infeasible within the normalization";
    e << "No K, L with " << number(r.normalization.k_min) << " I <= K <= " << number(r.normalization.k_max)
      << " I make M(K, L) + t I <= 0 with t > 0: the best margin found is t = " << number(sol.margin) << " ("
      << to_string(sol.solver) << ", " << to_string(sol.status) << ": " << sol.solver_status << ")";
    if (std::isfinite(sol.margin_upper_estimate)) {
      e << (sol.solver == Solver::kIpopt ? "; Ipopt's central-path estimate puts the optimum near or below "
                                         : "; NLopt's bound from its soft-min weights puts the optimum at or below ")
        << number(sol.margin_upper_estimate);
    }
    e << ".\n";
  }
  e << "Constants: " << sources_text(r.constants, r.sources) << ". Searched multipliers: " << searched_list(r.free);
  if (r.free.epsilon1 || r.free.epsilon2) {
    e << " (epsilons within [" << number(r.normalization.multiplier_min) << ", "
      << number(r.normalization.multiplier_max) << "])";
  }
  if (r.free.nu) e << " (nu is held at 0 in the search: it only costs margin)";
  e << ".";
  r.explanation = e.str();
}

std::string failed_checks(const verify::VerificationReport& v) {
  std::vector<std::string> failed;
  auto add = [&](const char* name, verify::Verdict verdict) {
    if (verdict == verify::Verdict::kFail || verdict == verify::Verdict::kInconclusive) {
      failed.push_back(std::string(name) + " " + std::string(verify::to_string(verdict)));
    }
  };
  add("structure", v.structure.verdict);
  if (v.lmi) add("lmi", v.lmi->verdict);
  add("assumption3", v.assumption3.verdict);
  if (v.detectability) add("detectability", v.detectability->verdict);
  if (v.alpha) add("alpha", v.alpha->verdict);
  if (v.simulation) add("simulation", v.simulation->verdict);
  if (v.identifiability) add("identifiability", v.identifiability->verdict);
  std::string s;
  for (std::size_t i = 0; i < failed.size(); ++i) s += (i ? ", " : "") + failed[i];
  return s.empty() ? "none" : s;
}

// The constants of (27) at x: the free nu takes half of the margin t (M + (t/2) I <= 0 remains).
verify::LmiConstants constants_at(const MarginProblem& problem, const verify::FreeMultipliers& free,
                                  const Eigen::VectorXd& x, double margin) {
  verify::LmiConstants c = problem.constants(x);
  if (free.nu) c.nu = margin > 0 ? margin / 2 : 0.0;
  return c;
}

DesignPoint design_point(const models::Model& model, const MarginProblem& problem, const verify::FreeMultipliers& free,
                         const verify::LmiConstantSources& sources, const Eigen::VectorXd& x, const Eigen::MatrixXd& Q,
                         double margin, verify::CholeskyBackend backend) {
  DesignPoint d;
  d.margin = margin;
  d.leak = leak_at(model, problem, x, Q);
  d.max_leak = 0;
  for (double l : d.leak) d.max_leak = std::isfinite(l) ? std::max(d.max_leak, l) : l;
  if (margin > 0) {
    const verify::LmiCheck c = verify::check_lmi(problem.system(), problem.K(x), problem.L(x),
                                                 constants_at(problem, free, x, margin), sources, {}, backend);
    d.certified = c.verdict == verify::Verdict::kPass;
    d.certified_margin = c.margin;
  }
  return d;
}

// [synthesis] dead_reckoning: the structure the gains below are built for (every state, A = I).
void require_dead_reckoning_structure(const models::Model& model) {
  const std::string label = model.source.empty() ? model.name : model.source.string();
  const int n = model.n();
  if (static_cast<int>(model.synthesis.dead_reckoning.size()) != n) {
    throw common::InputError(label, "synthesis.dead_reckoning",
                             "expected every state (the paper's structure: x^ is dead reckoning); a partial "
                             "dead-reckoning structure is not supported");
  }
  for (int i = 0; i < n; ++i) {
    if (!model.A.row(i).isApprox(Eigen::RowVectorXd::Unit(n, i), 0.0)) {
      throw common::InputError(label, "synthesis.dead_reckoning",
                               "expected rows of A equal to e_i^T for the dead-reckoned states (A = I), got row " +
                                   std::to_string(i) + " otherwise");
    }
  }
}

// The paper's gains K = k_max I, M = K^-1 L^T = [0; 0.2 (I - A_ft)], and Q as the model fixes it or
// the Q search finds it (its target is not enforced: nothing here is synthesized).
void set_dead_reckoning_gains(const models::Model& model, const models::AugmentedSystem& system, SynthesisReport& r) {
  const int m = model.m(), p = model.p();
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(p, m);
  M.bottomRows(m) = 0.2 * (Eigen::MatrixXd::Identity(m, m) - system.A_ft);
  r.K = r.normalization.k_max * Eigen::MatrixXd::Identity(p, p);
  r.L = (r.K * M).transpose();
  detail::set_q(model, system, r);
}

// (27) at the dead-reckoning gains with the multipliers that give it its best chance (verify's
// search), and their leak; fills r.certificate, r.constants, r.detectability, r.dead_reckoning and
// returns why (27) fails for this structure, with the numbers.
std::string assess_dead_reckoning(const models::Model& model, const SynthesisOptions& options,
                                  const models::AugmentedSystem& system, SynthesisReport& r) {
  r.certificate = verify::check_lmi(system, r.K, r.L, r.constants, r.sources, r.free, options.verify.backend);
  r.constants = r.certificate->constants;
  const double c1 = verify::lmi_coefficients(r.constants).c1;
  r.detectability = verify::check_detectability(model, system, c1);
  const models::ObserverMatrices om = models::derive_observer_matrices(model, r.K, r.L, r.Q);
  const verify::IdentifiabilityCheck identifiability =
      verify::check_identifiability(model, om.correction_gain, om.attack_gain);
  DesignPoint d;
  d.margin = r.certificate->margin;
  d.certified_margin = r.certificate->margin;
  d.leak = identifiability.projector.leak;
  for (double l : d.leak) d.max_leak = std::max(d.max_leak, l);
  d.certified = r.certificate->verdict == verify::Verdict::kPass;
  r.dead_reckoning = d;
  return "Dead reckoning (every state's row of K^-1 L^T is 0, A = I): G = Aa - M Ca keeps eigenvalue 1 for every gain "
         "(e_i is a left eigenvector of G), so (36), hence (27), needs c1 = nu + epsilon1 rho + epsilon2 beta < 0; "
         "with rho = " + number(r.constants.rho) + ", beta = " + number(r.constants.beta) + " (" +
         verify::to_string(r.sources.rho) + ") c1 = " + number(c1) + ". Best (27) margin at these gains: " +
         number(d.margin) + " (multipliers searched). In exchange the attack cannot hide in x^: leak " +
         number(d.max_leak) + ".";
}

codegen::SynthesisProvenance dead_reckoning_provenance(const SynthesisOptions& options, const SynthesisReport& r) {
  const DesignPoint& d = *r.dead_reckoning;
  codegen::SynthesisProvenance provenance;
  provenance.solver = to_string(options.solver);  // the emitter knows only the solvers; nothing was solved
  provenance.scalar = verify::to_string(options.scalar);
  provenance.certified = d.certified;
  // Written certified only when every verify check passes on it, (32) among them (below).
  provenance.theorem2_holds = provenance.alpha_condition_holds = d.certified;
  if (!d.certified) provenance.not_certified_reason =
      "dead-reckoning gains ([synthesis] dead_reckoning, written with consent): (27) " +
      std::string(d.certified ? "certified at margin " + number(d.margin) + ", but the gains were not synthesized"
                              : "cannot hold for them (forced c1 < 0)") +
      ", no solve; leak " + number(d.max_leak);
  provenance.margin = d.margin;
  provenance.alpha_min = std::numeric_limits<double>::quiet_NaN();
  detail::record_constants(provenance, r.constants);
  provenance.constant_sources = sources_text(r.constants, r.sources);
  provenance.normalization = "K = " + number(r.normalization.k_max) + " I";
  return provenance;
}

// [synthesis] dead_reckoning (docs/synth.md, "Dead reckoning"): the paper's structure, x^ never
// corrected from the measurement. For a dead-reckoned state i whose row of A is e_i^T, row i of
// G = Aa - M Ca is e_i^T for every M with row i zero, so e_i is a left eigenvector of G at 1, G has a
// right eigenvector v with G v = v, v^T (G^T K G - K) v = 0 and (36), hence (27), needs c1 < 0: with
// valid constants no gain of this structure satisfies (27). The gains are still what the paper runs:
// K = k_max I, M = K^-1 L^T = [0; 0.2 (I - A_ft)] (the paper's 0.1 I on its model, A_ft = 0.5 I).
void synthesize_dead_reckoning(const models::Model& model, const SynthesisOptions& options,
                               const MarginProblem& problem, SynthesisReport& r) {
  require_dead_reckoning_structure(model);
  const models::AugmentedSystem& system = problem.system();
  set_dead_reckoning_gains(model, system, r);
  const std::string why = assess_dead_reckoning(model, options, system, r);
  const DesignPoint& d = *r.dead_reckoning;
  // The certificate decides, not the argument above (which assumes valid constants): certified
  // gains are verified and written like any others, uncertified ones only with consent.
  if (!d.certified && !options.accept_dead_reckoning) {
    r.outcome = SynthesisOutcome::kInfeasible;
    r.summary = "LMI (27) is infeasible for dead-reckoning gains (the paper's structure)";
    r.explanation = why + "\nWith " + std::string(kAcceptDeadReckoning) + " they are written marked NOT CERTIFIED.";
    r.options = {kAcceptDeadReckoning};
    return;
  }
  codegen::GainsProvenance gains_provenance;
  gains_provenance.synthesis = dead_reckoning_provenance(options, r);
  codegen::EmittedGains output = codegen::render_gains(model, r.K, r.L, r.Q, gains_provenance);
  const models::GainsRecord record = models::parse_gains_record(output.record_text, output.record_filename, model);
  verify::VerifyOptions verify_options = options.verify;
  verify_options.scalar = options.scalar;
  r.verification = verify::verify_gains(model, record, verify_options, r.assumption3);  // check 3 ran in step 1
  if (d.certified) {
    if (r.verification->verdict == verify::Verdict::kPass) {
      r.emitted = std::move(output);
      r.outcome = SynthesisOutcome::kCertified;
      r.summary = "dead-reckoning gains: (27) certified (margin " + number(d.margin) + "), every verify check passed, leak " +
                  number(d.max_leak);
    } else {
      r.outcome = SynthesisOutcome::kCheckFailed;
      r.summary = "dead-reckoning gains: a verify check failed: " + failed_checks(*r.verification);
    }
    return;
  }
  r.emitted = std::move(output);
  r.outcome = SynthesisOutcome::kNotCertified;
  r.summary = "written NOT CERTIFIED: dead-reckoning gains (" + std::string(kAcceptDeadReckoning) + "), leak " +
              number(d.max_leak);
  r.options = {kAcceptDeadReckoning};
  r.explanation = why + "\nFailed checks: " + failed_checks(*r.verification) + ".";
}

// ---- the pipeline of synthesize(), step by step (docs/synth.md, "What synth does") -------------

// 1. The constants of Assumption 3: declared ones checked, "auto" ones derived; the margin problem
//    of (27) built on them (and rendered in SDPA format when asked).
MarginProblem margin_problem_with_constants(const models::Model& model, const SynthesisOptions& options,
                                            const models::AugmentedSystem& system, const std::string& label,
                                            SynthesisReport& r) {
  r.assumption3 = verify::check_assumption3(model, options.verify.assumption3);
  const ConstantChoice choice = choose_constants(model, r.assumption3);
  r.constants = choice.values;
  r.sources = choice.sources;
  r.free = choice.free;
  r.normalization = normalization_of(model);
  MarginProblem problem(system, choice.values, choice.free, r.normalization);
  r.variables = problem.size();
  if (options.export_sdpa) {
    r.sdpa = sdpa_text(problem, "spoofguard-synth margin problem of LMI (27) for model " + model.name + " (" +
                                    label + ", sha256 " + model.source_sha256 + "); " +
                                    sources_text(choice.values, choice.sources));
  }
  return problem;
}

void refuse_invalid_constants(SynthesisReport& r) {
  r.outcome = SynthesisOutcome::kInvalidConstants;
  r.summary = "a declared constant of Assumption 3 is invalid for this model";
  r.explanation = r.assumption3.reason +
                  "\n(27) built on it would certify nothing. Declare valid constants, or write \"auto\"; with " +
                  std::string(kTrustDeclaredConstants) + " the gains are written marked NOT CERTIFIED.";
  r.options = {kTrustDeclaredConstants};
}

// 2. The margin problem of (27) solved and its K, L certified by verify. False when the run stops
//    here: an unconverged solve (it decides nothing) or no certified margin (infeasible, explained).
bool solve_and_certify(const models::Model& model, const SynthesisOptions& options, const MarginProblem& problem,
                       const models::AugmentedSystem& system, SynthesisReport& r) {
  r.solution = solve_margin(problem, options.solver, options.solver_options);
  const MarginSolution& sol = *r.solution;
  r.solver_margin = sol.margin;
  r.K = problem.K(sol.x);
  r.L = problem.L(sol.x);
  r.constants = constants_at(problem, r.free, sol.x, sol.margin);
  r.detectability = verify::check_detectability(model, system, verify::lmi_coefficients(r.constants).c1);
  if (sol.margin > 0 && std::isfinite(sol.margin)) {
    r.certificate = verify::check_lmi(system, r.K, r.L, r.constants, r.sources, {}, options.verify.backend);
  }
  if (r.certificate && r.certificate->verdict == verify::Verdict::kPass) return true;
  const bool mode_decides = r.detectability && !r.detectability->modes.empty();
  if (sol.status != SolveStatus::kConverged && !mode_decides) {
    // An unconverged solve decides nothing: its margin is not the optimum.
    r.outcome = SynthesisOutcome::kSolverFailed;
    r.summary = "numerical trouble: " + to_string(sol.solver) + " stopped with " + sol.solver_status + " (" +
                to_string(sol.status) + ") at margin t = " + number(sol.margin) +
                ", which decides nothing about feasibility";
    r.explanation = "Check the [synthesis] normalization (k_min, k_max, the multiplier box) for extreme values, "
                    "or try the other solver (" + std::string(kSolver) + "); " + kExportSdpa +
                    " gives the problem to an SDP solver.";
    r.options = {kSolver, kExportSdpa};
    return false;
  }
  r.outcome = SynthesisOutcome::kInfeasible;
  explain_infeasible(r);
  return false;
}

// 3. Q: fixed by the model file, or the diagonal Q that reaches the attack contraction target (26).
//    False when none does.
bool choose_q(const models::Model& model, const models::AugmentedSystem& system, SynthesisReport& r) {
  detail::set_q(model, system, r);
  if (r.q_fixed || r.q_search->target_met) return true;
  r.outcome = SynthesisOutcome::kQTargetMissed;
  r.summary = "no diagonal Q reaches the attack contraction target";
  r.explanation = "The best diagonal Q found gives rho(I - Phi_a^T Xi Phi_a) = " +
                  number(r.q_search->contraction) + " > target " + number(r.q_search->target) +
                  " ([synthesis] attack_contraction). Raise the target, or fix Q in the model file.";
  return false;
}

// 3b. The leak of the margin-optimal design, and the trade-off sweep (docs/synth.md, "Objectives"):
//     the leak-optimal design at sweep_margins margins t*/N .. t*, each from the margin optimum.
void design_margin_optimum_and_tradeoff(const models::Model& model, const SynthesisOptions& options,
                                        const MarginProblem& problem, SynthesisReport& r) {
  const MarginSolution& sol = *r.solution;
  r.margin_optimal = design_point(model, problem, r.free, r.sources, sol.x, r.Q, sol.margin, options.verify.backend);
  for (int i = 1; i <= options.sweep_margins; ++i) {
    const double target = sol.margin * i / options.sweep_margins;
    const LeakSolution point = i == options.sweep_margins ? LeakSolution{sol.x, r.margin_optimal->max_leak, sol.margin, 0, "the margin optimum"}
                                                          : minimize_leak(model, problem, sol.x, r.Q, target, options.leak_evaluations);
    r.tradeoff.push_back(design_point(model, problem, r.free, r.sources, point.x, r.Q, point.margin, options.verify.backend));
  }
}

// 3c. Objective "leak": the leak-optimal gains that keep the certified margin min_margin become the
//     gains. False when no such gains exist (explained).
bool minimize_leak_keeping_margin(const models::Model& model, const SynthesisOptions& options,
                                  const MarginProblem& problem, const models::AugmentedSystem& system,
                                  SynthesisReport& r) {
  const MarginSolution& sol = *r.solution;
  // min_margin is the certified margin of the record as written (nu = t/2 when free), which is
  // below the search's t (nu = 0): the search target starts at min_margin and is raised until the
  // certificate at the leak-optimal point keeps min_margin (at most kLeakRounds solves, the last
  // at the margin optimum's t).
  // (A free nu = t/2 costs margin, so the margin optimum is not always the most certified point:
  // the loop below decides any min_margin up to t.)
  const double optimum_certified = r.margin_optimal->certified ? r.margin_optimal->certified_margin : 0.0;
  r.min_margin = model.synthesis.min_margin.value_or(optimum_certified / 2);
  if (!(r.min_margin > 0 && r.min_margin <= sol.margin)) {
    r.outcome = SynthesisOutcome::kInfeasible;
    r.objective_refused = true;
    r.summary = "objective leak: [synthesis] min_margin = " + number(r.min_margin) +
                " is above the largest margin of (27), t = " + number(sol.margin) +
                " (a certified margin is at most t)";
    r.explanation = "Lower min_margin, or remove it (default: half the margin-optimal record's certified margin, " +
                    number(optimum_certified / 2) + ").";
    return false;
  }
  constexpr int kLeakRounds = 6;
  double target = r.min_margin;
  for (int round = 1;; ++round) {
    r.leak_search = minimize_leak(model, problem, sol.x, r.Q, target, options.leak_evaluations);
    r.leak_optimal =
        design_point(model, problem, r.free, r.sources, r.leak_search->x, r.Q, r.leak_search->margin, options.verify.backend);
    if (r.leak_optimal->certified && r.leak_optimal->certified_margin >= r.min_margin) break;
    if (round == kLeakRounds || target >= sol.margin) {
      r.outcome = SynthesisOutcome::kInfeasible;
      r.objective_refused = true;
      r.summary = "objective leak: no leak-optimal gains keep the certified margin min_margin = " + number(r.min_margin) +
                  " (best certified " + number(r.leak_optimal->certified_margin) + " at search target t = " +
                  number(target) + ", " + std::to_string(round) + " solves)";
      r.explanation = "The record's nu takes half of t, which costs certified margin; lower min_margin.";
      return false;
    }
    const double short_by = r.leak_optimal->certified ? r.min_margin / r.leak_optimal->certified_margin : 2.0;
    target = std::min(sol.margin, target * std::max(short_by, 1.0) * 1.02);
  }
  const LeakSolution& best = *r.leak_search;
  r.K = problem.K(best.x);
  r.L = problem.L(best.x);
  r.constants = constants_at(problem, r.free, best.x, best.margin);
  r.certificate = verify::check_lmi(system, r.K, r.L, r.constants, r.sources, {}, options.verify.backend);
  return true;
}

// 4a. What the first rendering of the solved gains says about them (verify fills in the rest).
codegen::SynthesisProvenance solved_provenance(const SynthesisOptions& options, bool trusted, const SynthesisReport& r) {
  codegen::SynthesisProvenance provenance;
  provenance.solver = to_string(options.solver);
  provenance.scalar = verify::to_string(options.scalar);
  provenance.certified = !trusted;
  provenance.margin = r.certificate->margin;
  provenance.alpha_min = std::numeric_limits<double>::quiet_NaN();
  detail::record_constants(provenance, r.constants);
  provenance.constant_sources = sources_text(r.constants, r.sources);
  if (r.assumption3.verdict == verify::Verdict::kNotChecked) {
    // Generic model: f is unknown, so the certificate holds for f satisfying the declared constants.
    provenance.constant_sources += "; Assumption 3 not checked (f unknown): certified for any f that "
                                   "satisfies the declared rho, beta, eta";
  }
  provenance.normalization = number(r.normalization.k_min) + " I <= K <= " + number(r.normalization.k_max) + " I";
  provenance.certified_by = r.required_certificate == models::SynthesisCertificate::kBoth
                                ? "Theorem 2 ((27), (32)) for the printed (22) and Theorem R (docs/math.md 10) for the realizable (22)"
                                : "Theorem 2 ((27), (32)) for the printed (22); not Theorem R";
  return provenance;
}

SynthesisOutcome outcome_of(const verify::VerificationReport& v, bool trusted) {
  const bool passed = v.verdict == verify::Verdict::kPass;
  const bool lmi_certified = v.lmi && v.lmi->verdict == verify::Verdict::kPass;
  if (passed && !trusted) return SynthesisOutcome::kCertified;
  if (trusted && lmi_certified) return SynthesisOutcome::kNotCertified;
  return SynthesisOutcome::kCheckFailed;
}

void summarize_outcome(const verify::VerificationReport& v, SynthesisReport& r) {
  switch (r.outcome) {
    case SynthesisOutcome::kCertified:
      r.summary = "every verify check passed on the record";
      break;
    case SynthesisOutcome::kNotCertified:
      r.summary = "written NOT CERTIFIED: declared constants trusted (" + std::string(kTrustDeclaredConstants) + ")";
      r.options = {kTrustDeclaredConstants};
      r.explanation = "(27) holds with the declared constants, but verify finds them invalid for this model: " +
                      r.assumption3.reason + "\nFailed checks: " + failed_checks(v) + ".";
      break;
    default:
      r.summary = "a verify check failed on the synthesized gains: " + failed_checks(v);
      r.explanation = "The gains satisfy (27) with a certified margin, but verify rejects them (" + failed_checks(v) +
                      "); nothing is written. The verify section of the report says why.";
      break;
  }
}

// 4. Render, read the record back exactly as it would be written, and verify it; the final
//    rendering carries the numbers verify found.
void render_and_verify(const models::Model& model, const SynthesisOptions& options, bool trusted, SynthesisReport& r) {
  codegen::SynthesisProvenance provenance = solved_provenance(options, trusted, r);
  codegen::GainsProvenance gains_provenance;
  gains_provenance.synthesis = provenance;
  const codegen::EmittedGains draft = codegen::render_gains(model, r.K, r.L, r.Q, gains_provenance);
  const models::GainsRecord record = models::parse_gains_record(draft.record_text, draft.record_filename, model);
  verify::VerifyOptions verify_options = options.verify;
  verify_options.scalar = options.scalar;
  verify_options.certificate =
      r.required_certificate == models::SynthesisCertificate::kBoth ? verify::Certificate::kBoth : verify::Certificate::kPaper;
  r.verification = verify::verify_gains(model, record, verify_options, r.assumption3);  // check 3 ran in step 1
  const verify::VerificationReport& v = *r.verification;
  r.realizable = v.realizable;
  r.outcome = outcome_of(v, trusted);
  // Objective leak: the margin asked for is the one verify certifies on the record as written.
  const bool margin_kept = r.objective != models::SynthesisObjective::kLeak || (v.lmi && v.lmi->margin >= r.min_margin);
  if (!margin_kept) {
    r.outcome = SynthesisOutcome::kCheckFailed;
    r.objective_refused = true;
    r.summary = "objective leak: verify certifies the record at margin " + number(v.lmi ? v.lmi->margin : 0.0) +
                ", below [synthesis] min_margin = " + number(r.min_margin);
    r.explanation = "The record as written (" + std::string(verify::to_string(v.scalar)) +
                    ") loses margin to rounding; nothing is written. Lower min_margin.";
    return;
  }
  // The final rendering carries the numbers verify found; the gains must read back identical.
  provenance.certified = r.outcome == SynthesisOutcome::kCertified;
  if (v.lmi) provenance.margin = v.lmi->margin;
  if (v.alpha) provenance.alpha_min = v.alpha->alpha_min;
  provenance.theorem2_holds = v.lmi && v.lmi->verdict == verify::Verdict::kPass &&
                              v.assumption3.verdict != verify::Verdict::kFail &&
                              v.assumption3.verdict != verify::Verdict::kInconclusive;
  provenance.alpha_condition_holds = v.alpha && v.alpha->verdict == verify::Verdict::kPass;
  provenance.theorem_r_holds = v.realizable && v.realizable->verdict == verify::Verdict::kPass;
  const std::string certified_margin = "(27) margin on the record " + number(v.lmi ? v.lmi->margin : 0.0);
  provenance.objective = r.objective == models::SynthesisObjective::kLeak
                             ? "leak (the smallest largest leak, " + number(r.leak_optimal->max_leak) +
                                   ", with the (27) margin >= min_margin = " + number(r.min_margin) + "); " + certified_margin
                             : "margin (the largest margin of (27)); " + certified_margin;
  if (!provenance.certified) {
    provenance.not_certified_reason =
        trusted ? "declared Assumption-3 constants that verify finds invalid were trusted (" +
                      r.assumption3.reason + "); verify failed: " + failed_checks(v)
                : "verify failed: " + failed_checks(v);
  }
  gains_provenance.synthesis = provenance;
  codegen::EmittedGains final_output = codegen::render_gains(model, r.K, r.L, r.Q, gains_provenance);
  detail::require_same_numbers(model, record, final_output, "synth/synthesis");
  r.emitted = std::move(final_output);
  summarize_outcome(v, r);
}

// Steps 1-4; each stops the run when it decides the outcome (r says which and why).
void run_synthesis(const models::Model& model, const SynthesisOptions& options, SynthesisReport& r) {
  const std::string label = model.source.empty() ? model.name : model.source.string();
  if (model.m() == 0 || model.q() == 0) {
    throw common::InputError(label, "sensors", "expected at least one output and one attack channel");
  }
  const models::AugmentedSystem system = models::augment(model);
  const MarginProblem problem = margin_problem_with_constants(model, options, system, label, r);
  const bool trusted = r.assumption3.verdict == verify::Verdict::kFail;
  if (trusted && !options.trust_declared_constants) {
    refuse_invalid_constants(r);
    return;
  }
  if (r.required_certificate == models::SynthesisCertificate::kRealizable) {
    detail::synthesize_realizable(model, options, r);  // Theorem R only: (27) dropped
    return;
  }
  if (!model.synthesis.dead_reckoning.empty()) {
    synthesize_dead_reckoning(model, options, problem, r);
    return;
  }
  if (!solve_and_certify(model, options, problem, system, r)) return;
  if (!choose_q(model, system, r)) return;
  r.objective = model.synthesis.objective;
  design_margin_optimum_and_tradeoff(model, options, problem, r);
  if (r.objective == models::SynthesisObjective::kLeak && !minimize_leak_keeping_margin(model, options, problem, system, r)) {
    return;
  }
  render_and_verify(model, options, trusted, r);
}

}  // namespace

models::SynthesisCertificate SynthesisOptions::certificate_for(const models::Model& model) const {
  return certificate.value_or(model.synthesis.certificate);
}

void SynthesisOptions::validate() const {
  if (sweep_margins != 0 && !(sweep_margins >= 2 && sweep_margins <= kMaxSweepMargins)) {
    throw common::InvalidOption("SynthesisOptions::sweep_margins",
                                "expected 0 (no sweep) or a number of margins in [2, " +
                                    std::to_string(kMaxSweepMargins) + "], got " + std::to_string(sweep_margins));
  }
  if (!(leak_evaluations >= 1 && leak_evaluations <= kMaxLeakEvaluations)) {
    throw common::InvalidOption("SynthesisOptions::leak_evaluations",
                                "expected a number of COBYLA evaluations in [1, " +
                                    std::to_string(kMaxLeakEvaluations) + "], got " + std::to_string(leak_evaluations));
  }
  if (!(advice.max_trials >= 1 && advice.max_trials <= AdviceOptions::kMaxTrials)) {
    throw common::InvalidOption("SynthesisOptions::advice.max_trials", "expected a number of trials in [1, " +
                                                                  std::to_string(AdviceOptions::kMaxTrials) + "], got " +
                                                                  std::to_string(advice.max_trials));
  }
  if (!(advice.max_seconds > 0) || !std::isfinite(advice.max_seconds)) {
    throw common::InvalidOption("SynthesisOptions::advice.max_seconds", "expected a finite number of seconds > 0, got " +
                                                                   common::text::exact(advice.max_seconds));
  }
  solver_options.validate();  // the solver's own options, up front too (solve_margin checks them only when reached)
}

void SynthesisOptions::validate(const models::Model& model) const {
  validate();
  const std::string label = model.source.empty() ? model.name : model.source.string();
  // --certificate realizable over a file whose min_margin is a (27) margin: a Theorem R margin
  // 1 - rate is below 1 (the reader refuses it when the file itself says "realizable").
  if (certificate_for(model) == models::SynthesisCertificate::kRealizable && model.synthesis.min_margin &&
      !(*model.synthesis.min_margin < 1)) {
    throw common::InputError(label, "synthesis.min_margin",
                             "expected < 1 under certificate \"realizable\" (a Theorem R margin 1 - rate), got " +
                                 number(*model.synthesis.min_margin));
  }
  // Under "paper" and "both" dead-reckoning gains are fixed; under "realizable" the rows not listed
  // are searched, so the sweep and the leak objective apply (docs/synth.md, "Certificates").
  if (certificate_for(model) == models::SynthesisCertificate::kRealizable || model.synthesis.dead_reckoning.empty()) {
    return;
  }
  if (sweep_margins > 0) {
    throw common::InvalidOption("SynthesisOptions::sweep_margins",
                                "expected a model without [synthesis] dead_reckoning (dead-reckoning gains are fixed, "
                                "there is no margin to sweep) or certificate \"realizable\"");
  }
  // --certificate paper or both over a model that asks for dead reckoning with the leak objective
  // (which its reader accepts only with certificate = "realizable"): the model file is the bad input.
  if (model.synthesis.objective == models::SynthesisObjective::kLeak) {
    throw common::InputError(label, "synthesis.dead_reckoning",
                             "expected no objective = \"leak\" with it under certificate \"paper\" or \"both\" "
                             "(dead-reckoning gains are fixed, there is no leak to minimize), got objective = "
                             "\"leak\"");
  }
}

std::string to_string(SynthesisOutcome outcome) {
  switch (outcome) {
    case SynthesisOutcome::kCertified: return "certified";
    case SynthesisOutcome::kNotCertified: return "not_certified";
    case SynthesisOutcome::kInvalidConstants: return "invalid_constants";
    case SynthesisOutcome::kInfeasible: return "infeasible";
    case SynthesisOutcome::kQTargetMissed: return "q_target_missed";
    case SynthesisOutcome::kSolverFailed: return "solver_failed";
    case SynthesisOutcome::kCheckFailed: break;
  }
  return "check_failed";
}

bool writes_output(SynthesisOutcome outcome) {
  return outcome == SynthesisOutcome::kCertified || outcome == SynthesisOutcome::kNotCertified;
}

MarginProblem margin_problem_for(const models::Model& model, const verify::Assumption3Check& assumption3) {
  const ConstantChoice c = choose_constants(model, assumption3);
  return MarginProblem(models::augment(model), c.values, c.free, normalization_of(model));
}

SynthesisReport synthesize(const models::Model& model, const SynthesisOptions& options) {
  options.validate(model);
  const auto started = std::chrono::steady_clock::now();
  SynthesisReport r;
  r.model_name = model.name;
  r.model_file = model.source;
  r.model_sha256 = model.source_sha256;
  r.solver = options.solver;
  r.scalar = options.scalar;
  r.trust_declared_constants = options.trust_declared_constants;
  r.required_certificate = options.certificate_for(model);
  run_synthesis(model, options, r);
  if (options.advice.search && advice_applies(r)) r.advice = advise(model, options);
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return r;
}

}  // namespace spoofguard::synth
