// Realizable synthesis (realizable_synthesis.hpp; docs/synth.md, "Certificates"; docs/math.md 10).
#include "realizable_synthesis.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <nlopt.hpp>
#include <optional>
#include <string>
#include <vector>

#include "nlopt_guard.hpp"
#include "realizable_objectives.hpp"
#include "synthesized_record.hpp"
#include "spoofguard/common/number_text.hpp"
#include "spoofguard/models/gains_record.hpp"
#include "spoofguard/synth/q_search.hpp"
#include "spoofguard/verify/realizable.hpp"

namespace spoofguard::synth::detail {
namespace {

using Eigen::MatrixXd;
using common::text::number;

constexpr int kEvaluations = 2000;    // Nelder-Mead budget: a few ms per hundred evaluations
constexpr double kInitialStep = 0.05;
// The theorems a realizable record is certified by (header and record provenance).
constexpr const char* kCertifiedBy = "Theorem R (docs/math.md 10) for the realizable (22); not Theorem 2";

struct Objective {
  const models::Model& model;
  const RealizableDesignSpace& parametrization;
  const MatrixXd& attack_gain;
  verify::QuotientGeometry geometry;  // of the model, once per search
  int evaluations = 0;
  CallbackGuard guard;  // what the objective throws reaches the caller (nlopt_guard.hpp)
  double operator()(const std::vector<double>& x) {
    ++evaluations;
    const double radius = quotient_radius(model, geometry, parametrization.matrix(x), attack_gain);
    return std::isfinite(radius) ? radius : std::numeric_limits<double>::max();
  }
  static double callback(const std::vector<double>& x, std::vector<double>&, void* data) {
    auto* objective = static_cast<Objective*>(data);
    return objective->guard([&] { return (*objective)(x); });
  }
};

// Rows i of M that a search moves: those not dead-reckoned.
bool is_dead_reckoned(const models::Model& model, int row) {
  const std::vector<int>& fixed = model.synthesis.dead_reckoning;
  return std::find(fixed.begin(), fixed.end(), row) != fixed.end();
}

// What the record's provenance says before verify has decided, and after (certified).
codegen::SynthesisProvenance realizable_provenance(const SynthesisOptions& options, const verify::LmiCheck& lmi,
                                                   const std::string& objective, const verify::LmiConstants& constants) {
  codegen::SynthesisProvenance provenance;
  record_constants(provenance, constants);
  provenance.solver = "nlopt";  // Nelder-Mead on the quotient's spectral radius; verify's SDP certifies
  provenance.scalar = verify::to_string(options.scalar);
  provenance.certified = false;
  provenance.not_certified_reason = "not yet verified";
  provenance.margin = lmi.margin;
  provenance.alpha_min = std::numeric_limits<double>::quiet_NaN();
  provenance.normalization = "K = I (Theorem R does not use K), L = M^T";
  provenance.certified_by = kCertifiedBy;
  provenance.objective = objective;
  return provenance;
}

// What the provenance says of the objective, with the margin verify certified on the record.
std::string realizable_objective_text(const SynthesisReport& r, const RealizableRecord& record) {
  const std::string certified = "certified Theorem R margin 1 - rate = " + number(record.theorem_r_margin());
  if (r.objective != models::SynthesisObjective::kLeak) {
    return "margin (the larger certified Theorem R margin of the structured search's point and the search over "
           "every entry from it; written: " + record.search + "); " + certified;
  }
  return "leak (the smallest largest leak, " + number(r.leak_optimal->max_leak) +
         ", with Theorem R margin 1 - rate >= min_margin = " + number(r.min_margin) + "); " + certified;
}

// A check of verify failed or was inconclusive (the way verify's verdict counts it).
bool blocks(verify::Verdict verdict) { return verdict == verify::Verdict::kFail || verdict == verify::Verdict::kInconclusive; }

}  // namespace

MatrixXd RealizableDesignSpace::matrix(const std::vector<double>& x) const {
  MatrixXd M = MatrixXd::Zero(p, m);
  for (std::size_t k = 0; k < entries.size(); ++k) M(entries[k].first, entries[k].second) = x[k];
  return M;
}

std::vector<double> RealizableDesignSpace::coordinates(const MatrixXd& M) const {
  std::vector<double> x;
  for (const auto& [i, j] : entries) x.push_back(M(i, j));
  return x;
}

// The free entries of M in the structured space: the rows not dead-reckoned (the filter rows always).
// When the model has trusted channels (rows of Phi zero), the corrected states' rows and the trusted channels' filter
// rows read the trusted channels only: an attack then never reaches a corrected state, so for
// car_like no heading error, no Delta f, and nothing of it ends in x^ (leak 0, docs/math.md 10.6).
RealizableDesignSpace structured_design_space(const models::Model& model) {
  RealizableDesignSpace parametrization;
  const int p = model.p(), m = model.m(), n = model.n();
  parametrization.p = p;
  parametrization.m = m;
  std::vector<bool> trusted(static_cast<std::size_t>(m));
  bool any_trusted = false;
  for (int j = 0; j < m; ++j) {
    trusted[static_cast<std::size_t>(j)] = model.Phi.row(j).cwiseAbs().maxCoeff() == 0.0;
    any_trusted = any_trusted || trusted[static_cast<std::size_t>(j)];
  }
  for (int i = 0; i < p; ++i) {
    if (is_dead_reckoned(model, i)) continue;
    const bool reads_trusted_only = any_trusted && (i < n || trusted[static_cast<std::size_t>(i - n)]);
    for (int j = 0; j < m; ++j) {
      if (!reads_trusted_only || trusted[static_cast<std::size_t>(j)]) parametrization.entries.emplace_back(i, j);
    }
  }
  return parametrization;
}

RealizableDesignSpace every_entry_design_space(const models::Model& model) {
  RealizableDesignSpace space;
  space.p = model.p();
  space.m = model.m();
  for (int i = 0; i < space.p; ++i) {
    if (is_dead_reckoned(model, i)) continue;
    for (int j = 0; j < space.m; ++j) space.entries.emplace_back(i, j);
  }
  return space;
}

double quotient_radius(const models::Model& model, const verify::QuotientGeometry& geometry, const MatrixXd& M,
                       const MatrixXd& attack_gain, bool with_center) {
  const std::vector<MatrixXd> vertices = verify::quotient_vertex_matrices(geometry, model, M, attack_gain);
  const auto spectral_radius = [](const MatrixXd& J) {
    return Eigen::EigenSolver<MatrixXd>(J, false).eigenvalues().cwiseAbs().maxCoeff();
  };
  double radius = 0;
  MatrixXd center = MatrixXd::Zero(vertices.front().rows(), vertices.front().cols());
  for (const MatrixXd& J : vertices) {
    radius = std::max(radius, spectral_radius(J));
    center += J / static_cast<double>(vertices.size());
  }
  // J_q is affine in d and the polygon's corners sum to 0: their mean is J_q at D = 0.
  if (with_center) radius = std::max(radius, spectral_radius(center));
  // A declared sampling pattern (docs/math.md 10.9): the periodic pattern's product per step bounds
  // the certified rate from below as the vertices' radius does, so the search holds it too.
  if (geometry.pattern_declared) radius = std::max(radius, verify::periodic_quotient_radius(geometry, M, attack_gain));
  return radius;
}

// The start: the dead-reckoning structure, each corrected state pulled towards its measurement by a
// quarter of C^+, the filter rows 0.2 (I - A_ft) (the paper's structure where it applies).
std::vector<double> structured_start(const models::Model& model, const RealizableDesignSpace& parametrization) {
  const models::AugmentedSystem system = models::augment(model);
  MatrixXd M0(model.p(), model.m());
  M0.topRows(model.n()) = 0.25 * model.C.completeOrthogonalDecomposition().pseudoInverse();
  M0.bottomRows(model.m()) = 0.2 * (MatrixXd::Identity(model.m(), model.m()) - system.A_ft);
  return parametrization.coordinates(M0);
}

RadiusSearch minimize_quotient_radius(const models::Model& model, const RealizableDesignSpace& parametrization,
                                      const MatrixXd& attack_gain, std::vector<double> x) {
  Objective objective{model, parametrization, attack_gain, verify::quotient_geometry(model), 0, {}};
  nlopt::opt opt(nlopt::LN_NELDERMEAD, static_cast<unsigned>(x.size()));
  opt.set_min_objective(&Objective::callback, &objective);
  opt.set_maxeval(kEvaluations);
  opt.set_xtol_rel(1e-8);
  opt.set_ftol_abs(1e-10);
  opt.set_initial_step(kInitialStep);
  double radius = std::numeric_limits<double>::max();
  // A stop on rounding keeps NLopt's best point in x, and its radius is measured again.
  if (!optimize_guarded(opt, x, radius, objective.guard)) radius = objective(x);
  return RadiusSearch{std::move(x), radius, objective.evaluations};
}

double RealizableRecord::theorem_r_margin() const {
  return certified() && verified.realizable ? 1.0 - verified.realizable->rate : 0.0;
}

RealizableRecord verify_realizable_record(const models::Model& model, const SynthesisOptions& options,
                                          const MatrixXd& M, const std::string& objective, const SynthesisReport& r) {
  RealizableRecord result;
  result.M = M;
  const MatrixXd K = MatrixXd::Identity(model.p(), model.p());
  // The record carries (27)'s constants too (verify reads them back): rho, beta, eta as synth chose
  // them, and the multipliers that give (27) its best chance at these gains (verify's search), so
  // that the record's (27) report shows what Theorem 2 says of them.
  const models::AugmentedSystem system = models::augment(model);
  const verify::LmiCheck lmi =
      verify::check_lmi(system, K, M.transpose(), r.constants, r.sources, r.free, options.verify.backend);
  result.constants = lmi.constants;
  codegen::GainsProvenance gains_provenance;
  gains_provenance.synthesis = realizable_provenance(options, lmi, objective, result.constants);
  result.draft = codegen::render_gains(model, K, M.transpose(), r.Q, gains_provenance);
  const models::GainsRecord record =
      models::parse_gains_record(result.draft.record_text, result.draft.record_filename, model);
  verify::VerifyOptions verify_options = options.verify;
  verify_options.scalar = options.scalar;
  verify_options.certificate = verify::Certificate::kRealizable;
  result.verified = verify::verify_gains(model, record, verify_options, r.assumption3);  // check 3 ran in step 1
  return result;
}

void report_realizable_record(const RealizableRecord& record, SynthesisReport& r) {
  r.K = MatrixXd::Identity(record.M.rows(), record.M.rows());
  r.L = record.M.transpose();
  r.constants = record.constants;
  r.verification = record.verified;
  r.realizable = record.verified.realizable;
}

std::string realizable_refusal_reason(const verify::VerificationReport& v) {
  if (!v.realizable) {
    return "check realizable did not run" + (v.realizable_skipped ? ": " + v.realizable_skipped->reason : std::string());
  }
  if (v.realizable->verdict != verify::Verdict::kPass) return v.realizable->reason;
  std::string failed;
  const auto add = [&failed](const char* name, verify::Verdict verdict) {
    if (blocks(verdict)) failed += (failed.empty() ? "" : ", ") + std::string(name) + " " + std::string(verify::to_string(verdict));
  };
  add("structure", v.structure.verdict);
  add("assumption3", v.assumption3.verdict);
  if (v.identifiability) add("identifiability", v.identifiability->verdict);
  return "check realizable passed, but verify failed with certificate \"realizable\": " +
         (failed.empty() ? "no check it requires failed (verdict " + std::string(verify::to_string(v.verdict)) + ")"
                         : failed);
}

codegen::EmittedGains certified_realizable_output(const models::Model& model, const SynthesisOptions& options,
                                                  const RealizableRecord& record, const std::string& objective,
                                                  const SynthesisReport& r) {
  verify::LmiCheck lmi;
  lmi.margin = record.verified.lmi ? record.verified.lmi->margin : 0.0;
  codegen::SynthesisProvenance provenance = realizable_provenance(options, lmi, objective, record.constants);
  provenance.certified = true;
  provenance.theorem_r_holds = true;  // written only when verify passed with check realizable
  provenance.not_certified_reason.clear();
  codegen::GainsProvenance gains_provenance;
  gains_provenance.synthesis = provenance;
  codegen::EmittedGains output = codegen::render_gains(model, MatrixXd::Identity(model.p(), model.p()),
                                                       record.M.transpose(), r.Q, gains_provenance);
  require_same_numbers(model,
                       models::parse_gains_record(record.draft.record_text, record.draft.record_filename, model),
                       output, "synth/realizable_synthesis");
  return output;
}

void synthesize_realizable(const models::Model& model, const SynthesisOptions& options, SynthesisReport& r) {
  const models::AugmentedSystem system = models::augment(model);
  detail::set_q(model, system, r);
  const int p = model.p(), m = model.m();
  const MatrixXd attack_gain =
      models::derive_observer_matrices(model, MatrixXd::Identity(p, p), MatrixXd::Zero(m, p), r.Q).attack_gain;
  const RealizableDesignSpace space = structured_design_space(model);
  const RadiusSearch search = minimize_quotient_radius(model, space, attack_gain, structured_start(model, space));
  r.objective = model.synthesis.objective;
  const StructuredPoint structured{space.matrix(search.x), "the structured search: quotient spectral radius " +
                                                               number(search.radius) + " after " +
                                                               std::to_string(search.evaluations) + " evaluations"};
  // Every objective continues from the structured point (realizable_objectives.cpp).
  std::optional<RealizableRecord> record = realizable_objectives(model, options, attack_gain, structured, r);
  if (!record) return;  // refused, explained
  report_realizable_record(*record, r);
  if (!record->certified()) {
    r.outcome = SynthesisOutcome::kCheckFailed;
    r.summary = "no gains certified by Theorem R were found (" + record->search + ")";
    r.explanation = realizable_refusal_reason(record->verified);
    return;
  }
  r.emitted = certified_realizable_output(model, options, *record, realizable_objective_text(r, *record), r);
  r.outcome = SynthesisOutcome::kCertified;
  r.summary = "certified by Theorem R: rate " + number(r.realizable->rate) + ", margin " +
              number(r.realizable->margin) + ", dim N " + std::to_string(r.realizable->neutral_dimension) + " (" +
              (r.objective == models::SynthesisObjective::kLeak
                   ? "leak-optimal: largest leak " + number(r.leak_optimal->max_leak) + ", Theorem R margin 1 - rate " +
                         number(1.0 - r.realizable->rate) + " >= min_margin " + number(r.min_margin)
                   : record->search) +
              ")";
}

}  // namespace spoofguard::synth::detail
