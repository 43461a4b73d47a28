// Realizable synthesis (realizable_synthesis.hpp; docs/synth.md, "Certificates"; docs/math.md 10).
#include "realizable_synthesis.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <nlopt.hpp>
#include <string>
#include <vector>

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

// The free entries of M: the rows not dead-reckoned (the filter rows always). When the model has
// trusted channels (rows of Phi zero), the corrected states' rows and the trusted channels' filter
// rows read the trusted channels only: an attack then never reaches a corrected state, so for
// car_like no heading error, no Delta f, and nothing of it ends in x^ (leak 0, docs/math.md 10.6).
struct Parametrization {
  int p = 0, m = 0;
  std::vector<std::pair<int, int>> entries;
  MatrixXd matrix(const std::vector<double>& x) const {
    MatrixXd M = MatrixXd::Zero(p, m);
    for (std::size_t k = 0; k < entries.size(); ++k) M(entries[k].first, entries[k].second) = x[k];
    return M;
  }
};

struct Objective {
  const models::Model& model;
  const Parametrization& parametrization;
  const MatrixXd& attack_gain;
  int evaluations = 0;
  double operator()(const std::vector<double>& x) {
    ++evaluations;
    double radius = 0;
    for (const MatrixXd& J : verify::quotient_vertex_matrices(model, parametrization.matrix(x), attack_gain)) {
      radius = std::max(radius, Eigen::EigenSolver<MatrixXd>(J, false).eigenvalues().cwiseAbs().maxCoeff());
    }
    return std::isfinite(radius) ? radius : std::numeric_limits<double>::max();
  }
  static double callback(const std::vector<double>& x, std::vector<double>&, void* data) {
    return (*static_cast<Objective*>(data))(x);
  }
};

// The start: the dead-reckoning structure, each corrected state pulled towards its measurement by a
// quarter of C^+, the filter rows 0.2 (I - A_ft) (the paper's structure where it applies).
std::vector<double> start(const models::Model& model, const Parametrization& parametrization) {
  const models::AugmentedSystem system = models::augment(model);
  MatrixXd M0(model.p(), model.m());
  M0.topRows(model.n()) = 0.25 * model.C.completeOrthogonalDecomposition().pseudoInverse();
  M0.bottomRows(model.m()) = 0.2 * (MatrixXd::Identity(model.m(), model.m()) - system.A_ft);
  std::vector<double> x;
  for (const auto& [i, j] : parametrization.entries) x.push_back(M0(i, j));
  return x;
}

}  // namespace

void synthesize_realizable(const models::Model& model, const SynthesisOptions& options, SynthesisReport& r) {
  const models::AugmentedSystem system = models::augment(model);
  if (model.synthesis.Q) {
    r.Q = *model.synthesis.Q;
    r.q_fixed = true;
  } else {
    r.q_search = search_q(system, model.synthesis.attack_contraction);
    r.Q = r.q_search->Q;
  }
  const int p = model.p(), m = model.m();
  const MatrixXd attack_gain =
      models::derive_observer_matrices(model, MatrixXd::Identity(p, p), MatrixXd::Zero(m, p), r.Q).attack_gain;
  Parametrization parametrization;
  parametrization.p = p;
  parametrization.m = m;
  const std::vector<int>& fixed = model.synthesis.dead_reckoning;
  std::vector<bool> trusted(static_cast<std::size_t>(m));
  bool any_trusted = false;
  for (int j = 0; j < m; ++j) {
    trusted[static_cast<std::size_t>(j)] = model.Phi.row(j).cwiseAbs().maxCoeff() == 0.0;
    any_trusted = any_trusted || trusted[static_cast<std::size_t>(j)];
  }
  const int n = model.n();
  for (int i = 0; i < p; ++i) {
    if (std::find(fixed.begin(), fixed.end(), i) != fixed.end()) continue;
    const bool reads_trusted_only = any_trusted && (i < n || trusted[static_cast<std::size_t>(i - n)]);
    for (int j = 0; j < m; ++j) {
      if (!reads_trusted_only || trusted[static_cast<std::size_t>(j)]) parametrization.entries.emplace_back(i, j);
    }
  }
  std::vector<double> x = start(model, parametrization);
  Objective objective{model, parametrization, attack_gain};
  nlopt::opt opt(nlopt::LN_NELDERMEAD, static_cast<unsigned>(x.size()));
  opt.set_min_objective(&Objective::callback, &objective);
  opt.set_maxeval(kEvaluations);
  opt.set_xtol_rel(1e-8);
  opt.set_ftol_abs(1e-10);
  opt.set_initial_step(kInitialStep);
  double radius = std::numeric_limits<double>::max();
  try {
    opt.optimize(x, radius);
  } catch (const std::exception&) {  // NLopt's roundoff-limited stop keeps the best point in x
    radius = objective(x);
  }
  const MatrixXd M = parametrization.matrix(x);
  r.K = MatrixXd::Identity(p, p);
  r.L = M.transpose();

  // The record carries (27)'s constants too (verify reads them back): rho, beta, eta as synth chose
  // them, and the multipliers that give (27) its best chance at these gains (verify's search), so
  // that the record's (27) report shows what Theorem 2 says of them.
  const verify::LmiCheck lmi = verify::check_lmi(system, r.K, r.L, r.constants, r.sources, r.free, options.verify.backend);
  r.constants = lmi.constants;
  codegen::SynthesisProvenance provenance;
  provenance.epsilon1 = r.constants.epsilon1;
  provenance.epsilon2 = r.constants.epsilon2;
  provenance.nu = r.constants.nu;
  provenance.rho = r.constants.rho;
  provenance.beta = r.constants.beta;
  provenance.eta = r.constants.eta;
  provenance.solver = "nlopt";  // Nelder-Mead on the quotient's spectral radius; verify's SDP certifies
  provenance.scalar = verify::to_string(options.scalar);
  provenance.certified = false;
  provenance.not_certified_reason = "not yet verified";
  provenance.margin = lmi.margin;
  provenance.alpha_min = std::numeric_limits<double>::quiet_NaN();
  provenance.normalization = "K = I (Theorem R does not use K), L = M^T";
  provenance.certified_by = kCertifiedBy;
  codegen::GainsProvenance gains_provenance;
  gains_provenance.synthesis = provenance;
  const codegen::EmittedGains draft = codegen::render_gains(model, r.K, r.L, r.Q, gains_provenance);
  const models::GainsRecord record = models::parse_gains_record(draft.record_text, draft.record_filename, model);
  verify::VerifyOptions verify_options = options.verify;
  verify_options.scalar = options.scalar;
  verify_options.certificate = verify::Certificate::kRealizable;
  r.verification = verify::verify_gains(model, record, verify_options, r.assumption3);  // check 3 ran in step 1
  r.realizable = r.verification->realizable;
  const bool certified = r.verification->verdict == verify::Verdict::kPass;
  const std::string found = "quotient spectral radius " + number(radius) + " after " +
                            std::to_string(objective.evaluations) + " evaluations";
  if (!certified) {
    r.outcome = SynthesisOutcome::kCheckFailed;
    r.summary = "no gains certified by Theorem R were found (" + found + ")";
    r.explanation = r.realizable ? r.realizable->reason : std::string("check realizable did not run");
    return;
  }
  provenance.certified = true;
  provenance.theorem_r_holds = true;  // the verdict above passes only with check realizable
  provenance.not_certified_reason.clear();
  gains_provenance.synthesis = provenance;
  codegen::EmittedGains output = codegen::render_gains(model, r.K, r.L, r.Q, gains_provenance);
  r.emitted = std::move(output);
  r.outcome = SynthesisOutcome::kCertified;
  r.summary = "certified by Theorem R: rate " + number(r.realizable->rate) + ", margin " +
              number(r.realizable->margin) + ", dim N " + std::to_string(r.realizable->neutral_dimension) + " (" +
              found + ")";
}

}  // namespace spoofguard::synth::detail
