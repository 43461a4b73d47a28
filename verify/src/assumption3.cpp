// Assumption 3 of the paper, (13) and (14), and the Lipschitz constant c of (30)-(32): the suprema
// of the three ratios over the operating envelope, searched with NLopt (GN_DIRECT_L, then random
// multistart LN_BOBYQA), compared with the analytic constants of docs/math.md D19-D21, and the
// check of the model's declared constants (docs/verify.md "Assumption 3").
//
// The search treats models::nonlinearity as a black box evaluated at both points of a pair; only
// analytic_constants knows the car-like formulas.
#include "spoofguard/verify/assumption3.hpp"

#include <nlopt.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <exception>
#include <limits>
#include <new>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "spoofguard/common/math_constants.hpp"
#include "spoofguard/common/error.hpp"
#include "spoofguard/common/number_text.hpp"

namespace spoofguard::verify {

namespace {

using common::kPi;
/// Relative tolerance for rounding when a declared constant is compared with the tight one.
constexpr double kRelativeTolerance = 1e-12;
/// How many decades below the searched minimum error the witness refinement goes.
constexpr int kRefineDecades = 6;

/// The three scalar ingredients of (13), (14), (30) at one pair.
struct PairTerms {
  double cross = 0;   ///< z~^T Delta f
  double error2 = 0;  ///< |z~|^2
  double df2 = 0;     ///< |Delta f|^2
  /// Bound on the rounding error of the evaluated Delta f (Euclidean norm): 4 eps |(|f(z)| + |f(z^)|)|,
  /// a few ulps of each value of f, which is what the subtraction of two nearly equal values leaves.
  double df_error = 0;
  double z_tilde_norm() const { return std::sqrt(error2); }
  double df_norm() const { return std::sqrt(df2); }
};

void check_point_shape(const models::Model& model, const Assumption3Point& point) {
  const Eigen::Index p = model.p();
  if (point.z.size() != p || point.z_hat.size() != p) {
    throw common::InternalError("verify/assumption3: a point of model '" + model.name + "' needs z and z^ of size p = " +
                                std::to_string(p) + ", got " + std::to_string(point.z.size()) + " and " +
                                std::to_string(point.z_hat.size()));
  }
}

void require_known_f(const models::Model& model) {
  if (model.kind == models::ModelKind::kGeneric) {
    throw common::InternalError("verify/assumption3: model '" + model.name +
                                "' is kind = \"generic\": its f is unknown to spoofguard, Assumption 3 cannot be searched");
  }
}

/// f_a(z, u) - f_a(z^, u) with f_a = [f(x, u); 0_m] (10): the w-block of f_a is zero by construction.
PairTerms pair_terms(const models::Model& model, const Assumption3Point& point) {
  const Eigen::Index n = model.n();
  const Eigen::VectorXd z_tilde = point.z - point.z_hat;
  Eigen::VectorXd delta_f = Eigen::VectorXd::Zero(model.p());
  const Eigen::VectorXd x = point.z.head(n);
  const Eigen::VectorXd x_hat = point.z_hat.head(n);
  const Eigen::VectorXd f = models::nonlinearity(model, x, point.u);
  const Eigen::VectorXd f_hat = models::nonlinearity(model, x_hat, point.u);
  if (f.size() != n || f_hat.size() != n) {
    throw common::InternalError("verify/assumption3: f of model '" + model.name + "' does not return n = " +
                                std::to_string(n) + " entries");
  }
  delta_f.head(n) = f - f_hat;
  const double eps = std::numeric_limits<double>::epsilon();
  const double df_error = 4 * eps * (f.cwiseAbs() + f_hat.cwiseAbs()).norm();
  return {z_tilde.dot(delta_f), z_tilde.squaredNorm(), delta_f.squaredNorm(), df_error};
}

/// What one search maximizes.
enum class Target {
  kOneSided,      ///< z~^T Delta f / |z~|^2                         (13)
  kInner,         ///< (|Delta f|^2 - eta z~^T Delta f) / |z~|^2     (14)
  kLipschitz,     ///< |Delta f| / |z~|                              (30)
  kRhoViolation,  ///< z~^T Delta f - rho |z~|^2                     (13) violated when > 0
  kBetaViolation, ///< |Delta f|^2 - beta |z~|^2 - eta z~^T Delta f  (14) violated when > 0
};

/// A bound on the rounding error of the violation amounts (kRhoViolation, kBetaViolation) at a point:
/// the propagated error of Delta f plus a few ulps per term. A witness is reported only when its
/// violation exceeds this bound, so it does not rest on rounding.
double rounding_bound(Target target, const PairTerms& t, double eta, double constant, int p) {
  const double eps = std::numeric_limits<double>::epsilon();
  const double ulps = 8 * eps * p;
  const double cross_abs = t.z_tilde_norm() * t.df_norm();
  switch (target) {
    case Target::kRhoViolation:
      return t.z_tilde_norm() * t.df_error + ulps * (cross_abs + std::abs(constant) * t.error2);
    case Target::kBetaViolation:
      return (2 * t.df_norm() + t.df_error) * t.df_error + std::abs(eta) * t.z_tilde_norm() * t.df_error +
             ulps * (t.df2 + std::abs(constant) * t.error2 + std::abs(eta) * cross_abs);
    default: return 0;
  }
}

double target_value(Target target, const PairTerms& t, double eta, double constant) {
  switch (target) {
    case Target::kOneSided: return t.cross / t.error2;
    case Target::kInner: return (t.df2 - eta * t.cross) / t.error2;
    case Target::kLipschitz: return std::sqrt(t.df2 / t.error2);
    case Target::kRhoViolation: return t.cross - constant * t.error2;
    case Target::kBetaViolation: return t.df2 - constant * t.error2 - eta * t.cross;
  }
  return 0;
}

/// The parametrization of the envelope (docs/verify.md): the full parameter vector is
///   [x^ (n) | d (p) | log10 s | v | delta],
/// z^ = [x^; 0_m] (f_a does not depend on w), z~ = s d / |d|_inf (so |z~_i| <= s <= max_state_error),
/// z = z^ + z~, u = [v, delta]. Parameters with an empty range (lb == ub) are held fixed; NLopt sees only
/// the free ones.
struct Layout {
  int n = 0, p = 0;
  double max_error = 0;
  std::vector<double> lb, ub, fixed;  // full vectors
  std::vector<int> free;              // indices of the full vector that NLopt varies
  int log_index() const { return n + p; }
};

Layout make_layout(const models::Model& model, const Assumption3Envelope& envelope, double min_error) {
  Layout layout;
  layout.n = model.n();
  layout.p = model.p();
  layout.max_error = envelope.max_state_error;
  const int size = layout.n + layout.p + 3;
  layout.lb.assign(size, 0.0);
  layout.ub.assign(size, 0.0);
  for (int i = 0; i < layout.n; ++i) {  // any heading: one full turn covers every angle
    layout.lb[i] = -kPi;
    layout.ub[i] = kPi;
  }
  for (int i = 0; i < layout.p; ++i) {
    layout.lb[layout.n + i] = -1.0;
    layout.ub[layout.n + i] = 1.0;
  }
  const double log_hi = std::log10(envelope.max_state_error);
  const double log_lo = std::min(std::log10(min_error), log_hi - 1.0);
  layout.lb[layout.log_index()] = log_lo;
  layout.ub[layout.log_index()] = log_hi;
  layout.lb[layout.log_index() + 1] = 0.0;
  layout.ub[layout.log_index() + 1] = envelope.v_max;
  layout.lb[layout.log_index() + 2] = -envelope.delta_max;
  layout.ub[layout.log_index() + 2] = envelope.delta_max;
  layout.fixed.resize(size);
  for (int i = 0; i < size; ++i) {
    layout.fixed[i] = 0.5 * (layout.lb[i] + layout.ub[i]);
    if (layout.ub[i] > layout.lb[i]) layout.free.push_back(i);
  }
  return layout;
}

std::vector<double> full_vector(const Layout& layout, const double* x) {
  std::vector<double> full = layout.fixed;
  for (std::size_t k = 0; k < layout.free.size(); ++k) {
    const int i = layout.free[k];  // NLopt's internal rescaling can step an ulp past a bound
    full[i] = std::clamp(x[k], layout.lb[i], layout.ub[i]);
  }
  return full;
}

/// Decodes a full parameter vector (the log-magnitude may lie below the searched range: refinement).
Assumption3Point decode_full(const Layout& layout, const std::vector<double>& full) {
  const int n = layout.n, p = layout.p;
  Eigen::VectorXd direction(p);
  for (int i = 0; i < p; ++i) direction(i) = full[n + i];
  double inf_norm = direction.lpNorm<Eigen::Infinity>();
  if (!(inf_norm > 1e-12)) {  // the centre of the box has no direction: use a fixed one
    direction.setOnes();
    inf_norm = 1.0;
  }
  const double s = std::min(std::pow(10.0, full[layout.log_index()]), layout.max_error);
  Assumption3Point point;
  point.z_hat = Eigen::VectorXd::Zero(p);
  for (int i = 0; i < n; ++i) point.z_hat(i) = full[i];
  point.z = point.z_hat + (s / inf_norm) * direction;
  // z~ is evaluated as z - z^ after rounding: keep every component inside the envelope exactly.
  for (int i = 0; i < p; ++i) {
    while (std::abs(point.z(i) - point.z_hat(i)) > layout.max_error) {
      point.z(i) = std::nextafter(point.z(i), point.z_hat(i));
    }
  }
  point.u << full[layout.log_index() + 1], full[layout.log_index() + 2];
  return point;
}

/// The objective handed to NLopt; it remembers the best point itself (so a failed or
/// roundoff-limited run still leaves a usable best point).
struct ConstantsObjective {
  const models::Model* model = nullptr;
  const Layout* layout = nullptr;
  Target target = Target::kOneSided;
  double eta = 0;
  double constant = 0;  ///< rho or beta of the violation targets
  int evaluations = 0;
  double best = -std::numeric_limits<double>::infinity();
  std::vector<double> best_full;
  std::exception_ptr error;

  double evaluate_full(const std::vector<double>& full) {
    ++evaluations;
    const Assumption3Point point = decode_full(*layout, full);
    const PairTerms terms = pair_terms(*model, point);
    double value = terms.error2 > 0 ? target_value(target, terms, eta, constant)
                                    : -std::numeric_limits<double>::infinity();
    // The witness searches maximize the violation that survives rounding.
    value -= rounding_bound(target, terms, eta, constant, layout->p);
    if (!std::isfinite(value)) return -1e300;  // not a usable point (z~ = 0 after rounding, or f not finite)
    if (value > best) {
      best = value;
      best_full = full;
    }
    return value;
  }
};

double nlopt_objective(unsigned dim, const double* x, double* gradient, void* data) {
  auto* objective = static_cast<ConstantsObjective*>(data);
  (void)dim;
  (void)gradient;  // derivative-free algorithms only
  try {
    return objective->evaluate_full(full_vector(*objective->layout, x));
  } catch (...) {
    objective->error = std::current_exception();
    throw nlopt::forced_stop();
  }
}

/// Runs one NLopt optimization; every NLopt exception stays here (the best point is in `objective`).
void run_search(nlopt::opt& opt, std::vector<double>& x, ConstantsObjective& objective) {
  double value = 0;
  try {
    opt.optimize(x, value);
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::exception&) {
    // roundoff_limited, forced_stop, failure: the objective kept the best point seen.
  }
  if (objective.error) std::rethrow_exception(objective.error);
}

std::vector<double> free_bound(const Layout& layout, const std::vector<double>& full) {
  std::vector<double> out;
  out.reserve(layout.free.size());
  for (int i : layout.free) out.push_back(full[i]);
  return out;
}

/// Uniform in [0, 1) from a 64-bit engine, the same on every standard library.
double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

std::vector<double> random_free_point(const Layout& layout, std::mt19937_64& rng) {
  std::vector<double> x;
  x.reserve(layout.free.size());
  for (int i : layout.free) x.push_back(layout.lb[i] + (layout.ub[i] - layout.lb[i]) * uniform01(rng));
  return x;
}

void local_search(ConstantsObjective& objective, std::vector<double> start, int max_evaluations) {
  const Layout& layout = *objective.layout;
  const unsigned dim = static_cast<unsigned>(layout.free.size());
  nlopt::opt local(dim >= 2 ? nlopt::LN_BOBYQA : nlopt::LN_COBYLA, dim);
  local.set_lower_bounds(free_bound(layout, layout.lb));
  local.set_upper_bounds(free_bound(layout, layout.ub));
  local.set_max_objective(nlopt_objective, &objective);
  local.set_maxeval(max_evaluations);
  local.set_xtol_rel(1e-8);
  local.set_ftol_rel(1e-10);
  run_search(local, start, objective);
}

/// The search of one target: the global algorithm, then local refinements from its best point and from
/// random starts. Returns the objective (best value, its full parameter vector, the evaluations).
ConstantsObjective maximize(const models::Model& model, const Layout& layout, Target target, double eta,
                   double constant, const Assumption3SearchOptions& options,
                   const std::vector<std::vector<double>>& extra_starts, int random_starts, bool global) {
  ConstantsObjective objective;
  objective.model = &model;
  objective.layout = &layout;
  objective.target = target;
  objective.eta = eta;
  objective.constant = constant;
  const unsigned dim = static_cast<unsigned>(layout.free.size());
  if (dim == 0) {
    objective.evaluate_full(layout.fixed);
    return objective;
  }
  if (global && options.global_evaluations > 0) {
    nlopt::opt direct(nlopt::GN_DIRECT_L, dim);
    direct.set_lower_bounds(free_bound(layout, layout.lb));
    direct.set_upper_bounds(free_bound(layout, layout.ub));
    direct.set_max_objective(nlopt_objective, &objective);
    direct.set_maxeval(options.global_evaluations);
    std::vector<double> x = free_bound(layout, layout.fixed);
    run_search(direct, x, objective);
  }
  const int local_budget = std::max(options.local_evaluations, 1);
  for (const std::vector<double>& start : extra_starts) local_search(objective, free_bound(layout, start), local_budget);
  if (!objective.best_full.empty()) {
    local_search(objective, free_bound(layout, objective.best_full), local_budget);
  }
  std::mt19937_64 rng(options.seed + static_cast<unsigned>(target) * 7919u);
  for (int k = 0; k < random_starts; ++k) local_search(objective, random_free_point(layout, rng), local_budget);
  if (objective.best_full.empty()) {  // nothing usable was ever evaluated
    throw common::NumericalError("assumption3: no finite value of the ratios was found for model '" + model.name + "'");
  }
  return objective;
}

WorstCase to_worst_case(const ConstantsObjective& objective) {
  WorstCase worst;
  worst.value = objective.best;
  worst.witness = decode_full(*objective.layout, objective.best_full);
  worst.evaluations = objective.evaluations;
  return worst;
}

/// The searches with their full parameter vectors (the witness refinement starts from them).
struct SearchWithParameters {
  Assumption3Search search;
  Layout layout;
  std::vector<double> one_sided_full, inner_full;
};

SearchWithParameters search_with_parameters(const models::Model& model, double eta,
                                            const Assumption3SearchOptions& options) {
  require_known_f(model);
  if (!std::isfinite(eta)) throw common::NumericalError("assumption3: eta is " + common::text::exact(eta) + ", expected a finite number");
  SearchWithParameters out;
  out.layout = make_layout(model, assumption3_envelope(model), options.min_error);
  const int starts = std::max(options.random_starts, 0);
  const ConstantsObjective one_sided = maximize(model, out.layout, Target::kOneSided, eta, 0, options, {}, starts, true);
  const ConstantsObjective inner = maximize(model, out.layout, Target::kInner, eta, 0, options, {}, starts, true);
  const ConstantsObjective lipschitz = maximize(model, out.layout, Target::kLipschitz, eta, 0, options, {}, starts, true);
  out.search.one_sided = to_worst_case(one_sided);
  out.search.inner = to_worst_case(inner);
  out.search.lipschitz = to_worst_case(lipschitz);
  out.search.eta = eta;
  out.one_sided_full = one_sided.best_full;
  out.inner_full = inner.best_full;
  return out;
}

std::string constant_text(double value, int digits = 6) { return common::text::number(value, digits); }

/// A declared value as written in a model file (the shortest text that reads back as the same double),
/// and the tight value with at least 6 digits and as many more as it takes to tell the two apart.
std::pair<std::string, std::string> fmt_pair(double declared, double tight) {
  std::string declared_text = constant_text(declared, 17);
  for (int digits = 6; digits < 17; ++digits) {
    if (common::text::parse(constant_text(declared, digits)) == declared) {
      declared_text = constant_text(declared, digits);
      break;
    }
  }
  int digits = 6;
  while (digits < 17 && declared != tight && constant_text(tight, digits) == declared_text) ++digits;
  return {declared_text, constant_text(tight, digits)};
}

struct Witness {
  Assumption3Point point;
  double violation = 0;
};

/// A point where the declared constant is violated: the worst violation found by local searches from the
/// ratio's best point (and a few random starts); failing that, the ratio's best direction with smaller and
/// smaller error magnitude. nullopt when no point in double precision shows the violation.
std::optional<Witness> find_witness(const models::Model& model, const Layout& layout, Target target, double eta,
                                    double constant, const std::vector<double>& ratio_best,
                                    const Assumption3SearchOptions& options) {
  const auto accept = [&](const Assumption3Point& point) -> std::optional<Witness> {
    const PairTerms terms = pair_terms(model, point);
    if (!(terms.error2 > 0)) return std::nullopt;
    const double amount = target_value(target, terms, eta, constant);
    if (amount > rounding_bound(target, terms, eta, constant, layout.p)) return Witness{point, amount};
    return std::nullopt;
  };
  const ConstantsObjective violation = maximize(model, layout, target, eta, constant, options, {ratio_best},
                                       std::max(options.witness_starts, 0), false);
  if (violation.best > 0) {
    if (auto witness = accept(decode_full(layout, violation.best_full))) return witness;
  }
  std::vector<double> full = ratio_best;
  for (int k = 1; k <= kRefineDecades; ++k) {
    full[layout.log_index()] = ratio_best[layout.log_index()] - k;
    if (auto witness = accept(decode_full(layout, full))) return witness;
  }
  return std::nullopt;
}

std::string describe_point(const Assumption3Point& point) {
  const Eigen::VectorXd z_tilde = point.z - point.z_hat;
  return "|z~| = " + constant_text(z_tilde.norm()) + ", max |z~_i| = " + constant_text(z_tilde.lpNorm<Eigen::Infinity>()) +
         ", v = " + constant_text(point.u(0)) + ", delta = " + constant_text(point.u(1));
}

bool below(double declared, double tight) { return declared < tight - kRelativeTolerance * std::abs(tight); }

}  // namespace

Assumption3Ratios assumption3_ratios(const models::Model& model, const Assumption3Point& point, double eta) {
  require_known_f(model);
  check_point_shape(model, point);
  const PairTerms terms = pair_terms(model, point);
  if (!(terms.error2 > 0)) {
    throw common::InternalError("verify/assumption3: the ratios need z != z^ (z~ = 0 at this point)");
  }
  Assumption3Ratios ratios;
  ratios.one_sided = target_value(Target::kOneSided, terms, eta, 0);  // (13)
  ratios.inner = target_value(Target::kInner, terms, eta, 0);         // (14)
  ratios.lipschitz = target_value(Target::kLipschitz, terms, eta, 0); // (30)
  return ratios;
}

Assumption3Envelope assumption3_envelope(const models::Model& model) {
  Assumption3Envelope envelope;
  if (model.has_vehicle || model.kind == models::ModelKind::kCarLike) {
    envelope.v_max = model.vehicle.v_max;
    envelope.delta_max = model.vehicle.delta_max;
  }
  envelope.max_state_error = model.envelope.max_state_error;
  return envelope;
}

std::optional<AnalyticConstants> analytic_constants(const models::Model& model, double eta) {
  if (model.kind != models::ModelKind::kCarLike) return std::nullopt;
  const double a = model.dt * model.vehicle.v_max;  // a = dt v_max, (D16)
  AnalyticConstants constants;
  constants.rho = a / 2;                                          // (D19)
  constants.beta = a * (a + std::sqrt(a * a + eta * eta)) / 2;    // (D20)
  constants.lipschitz = a;                                        // (D21)
  return constants;
}

void Assumption3SearchOptions::validate() const {
  auto require = [](bool holds, const char* field, const std::string& expected) {
    if (!holds) throw common::InvalidOption(std::string("Assumption3SearchOptions::") + field, expected);
  };
  require(random_starts >= 0, "random_starts", "expected >= 0 starts, got " + std::to_string(random_starts));
  require(global_evaluations >= 0, "global_evaluations", "expected >= 0 evaluations, got " + std::to_string(global_evaluations));
  require(local_evaluations >= 1, "local_evaluations", "expected >= 1 evaluations, got " + std::to_string(local_evaluations));
  require(std::isfinite(min_error) && min_error > 0, "min_error",
          "expected a finite min_error > 0, got " + common::text::exact(min_error));
  require(witness_starts >= 0, "witness_starts", "expected >= 0 starts, got " + std::to_string(witness_starts));
}

Assumption3Search search_assumption3(const models::Model& model, double eta,
                                     const Assumption3SearchOptions& options) {
  options.validate();
  return search_with_parameters(model, eta, options).search;
}

std::string assumption3_inputs(const models::Model& model, const Assumption3SearchOptions& options) {
  using common::text::exact;
  const auto constant = [](const std::optional<double>& value) { return value ? exact(*value) : std::string("auto"); };
  const models::VehicleSection& v = model.vehicle;
  return "model " + model.name + ", kind " + (model.kind == models::ModelKind::kCarLike ? "car_like" : "generic") +
         ", dt " + exact(model.dt) + ", n " + std::to_string(model.n()) + ", m " + std::to_string(model.m()) +
         ", vehicle " + (model.has_vehicle ? "" : "(absent) ") + exact(v.wheelbase) + " " + exact(v.v_max) + " " +
         exact(v.delta_max) + " " + exact(v.k_d) + " " + exact(v.k_psi) + ", max_state_error " +
         exact(model.envelope.max_state_error) + ", rho " + constant(model.assumption3.rho) + ", beta " +
         constant(model.assumption3.beta) + ", eta " + constant(model.assumption3.eta) + ", epsilon1 " +
         constant(model.lmi.epsilon1) + ", epsilon2 " + constant(model.lmi.epsilon2) + "; search: seed " +
         std::to_string(options.seed) + ", starts " + std::to_string(options.random_starts) + ", global " +
         std::to_string(options.global_evaluations) + ", local " + std::to_string(options.local_evaluations) +
         ", min_error " + exact(options.min_error) + ", witness starts " + std::to_string(options.witness_starts);
}

Assumption3Check check_assumption3(const models::Model& model, const Assumption3SearchOptions& options) {
  options.validate();
  Assumption3Check check;
  check.computed_from = assumption3_inputs(model, options);
  check.rho_declared = model.assumption3.rho;
  check.beta_declared = model.assumption3.beta;
  check.eta_declared = model.assumption3.eta;
  const bool eta_ratio = model.lmi.epsilon1 && model.lmi.epsilon2 && *model.lmi.epsilon2 != 0;
  check.eta_used = check.eta_declared ? *check.eta_declared
                   : eta_ratio        ? *model.lmi.epsilon1 / *model.lmi.epsilon2  // c2 = c3 = 0 in (27)
                                      : 0.0;
  if (model.kind == models::ModelKind::kGeneric) {
    check.verdict = Verdict::kNotChecked;
    check.reason = "declared, not checked: f of a generic model is unknown to spoofguard";
    return check;
  }

  const SearchWithParameters found = search_with_parameters(model, check.eta_used, options);
  check.search = found.search;
  check.analytic = analytic_constants(model, check.eta_used);
  check.rho_tight = found.search.one_sided.value;
  check.beta_tight = found.search.inner.value;
  check.lipschitz_c = found.search.lipschitz.value;
  if (check.analytic) {
    check.rho_tight = std::max(check.rho_tight, check.analytic->rho);
    check.beta_tight = std::max(check.beta_tight, check.analytic->beta);
    check.lipschitz_c = std::max(check.lipschitz_c, check.analytic->lipschitz);
  }
  const std::string eta_text = "eta = " + constant_text(check.eta_used) + (check.eta_declared ? "" : " (auto)");

  std::vector<std::string> failures;
  if (check.rho_declared && below(*check.rho_declared, check.rho_tight)) {
    check.rho_valid = false;
    const double rho = *check.rho_declared;
    const std::optional<Witness> witness = find_witness(model, found.layout, Target::kRhoViolation, check.eta_used,
                                                        rho, found.one_sided_full, options);
    const auto [declared_text, tight_text] = fmt_pair(rho, check.rho_tight);
    std::string text = "rho = " + declared_text + " is invalid (the tight value over the envelope is " +
                       tight_text + ")";
    if (witness) {
      check.rho_witness = witness->point;
      check.rho_violation = witness->violation;
      const PairTerms t = pair_terms(model, witness->point);
      text += ": at the witness (" + describe_point(witness->point) + ") z~^T Delta f = " + constant_text(t.cross) +
              " > rho |z~|^2 = " + constant_text(rho * t.error2);
    } else {
      text += ", but below it by so little that no point shows the violation above the rounding of its evaluation, so no witness is given";
    }
    failures.push_back(text);
  }
  if (check.beta_declared && below(*check.beta_declared, check.beta_tight)) {
    check.beta_valid = false;
    const double beta = *check.beta_declared;
    const std::optional<Witness> witness = find_witness(model, found.layout, Target::kBetaViolation,
                                                        check.eta_used, beta, found.inner_full, options);
    const auto [declared_text, tight_text] = fmt_pair(beta, check.beta_tight);
    std::string text = "beta = " + declared_text + " is invalid for " + eta_text + " (the tight value is " +
                       tight_text + ")";
    if (witness) {
      check.beta_witness = witness->point;
      check.beta_violation = witness->violation;
      const PairTerms t = pair_terms(model, witness->point);
      text += ": at the witness (" + describe_point(witness->point) + ") |Delta f|^2 = " + constant_text(t.df2) +
              " > beta |z~|^2 + eta z~^T Delta f = " + constant_text(beta * t.error2 + check.eta_used * t.cross);
    } else {
      text += ", but below it by so little that no point shows the violation above the rounding of its evaluation, so no witness is given";
    }
    failures.push_back(text);
  }

  if (failures.empty()) {
    check.verdict = Verdict::kPass;
    const auto ge = [](double declared, double tight) {
      const auto [d, t] = fmt_pair(declared, tight);
      return d + " >= " + t;
    };
    const std::string rho_text = check.rho_declared ? "rho = " + ge(*check.rho_declared, check.rho_tight)
                                                    : "rho auto = " + constant_text(check.rho_tight);
    const std::string beta_text = check.beta_declared
                                      ? "beta = " + ge(*check.beta_declared, check.beta_tight)
                                      : "beta auto = " + constant_text(check.beta_tight);
    check.reason = "Assumption 3 holds over the envelope: " + rho_text + " and " + beta_text + " for " + eta_text +
                   (check.analytic ? " (tight values: the search and the analytic suprema of docs/math.md D19-D20)"
                                   : " (tight values: the search)");
  } else {
    check.verdict = Verdict::kFail;
    check.reason = failures.front();
    for (std::size_t i = 1; i < failures.size(); ++i) check.reason += "; " + failures[i];
  }
  check.reason += ".";
  return check;
}

}  // namespace spoofguard::verify
