#include "spoofguard/verify/error_simulation.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <functional>
#include <limits>
#include <random>
#include <utility>

#include "spoofguard/common/error.hpp"
#include "decay_steps.hpp"
#include "spoofguard/common/number_text.hpp"
#include "spoofguard/models/runtime_gains.hpp"
#include "spoofguard/runtime/observer.hpp"
#include "spoofguard/sim/simulation.hpp"

namespace spoofguard::verify {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr int kStates = 3;  // car_like: the only kind whose f spoofguard knows
constexpr int kMaxRuntimeSize = 3;  // runtime::Observer is instantiated for m, q in 1..3 (as the simulator)

std::size_t at(int k) { return static_cast<std::size_t>(k); }

VectorXd augmented_f(const models::Model& model, const VectorXd& z, const Eigen::Vector2d& u) {
  VectorXd fa = VectorXd::Zero(model.p());
  fa.head(model.n()) = models::nonlinearity(model, z.head(model.n()), u);
  return fa;
}

struct Decay {
  double final_ratio = 0;
  std::optional<int> steps_to_1_percent;
  bool diverged = false;
};

void track(Decay& d, double norm, double initial, int step) {
  if (!std::isfinite(norm) || norm > 1e6 * initial) d.diverged = true;
  if (!d.steps_to_1_percent && norm < 0.01 * initial) d.steps_to_1_percent = step;
}

// (25)-(26) (errata: Phi_a theta~): z~_{k+1} = G z~ + Delta f + Phi_a theta~, theta~_{k+1} = (I - S) theta~.
// The printed (22) reads the true error, which no runtime has: this oracle stays in Eigen.
Decay printed_error_run(const models::Model& model, const models::AugmentedSystem& sys, const MatrixXd& G,
                        const MatrixXd& S, const TrueTrajectory& t, VectorXd z_err, VectorXd theta_err) {
  Decay d;
  const double initial = std::sqrt(z_err.squaredNorm() + theta_err.squaredNorm());
  const MatrixXd I_minus_S = MatrixXd::Identity(S.rows(), S.cols()) - S;
  double norm = initial;
  for (int k = 0; k < t.steps() && !d.diverged; ++k) {
    VectorXd z(model.p());
    z << t.x[at(k)], t.w[at(k)];
    const VectorXd delta_f = augmented_f(model, z, t.u[at(k)]) - augmented_f(model, z - z_err, t.u[at(k)]);
    z_err = G * z_err + delta_f + sys.Phi_a * theta_err;
    theta_err = I_minus_S * theta_err;
    norm = std::sqrt(z_err.squaredNorm() + theta_err.squaredNorm());
    track(d, norm, initial, k + 1);
  }
  d.final_ratio = norm / initial;
  return d;
}

// The realizable observer as the firmware runs it: runtime::Observer<double, 3, M, Q> with the
// gains of the one mapping models::make_runtime_gains, fed with the trajectory's measurements and
// inputs, its filter state w advanced by the runtime's own (9) from y.
template <int M, int Q>
class RuntimeRealizable {
 public:
  using Observer = runtime::Observer<double, kStates, M, Q>;

  RuntimeRealizable(const models::Model& model, const models::ObserverMatrices& held)
      : gains_(models::make_runtime_gains<double, kStates, M, Q>(model, held)) {}

  // Starts at the truth minus the initial errors and calls visit(k, observer) for k = 0 (after
  // set_state) and after each accepted step until visit returns false. Returns false when the
  // runtime refused the start or a step (an overflow: the error diverged).
  template <typename Visit>
  bool run(const TrueTrajectory& t, const VectorXd& z_err0, const VectorXd& theta_err0, Visit&& visit) const {
    Observer observer(gains_);
    typename Observer::StateVector x_hat{};
    typename Observer::OutputVector w{}, w_hat{};
    typename Observer::AttackVector theta_hat{};
    for (int i = 0; i < kStates; ++i) x_hat[at(i)] = t.x[0](i) - z_err0(i);
    for (int i = 0; i < M; ++i) {
      w[at(i)] = t.w[0](i);
      w_hat[at(i)] = t.w[0](i) - z_err0(kStates + i);
    }
    for (int i = 0; i < Q; ++i) theta_hat[at(i)] = t.theta[0](i) - theta_err0(i);
    if (observer.set_state(x_hat, w, w_hat, theta_hat) != runtime::StepStatus::kOk) return false;
    if (!visit(0, observer)) return true;
    for (int k = 0; k < t.steps(); ++k) {
      typename Observer::OutputVector y{};
      for (int i = 0; i < M; ++i) y[at(i)] = t.y[at(k)](i);
      const runtime::StepStatus status = observer.step(y, {t.u[at(k)](0), t.u[at(k)](1)});
      // A measurement the runtime cannot use in full (a dropout, a channel not due) is handled by
      // the runtime; anything else it refuses leaves the estimate where it was.
      if (!runtime::observer_stepped(status)) return false;
      if (!visit(k + 1, observer)) return true;
    }
    return true;
  }

  Decay decay(const TrueTrajectory& t, const VectorXd& z_err0, const VectorXd& theta_err0) const {
    Decay d;
    const double initial = std::sqrt(z_err0.squaredNorm() + theta_err0.squaredNorm());
    double norm = initial;
    const bool accepted = run(t, z_err0, theta_err0, [&](int k, const Observer& observer) {
      if (k == 0) return true;
      double e2 = 0;
      for (int i = 0; i < kStates; ++i) e2 += square(t.x[at(k)](i) - observer.state_estimate()[at(i)]);
      double w2 = 0, theta2 = 0;
      for (int i = 0; i < M; ++i) w2 += square(t.w[at(k)](i) - observer.filter_estimate()[at(i)]);
      for (int i = 0; i < Q; ++i) theta2 += square(t.theta[at(k)](i) - observer.attack_estimate()[at(i)]);
      norm = std::sqrt(e2 + w2 + theta2);
      track(d, norm, initial, k);
      return !d.diverged;
    });
    if (!accepted) {
      d.diverged = true;
      norm = std::numeric_limits<double>::infinity();
    }
    d.final_ratio = norm / initial;
    return d;
  }

  std::vector<VectorXd> estimates(const TrueTrajectory& t, const VectorXd& z_err0, const VectorXd& theta_err0) const {
    std::vector<VectorXd> out;
    run(t, z_err0, theta_err0, [&](int, const Observer& observer) {
      VectorXd e(kStates + M + Q);
      for (int i = 0; i < kStates; ++i) e(i) = observer.state_estimate()[at(i)];
      for (int i = 0; i < M; ++i) e(kStates + i) = observer.filter_estimate()[at(i)];
      for (int i = 0; i < Q; ++i) e(kStates + M + i) = observer.attack_estimate()[at(i)];
      out.push_back(std::move(e));
      return true;
    });
    return out;
  }

 private:
  static double square(double x) { return x * x; }
  typename Observer::GainsType gains_;  // the observers run() builds refer to it: it outlives them
};

// Calls visit(RuntimeSizes<M, Q>{}) for the compile-time sizes of the model; false when the runtime
// is not instantiated for them.
template <int M, int Q>
struct RuntimeSizes {
  static constexpr int kOutputs = M;
  static constexpr int kAttacks = Q;
};
template <int M, typename Visit>
bool visit_attack_size(int q, Visit& visit) {
  switch (q) {
    case 1: visit(RuntimeSizes<M, 1>{}); return true;
    case 2: visit(RuntimeSizes<M, 2>{}); return true;
    case 3: visit(RuntimeSizes<M, 3>{}); return true;
    default: return false;
  }
}
template <typename Visit>
bool visit_runtime_sizes(const models::Model& model, Visit&& visit) {
  if (!runtime_observer_supports(model)) return false;
  switch (model.m()) {
    case 1: return visit_attack_size<1>(model.q(), visit);
    case 2: return visit_attack_size<2>(model.q(), visit);
    case 3: return visit_attack_size<3>(model.q(), visit);
    default: return false;
  }
}

void require_held_shapes(const models::Model& model, const models::ObserverMatrices& held) {
  const auto shaped = [](const MatrixXd& x, int rows, int cols) { return x.rows() == rows && x.cols() == cols; };
  if (!shaped(held.correction_gain, model.p(), model.m()) || !shaped(held.attack_gain, model.q(), model.p()) ||
      !shaped(held.initial_state_map, model.n(), model.m())) {
    throw common::InternalError("verify/error_simulation: the held observer matrices must be p x m (correction "
                                "gain), q x p (attack gain) and n x m (C^+); got " +
                                common::text::shape(held.correction_gain) + ", " +
                                common::text::shape(held.attack_gain) + ", " +
                                common::text::shape(held.initial_state_map));
  }
}

using RealizableRun = std::function<Decay(const TrueTrajectory&, const VectorXd&, const VectorXd&)>;

RealizableRun realizable_runner(const models::Model& model, const models::ObserverMatrices& held) {
  RealizableRun runner;
  visit_runtime_sizes(model, [&](auto sizes) {
    using Sizes = decltype(sizes);
    const RuntimeRealizable<Sizes::kOutputs, Sizes::kAttacks> observer(model, held);
    runner = [observer](const TrueTrajectory& t, const VectorXd& z_err0, const VectorXd& theta_err0) {
      return observer.decay(t, z_err0, theta_err0);
    };
  });
  return runner;
}

std::string worst_ratio_text(const std::vector<ErrorDecay>& results) {
  double worst = 0;
  for (const ErrorDecay& e : results) {
    if (e.system == "realizable observer") worst = std::max(worst, e.worst_final_ratio);
  }
  return common::text::number(worst, 3);
}

ErrorDecay summarize(const std::string& trajectory, const std::string& system, int steps,
                     const std::vector<Decay>& runs) {
  ErrorDecay e;
  e.trajectory = trajectory;
  e.system = system;
  e.runs = static_cast<int>(runs.size());
  e.steps = steps;
  std::vector<double> ratios;
  int worst_steps = 0;
  for (const Decay& d : runs) {
    ratios.push_back(d.final_ratio);
    e.diverged = e.diverged || d.diverged;
    if (d.steps_to_1_percent) {
      ++e.runs_reaching_1_percent;
      worst_steps = std::max(worst_steps, *d.steps_to_1_percent);
    }
  }
  std::sort(ratios.begin(), ratios.end());
  if (!ratios.empty()) {
    e.worst_final_ratio = ratios.back();
    e.median_final_ratio = ratios[ratios.size() / 2];
  }
  if (e.runs_reaching_1_percent == e.runs && e.runs > 0) e.worst_steps_to_1_percent = worst_steps;
  return e;
}

// The printed system is what Theorem 2 claims to contract: it must reach 1 %. The realizable
// observer keeps a neutral direction (docs/math.md 9.2), so it is not asked to decay, only not to
// diverge: it is what the firmware runs.
// A printed run that did not reach 1 % on a trajectory shorter than the slowest mode needs is no
// evidence against the gains: inconclusive, with the numbers (unless something diverged).
void decide(ErrorSimulationCheck& check, bool all_printed_decay, bool realizable_diverged, int runs,
            const std::string& too_short) {
  check.verdict = all_printed_decay && !realizable_diverged ? Verdict::kPass : Verdict::kFail;
  if (!all_printed_decay && !realizable_diverged && !too_short.empty()) {
    check.verdict = Verdict::kInconclusive;
    check.reason = "some run of the printed error system (25)-(26) did not fall below 1 % within " + too_short +
                   ", but its slowest mode (|lambda| = " + common::text::number(check.slowest_modulus, 6) + ") needs " +
                   std::to_string(check.steps_needed) + " steps (V11): the run was too short to decide";
    return;
  }
  std::string what = all_printed_decay
                         ? "every run of the printed error system (25)-(26) fell below 1 % of its initial error"
                         : "some run of the printed error system (25)-(26) did not fall below 1 % of its initial error";
  what += realizable_diverged ? "; the realizable observer diverged (the runtime would blow up with these gains)"
                              : "; the realizable observer did not diverge (worst final/initial " +
                                    worst_ratio_text(check.results) + ")";
  check.reason = what + "; evidence from " + std::to_string(runs) +
                 " seeded random initial errors per trajectory, not a proof (the realizable observer is not "
                 "asked to decay: its neutral direction is docs/math.md 9.2)";
}

}  // namespace

void ErrorSimulationOptions::validate() const {
  if (runs < 1) throw common::InvalidOption("ErrorSimulationOptions::runs", "expected >= 1, got " + std::to_string(runs));
  if (!(initial_error > 0) || !std::isfinite(initial_error)) {
    throw common::InvalidOption("ErrorSimulationOptions::initial_error",
                                "expected a finite number > 0, got " + common::text::exact(initial_error));
  }
  if (envelope_steps < 1) {
    throw common::InvalidOption("ErrorSimulationOptions::envelope_steps",
                                "expected >= 1, got " + std::to_string(envelope_steps));
  }
  if (max_envelope_steps < envelope_steps) {
    throw common::InvalidOption("ErrorSimulationOptions::max_envelope_steps",
                                "expected >= envelope_steps (" + std::to_string(envelope_steps) + "), got " +
                                    std::to_string(max_envelope_steps));
  }
}

long long printed_decay_steps(double slowest) {
  if (!(slowest < 1.0 - 1e-12)) return -1;
  return detail::steps_to_shrink_twice(0.01, slowest, 1.0);  // (V11)
}

TrueTrajectory envelope_trajectory(const models::Model& model, int steps) {
  TrueTrajectory t;
  t.name = "envelope";
  const models::AugmentedSystem sys = augment(model);
  VectorXd x = VectorXd::Zero(model.n());
  VectorXd w = model.C * x;
  const VectorXd no_attack = VectorXd::Zero(model.q());
  constexpr double kTwoPi = 6.283185307179586;
  for (int k = 0; k < steps; ++k) {
    const double time = k * model.dt;
    const Eigen::Vector2d u(model.vehicle.v_max * (0.75 + 0.25 * std::sin(kTwoPi * time / 17.0)),
                            model.vehicle.delta_max * std::sin(kTwoPi * time / 23.0));
    const VectorXd y = model.C * x;
    t.x.push_back(x);
    t.w.push_back(w);
    t.y.push_back(y);
    t.theta.push_back(no_attack);
    t.u.push_back(u);
    x = model.A * x + models::nonlinearity(model, x, u);
    w = w + sys.A_ft * (y - w);  // (9)
  }
  t.x.push_back(x);
  t.w.push_back(w);
  t.theta.push_back(no_attack);
  return t;
}

TrueTrajectory scenario_trajectory(const models::Model& model, const models::GainsRecord& gains,
                                   const models::Scenario& scenario) {
  require_scenario_of(model, scenario);
  const sim::SimulationResult run = sim::simulate(scenario, gains);
  TrueTrajectory t;
  t.name = scenario.name;
  const std::size_t rows = run.rows();
  const auto& px = run.column("x");
  const auto& py = run.column("y");
  const auto& pphi = run.column("phi");
  const auto& v = run.column("v");
  const auto& delta = run.column("delta");
  // Columns looked up by name once, not per row.
  std::vector<const std::vector<double>*> w_col, y_col, theta_col;
  for (int i = 1; i <= model.m(); ++i) {
    w_col.push_back(&run.column("w" + std::to_string(i)));
    y_col.push_back(&run.column("y" + std::to_string(i)));
  }
  for (int i = 1; i <= model.q(); ++i) theta_col.push_back(&run.column("theta" + std::to_string(i)));
  for (std::size_t r = 0; r < rows; ++r) {
    VectorXd x(3);
    x << px[r], py[r], pphi[r];
    VectorXd w(model.m()), y(model.m()), theta(model.q());
    for (int i = 0; i < model.m(); ++i) {
      w(i) = (*w_col[at(i)])[r];
      y(i) = (*y_col[at(i)])[r];
    }
    for (int i = 0; i < model.q(); ++i) theta(i) = (*theta_col[at(i)])[r];
    t.x.push_back(x);
    t.w.push_back(w);
    t.theta.push_back(theta);
    if (r + 1 < rows) {
      t.y.push_back(y);
      t.u.emplace_back(v[r], delta[r]);
    }
  }
  return t;
}

bool runtime_observer_supports(const models::Model& model) {
  return model.kind == models::ModelKind::kCarLike && model.n() == kStates && model.m() >= 1 &&
         model.m() <= kMaxRuntimeSize && model.q() >= 1 && model.q() <= kMaxRuntimeSize;
}

std::vector<VectorXd> realizable_estimates(const models::Model& model, const models::ObserverMatrices& held,
                                           const TrueTrajectory& trajectory, const VectorXd& z_error0,
                                           const VectorXd& theta_error0) {
  require_held_shapes(model, held);
  if (z_error0.size() != model.p() || theta_error0.size() != model.q()) {
    throw common::InternalError("verify/error_simulation: initial errors must have p and q entries");
  }
  std::vector<VectorXd> out;
  const bool supported = visit_runtime_sizes(model, [&](auto sizes) {
    using Sizes = decltype(sizes);
    out = RuntimeRealizable<Sizes::kOutputs, Sizes::kAttacks>(model, held).estimates(trajectory, z_error0, theta_error0);
  });
  if (!supported) {
    throw common::InternalError("verify/error_simulation: runtime::Observer is not instantiated for model '" +
                                model.name + "' (check runtime_observer_supports first)");
  }
  return out;
}

void require_scenario_of(const models::Model& model, const models::Scenario& scenario) {
  const std::string file = scenario.source.string();
  if (scenario.model.name != model.name) {
    throw common::InputError(file, "scenario.model",
                             "expected a scenario of model \"" + model.name + "\" (the model verified), got \"" +
                                 scenario.model.name + "\"");
  }
  if (scenario.model.source_sha256 != model.source_sha256) {
    throw common::InputError(file, "scenario.model",
                             "expected a scenario of the model file verified (" + model.source.string() + "), got " +
                                 scenario.model_file.string() + ", a different file of the same name");
  }
}

ErrorSimulationCheck check_error_simulation(const models::Model& model, const models::GainsRecord& gains,
                                            const std::vector<models::Scenario>& scenarios,
                                            const ErrorSimulationOptions& options) {
  if (model.kind != models::ModelKind::kCarLike) {
    return check_error_simulation(model, gains, models::ObserverMatrices{}, scenarios, options);
  }
  return check_error_simulation(model, gains, models::derive_observer_matrices(model, gains.K, gains.L, gains.Q),
                                scenarios, options);
}

ErrorSimulationCheck check_error_simulation(const models::Model& model, const models::GainsRecord& gains,
                                            const models::ObserverMatrices& held,
                                            const std::vector<models::Scenario>& scenarios,
                                            const ErrorSimulationOptions& options) {
  options.validate();
  ErrorSimulationCheck check;
  if (model.kind != models::ModelKind::kCarLike) {
    check.verdict = Verdict::kNotChecked;
    check.reason = "not checked: f of a generic model is unknown to spoofguard";
    return check;
  }
  if (!runtime_observer_supports(model)) {
    // Inconclusive, not "not checked": a car-like model's observer can run, this build just has not
    // instantiated it, and gains must not pass verification without the evidence of the observer
    // that ships.
    check.verdict = Verdict::kInconclusive;
    check.reason = "inconclusive: runtime::Observer is instantiated here for 1 to " + std::to_string(kMaxRuntimeSize) +
                   " outputs and attack channels, the model has m = " + std::to_string(model.m()) +
                   ", q = " + std::to_string(model.q()) + ": the observer that would run was not simulated";
    return check;
  }
  require_held_shapes(model, held);
  const models::AugmentedSystem sys = models::augment(model);
  const MatrixXd G = sys.Aa - held.correction_gain * sys.Ca;  // (23)
  const MatrixXd S = held.attack_gain * sys.Phi_a;            // Phi_a^T Xi Phi_a (26)
  const RealizableRun realizable_run = realizable_runner(model, held);
  const auto spectral_radius = [](const MatrixXd& X) {
    return X.size() == 0 ? 0.0 : Eigen::EigenSolver<MatrixXd>(X, false).eigenvalues().cwiseAbs().maxCoeff();
  };
  check.slowest_modulus = std::max(spectral_radius(G), spectral_radius(MatrixXd::Identity(S.rows(), S.cols()) - S));
  check.steps_needed = printed_decay_steps(check.slowest_modulus);

  std::vector<TrueTrajectory> trajectories;
  if (scenarios.empty()) {
    const long long wanted = std::min<long long>(std::max<long long>(check.steps_needed, options.envelope_steps),
                                                 options.max_envelope_steps);
    trajectories.push_back(envelope_trajectory(model, static_cast<int>(wanted)));
  } else {
    for (const models::Scenario& scenario : scenarios) trajectories.push_back(scenario_trajectory(model, gains, scenario));
  }

  // Uniform in [-e, e] from the top 53 bits of mt19937_64 (bit-identical on every standard library,
  // unlike std::uniform_real_distribution).
  std::mt19937_64 rng(options.seed);
  const auto uniform = [&]() {
    const double unit = static_cast<double>(rng() >> 11) * 0x1.0p-53;  // [0, 1)
    return options.initial_error * (2.0 * unit - 1.0);
  };
  bool all_printed_decay = true, realizable_diverged = false;
  bool every_failure_too_short = true;
  std::string too_short;  // the trajectories shorter than steps_needed on which a printed run did not reach 1 %
  for (const TrueTrajectory& t : trajectories) {
    std::vector<Decay> printed, realizable;
    for (int r = 0; r < options.runs; ++r) {
      VectorXd z_err(model.p()), theta_err(model.q());
      for (Eigen::Index i = 0; i < z_err.size(); ++i) z_err(i) = uniform();
      for (Eigen::Index i = 0; i < theta_err.size(); ++i) theta_err(i) = uniform();
      printed.push_back(printed_error_run(model, sys, G, S, t, z_err, theta_err));
      realizable.push_back(realizable_run(t, z_err, theta_err));
    }
    check.results.push_back(summarize(t.name, "printed (25)-(26)", t.steps(), printed));
    check.results.push_back(summarize(t.name, "realizable observer", t.steps(), realizable));
    const ErrorDecay& p = check.results[check.results.size() - 2];
    const bool decayed = !p.diverged && p.runs_reaching_1_percent == p.runs;
    all_printed_decay = all_printed_decay && decayed;
    realizable_diverged = realizable_diverged || check.results.back().diverged;
    const bool cut_short = !p.diverged && check.steps_needed > t.steps();
    if (!decayed && cut_short) {
      too_short += (too_short.empty() ? "" : ", ") + t.name + "'s " + std::to_string(t.steps()) + " steps";
    }
    // Every failing trajectory must be too short for the verdict to be inconclusive.
    every_failure_too_short = every_failure_too_short && (decayed || cut_short);
  }
  decide(check, all_printed_decay, realizable_diverged, options.runs, every_failure_too_short ? too_short : "");
  return check;
}

}  // namespace spoofguard::verify
