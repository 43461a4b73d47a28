#include "spoofguard/verify/error_simulation.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <stdexcept>

#include "spoofguard/common/error.hpp"
#include "spoofguard/sim/simulation.hpp"
#include "spoofguard/common/number_text.hpp"

namespace spoofguard::verify {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// A true trajectory: states x_k (n), filter states w_k (m) of (9), inputs u_k, attacks theta_k (q),
// measurements y_k = C x_k + Phi theta_k, k = 0..steps (inputs and measurements up to steps - 1).
struct Trajectory {
  std::string name;
  std::vector<VectorXd> x, w, y, theta;
  std::vector<Eigen::Vector2d> u;
  int steps() const { return static_cast<int>(u.size()); }
};

// The built-in drive over the envelope: speed between v_max/2 and v_max, steering sweeping
// +-delta_max (slow sines of incommensurate periods), no attack.
Trajectory envelope_trajectory(const models::Model& model, int steps) {
  Trajectory t;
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

// The true closed-loop trajectory of a scenario run with these gains.
Trajectory scenario_trajectory(const models::Model& model, const models::GainsRecord& gains,
                               const models::Scenario& scenario) {
  require_scenario_of(model, scenario);
  const sim::SimulationResult run = sim::simulate(scenario, gains);
  Trajectory t;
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
      w(i) = (*w_col[static_cast<std::size_t>(i)])[r];
      y(i) = (*y_col[static_cast<std::size_t>(i)])[r];
    }
    for (int i = 0; i < model.q(); ++i) theta(i) = (*theta_col[static_cast<std::size_t>(i)])[r];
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
Decay printed_error_run(const models::Model& model, const models::AugmentedSystem& sys, const MatrixXd& G,
                        const MatrixXd& S, const Trajectory& t, VectorXd z_err, VectorXd theta_err) {
  Decay d;
  const double initial = std::sqrt(z_err.squaredNorm() + theta_err.squaredNorm());
  const MatrixXd I_minus_S = MatrixXd::Identity(S.rows(), S.cols()) - S;
  double norm = initial;
  for (int k = 0; k < t.steps() && !d.diverged; ++k) {
    VectorXd z(model.p());
    z << t.x[static_cast<std::size_t>(k)], t.w[static_cast<std::size_t>(k)];
    const VectorXd delta_f = augmented_f(model, z, t.u[static_cast<std::size_t>(k)]) -
                             augmented_f(model, z - z_err, t.u[static_cast<std::size_t>(k)]);
    z_err = G * z_err + delta_f + sys.Phi_a * theta_err;
    theta_err = I_minus_S * theta_err;
    norm = std::sqrt(z_err.squaredNorm() + theta_err.squaredNorm());
    track(d, norm, initial, k + 1);
  }
  d.final_ratio = norm / initial;
  return d;
}

// The realizable observer (the runtime's equations, observer.hpp, written again here in Eigen) fed
// with the trajectory's measurements and inputs, started from the truth minus the initial errors.
Decay realizable_run(const models::Model& model, const models::AugmentedSystem& sys, const MatrixXd& M,
                     const MatrixXd& gamma_w, const Trajectory& t, const VectorXd& z_err0,
                     const VectorXd& theta_err0) {
  Decay d;
  const int n = model.n(), m = model.m();
  VectorXd x_hat = t.x[0] - z_err0.head(n);
  VectorXd w_hat = t.w[0] - z_err0.tail(m);
  VectorXd theta_hat = t.theta[0] - theta_err0;
  const double initial = std::sqrt(z_err0.squaredNorm() + theta_err0.squaredNorm());
  double norm = initial;
  for (int k = 0; k < t.steps() && !d.diverged; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const VectorXd& y = t.y[i];
    const VectorXd& w = t.w[i];  // on-board filter state (9), data
    const VectorXd y_hat = model.C * x_hat + model.Phi * theta_hat;
    const VectorXd innovation = w - w_hat;
    const VectorXd correction = M * innovation;
    const VectorXd x_next = model.A * x_hat + models::nonlinearity(model, x_hat, t.u[i]) + correction.head(n);
    const VectorXd w_next = w_hat + sys.A_ft * (y_hat - w_hat) + correction.tail(m);
    theta_hat = theta_hat + gamma_w * (sys.A_ft * (y - y_hat));
    x_hat = x_next;
    w_hat = w_next;
    const double e2 = (t.x[i + 1] - x_hat).squaredNorm() + (t.w[i + 1] - w_hat).squaredNorm() +
                      (t.theta[i + 1] - theta_hat).squaredNorm();
    norm = std::sqrt(e2);
    track(d, norm, initial, k + 1);
  }
  d.final_ratio = norm / initial;
  return d;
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

}  // namespace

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
    return check_error_simulation(model, gains, MatrixXd(), MatrixXd(), scenarios, options);
  }
  const models::ObserverMatrices om = models::derive_observer_matrices(model, gains.K, gains.L, gains.Q);
  return check_error_simulation(model, gains, om.correction_gain, om.attack_gain, scenarios, options);
}

ErrorSimulationCheck check_error_simulation(const models::Model& model, const models::GainsRecord& gains,
                                            const Eigen::MatrixXd& correction_gain,
                                            const Eigen::MatrixXd& attack_gain,
                                            const std::vector<models::Scenario>& scenarios,
                                            const ErrorSimulationOptions& options) {
  ErrorSimulationCheck check;
  if (options.runs < 1 || !(options.initial_error > 0) || options.envelope_steps < 1) {
    throw std::invalid_argument("check_error_simulation: expected runs >= 1, initial_error > 0, envelope_steps >= 1");
  }
  if (model.kind != models::ModelKind::kCarLike) {
    check.verdict = Verdict::kNotChecked;
    check.reason = "not checked: f of a generic model is unknown to spoofguard";
    return check;
  }
  const models::AugmentedSystem sys = models::augment(model);
  if (correction_gain.rows() != model.p() || correction_gain.cols() != model.m() ||
      attack_gain.rows() != model.q() || attack_gain.cols() != model.p()) {
    throw std::invalid_argument("check_error_simulation: correction gain must be p x m, attack gain q x p");
  }
  const MatrixXd G = sys.Aa - correction_gain * sys.Ca;  // (23)
  const MatrixXd S = attack_gain * sys.Phi_a;            // Phi_a^T Xi Phi_a (26)
  const MatrixXd gamma_w = attack_gain.rightCols(model.m());

  std::vector<Trajectory> trajectories;
  if (scenarios.empty()) {
    trajectories.push_back(envelope_trajectory(model, options.envelope_steps));
  } else {
    for (const models::Scenario& scenario : scenarios) trajectories.push_back(scenario_trajectory(model, gains, scenario));
  }

  // Uniform in [-e, e] from the top 53 bits of mt19937_64 (bit-identical on every standard library,
  // unlike std::uniform_real_distribution).
  std::mt19937_64 engine(options.seed);
  const auto uniform = [&](std::mt19937_64& e) {
    const double unit = static_cast<double>(e() >> 11) * 0x1.0p-53;  // [0, 1)
    return options.initial_error * (2.0 * unit - 1.0);
  };
  std::mt19937_64& rng = engine;
  bool all_printed_decay = true, realizable_diverged = false;
  for (const Trajectory& t : trajectories) {
    std::vector<Decay> printed, realizable;
    for (int r = 0; r < options.runs; ++r) {
      VectorXd z_err(model.p()), theta_err(model.q());
      for (Eigen::Index i = 0; i < z_err.size(); ++i) z_err(i) = uniform(rng);
      for (Eigen::Index i = 0; i < theta_err.size(); ++i) theta_err(i) = uniform(rng);
      printed.push_back(printed_error_run(model, sys, G, S, t, z_err, theta_err));
      realizable.push_back(realizable_run(model, sys, correction_gain, gamma_w, t, z_err, theta_err));
    }
    check.results.push_back(summarize(t.name, "printed (25)-(26)", t.steps(), printed));
    check.results.push_back(summarize(t.name, "realizable observer", t.steps(), realizable));
    const ErrorDecay& p = check.results[check.results.size() - 2];
    all_printed_decay = all_printed_decay && !p.diverged && p.runs_reaching_1_percent == p.runs;
    realizable_diverged = realizable_diverged || check.results.back().diverged;
  }
  // The printed system is what Theorem 2 claims to contract: it must reach 1 %. The realizable
  // observer keeps a neutral direction (docs/math.md 9.2), so it is not asked to decay, only not to
  // diverge: it is what the firmware runs.
  check.verdict = all_printed_decay && !realizable_diverged ? Verdict::kPass : Verdict::kFail;
  std::string what = all_printed_decay
                         ? "every run of the printed error system (25)-(26) fell below 1 % of its initial error"
                         : "some run of the printed error system (25)-(26) did not fall below 1 % of its initial error";
  what += realizable_diverged ? "; the realizable observer diverged (the runtime would blow up with these gains)"
                              : "; the realizable observer did not diverge (worst final/initial " +
                                    worst_ratio_text(check.results) + ")";
  check.reason = what + "; evidence from " + std::to_string(options.runs) +
                 " seeded random initial errors per trajectory, not a proof (the realizable observer is not "
                 "asked to decay: its neutral direction is docs/math.md 9.2)";
  return check;
}

}  // namespace spoofguard::verify
