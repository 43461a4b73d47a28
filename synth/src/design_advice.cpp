// Advice on a refusal (design_advice.hpp; docs/synth.md, "Advice").
#include "spoofguard/synth/design_advice.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <string>
#include <utility>
#include <vector>

#include "spoofguard/common/error.hpp"
#include "spoofguard/common/number_text.hpp"
#include "spoofguard/verify/detectability.hpp"

namespace spoofguard::synth {
namespace {

using common::text::number;
using common::text::shortest;

// A matrix as a TOML array of rows, each entry the shortest text that reads back exactly.
std::string matrix_toml(const Eigen::MatrixXd& X) {
  std::string out = "[";
  for (Eigen::Index i = 0; i < X.rows(); ++i) {
    out += i ? ", [" : "[";
    for (Eigen::Index j = 0; j < X.cols(); ++j) out += (j ? ", " : "") + shortest(X(i, j));
    out += "]";
  }
  return out + "]";
}

// The filter (9), w+ = w + dt A_f (y - w), contracts only when rho(I - dt A_f) < 1.
bool filter_contracts(const models::Model& model) {
  const Eigen::MatrixXd step = Eigen::MatrixXd::Identity(model.m(), model.m()) - model.dt * model.A_f;
  return Eigen::EigenSolver<Eigen::MatrixXd>(step, false).eigenvalues().cwiseAbs().maxCoeff() < 1.0;
}

// The largest |entry| of dt A_f: the filter's per-step gain, which the change texts quote.
double filter_step(const models::Model& model) { return (model.dt * model.A_f).cwiseAbs().maxCoeff(); }

SynthesisOptions trial_options(const SynthesisOptions& options) {
  SynthesisOptions trial = options;
  trial.advice.search = false;  // a trial never advises in turn
  trial.export_sdpa = false;
  trial.sweep_margins = 0;      // the sweep decides no outcome
  trial.solver_options.log = nullptr;
  return trial;
}

// dt x dt_scale and A_f x filter_scale; an empty change text when (9) would not contract.
DesignChange filter_change(const models::Model& model, const SynthesisOptions& options, double dt_scale,
                           double filter_scale) {
  DesignChange c{{}, model, trial_options(options)};
  c.model.dt *= dt_scale;  // powers of 2: exact, so the value typed back is this very double
  c.model.A_f *= filter_scale;
  // [sensors] sample_period is in seconds: the sensors keep their rates, so a period of p steps at dt
  // is p / dt_scale steps at dt x dt_scale, as the reader computes from the file. Without a slow
  // source every channel is at period 1, the key's default, which the reader keeps at any dt; a period
  // that is no whole number of the new steps leaves no change to offer.
  const std::vector<int>& periods = model.sample_period_steps;
  const bool slow_source = std::any_of(periods.begin(), periods.end(), [](int p) { return p > 1; });
  for (int& steps : c.model.sample_period_steps) {
    if (!slow_source) break;
    const double scaled = steps / dt_scale;
    if (scaled != std::round(scaled) || scaled < 1) return DesignChange{{}, model, trial_options(options)};
    steps = static_cast<int>(scaled);
  }
  std::vector<std::string> parts;
  if (dt_scale != 1.0) {
    parts.push_back("dt x " + shortest(dt_scale));
    c.trial.settings.push_back({"model.dt", shortest(c.model.dt)});
  }
  if (filter_scale != 1.0) {
    parts.push_back("A_f x " + shortest(filter_scale));
    c.trial.settings.push_back({"sensors.A_f", matrix_toml(c.model.A_f)});
  }
  for (std::size_t i = 0; i < parts.size(); ++i) c.trial.change += (i ? ", " : "") + parts[i];
  c.trial.change += ": ";
  for (std::size_t i = 0; i < c.trial.settings.size(); ++i) {
    c.trial.change += (i ? ", " : "") + c.trial.settings[i].key + " = " + c.trial.settings[i].value;
  }
  c.trial.change += " (dt A_f " + number(filter_step(model), 3) + " -> " + number(filter_step(c.model), 3) +
                    ", dt v_max " + number(model.dt * model.vehicle.v_max, 3) + " -> " +
                    number(c.model.dt * c.model.vehicle.v_max, 3) + " m)";
  if (!filter_contracts(c.model)) c.trial.change.clear();
  return c;
}

DesignChange realizable_certificate(const models::Model& model, const SynthesisOptions& options) {
  DesignChange c{{}, model, trial_options(options)};
  c.model.synthesis.certificate = models::SynthesisCertificate::kRealizable;
  c.trial.settings.push_back({"synthesis.certificate", "\"realizable\""});
  c.trial.change = "certificate \"realizable\" (Theorem R for the observer that runs, in place of (27)): "
                   "synthesis.certificate = \"realizable\"";
  if (options.certificate) {  // asked for explicitly: the model file's key is overridden
    c.options.certificate = models::SynthesisCertificate::kRealizable;
    c.trial.option = kCertificate;
    c.trial.change += ", and " + std::string(kCertificate) + " realizable";
  }
  return c;
}

// Attack channel j trusted: its column of Phi removed (the sensors it reached are then unattacked).
DesignChange trusted_channel(const models::Model& model, const SynthesisOptions& options, int j) {
  DesignChange c{{}, model, trial_options(options)};
  Eigen::MatrixXd Phi(model.m(), model.q() - 1);
  for (int k = 0, col = 0; k < model.q(); ++k) {
    if (k != j) Phi.col(col++) = model.Phi.col(k);
  }
  c.model.Phi = Phi;
  c.trial.settings.push_back({"sensors.Phi", matrix_toml(Phi)});
  std::string rows;
  for (int i = 0; i < model.m(); ++i) {
    if (model.Phi(i, j) != 0.0) rows += (rows.empty() ? "" : ", ") + std::to_string(i + 1);
  }
  c.trial.change = "trust the sensor row(s) " + rows + " that attack channel theta" + std::to_string(j + 1) +
                   " reaches (its column of Phi removed): sensors.Phi = " + c.trial.settings.back().value;
  return c;
}

std::string sensor_needed(const models::Model& model, const verify::UndetectableMode& mode) {
  Eigen::Index at = 0;
  mode.direction.head(model.n()).cwiseAbs().maxCoeff(&at);
  const std::vector<std::string> names = verify::augmented_state_names(model);
  const std::string state = names[static_cast<std::size_t>(at)];
  if (model.kind == models::ModelKind::kCarLike && at == 2) {
    return "a heading sensor (a row of C reading phi, as models/car_like_heading.toml has)";
  }
  return "a sensor that measures " + state + " (a row of C reading it)";
}

}  // namespace

bool advice_applies(const SynthesisReport& report) {
  const bool refused = report.outcome == SynthesisOutcome::kInfeasible || report.outcome == SynthesisOutcome::kCheckFailed;
  return refused && !report.objective_refused;
}

std::vector<DesignChange> design_changes(const models::Model& model, const SynthesisOptions& options) {
  std::vector<DesignChange> out;
  // rho, beta and eta declared as numbers were derived for the model's dt: a dt change would keep
  // constants that no longer hold, so dt changes only when they are "auto".
  const bool constants_auto = !model.assumption3.rho && !model.assumption3.beta && !model.assumption3.eta;
  const bool dt_free =
      options.advice.sample_time_may_change && model.kind == models::ModelKind::kCarLike && constants_auto;
  const std::vector<std::pair<double, double>> scales = {{1, 2}, {1, 0.5}, {0.5, 2}, {1, 4}, {0.5, 1}};
  for (const auto& [dt_scale, filter_scale] : scales) {
    if (dt_scale != 1.0 && !dt_free) continue;
    DesignChange c = filter_change(model, options, dt_scale, filter_scale);
    if (!c.trial.change.empty()) out.push_back(std::move(c));
  }
  if (options.certificate_for(model) != models::SynthesisCertificate::kRealizable) {
    out.push_back(realizable_certificate(model, options));
  }
  for (int j = 0; model.q() > 1 && j < model.q(); ++j) out.push_back(trusted_channel(model, options, j));
  return out;
}

std::string why_no_change_helps(const models::Model& model) {
  const verify::DetectabilityCheck d = verify::check_detectability(model, models::augment(model), 1.0);
  if (d.modes.empty()) return "";
  std::string modes, sensors;
  for (const verify::UndetectableMode& mode : d.modes) {
    modes += (modes.empty() ? "" : "; ") + mode.description;
    const std::string sensor = sensor_needed(model, mode);
    if (sensors.find(sensor) == std::string::npos) sensors += (sensors.empty() ? "" : " and ") + sensor;
  }
  return "no change of A_f, dt, the certificate or the trusted sensors can help: the sensors cannot see " + modes +
         " (an undetectable mode of (A, C)); for every gain it stays an eigenvector of G = Aa - M Ca (so (27) is "
         "infeasible) and of the joint error matrix at standstill, the centre of Theorem R's polytope (so its quotient "
         "keeps the eigenvalue), and none of those changes touches (A, C): it needs " + sensors;
}

DesignAdvice advise(const models::Model& model, const SynthesisOptions& options) {
  const auto started = std::chrono::steady_clock::now();
  const auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count(); };
  DesignAdvice advice;
  advice.conclusion = why_no_change_helps(model);
  if (!advice.conclusion.empty()) return advice;
  const std::vector<DesignChange> changes = design_changes(model, options);
  bool out_of_budget = false;
  for (const DesignChange& c : changes) {
    if (static_cast<int>(advice.trials.size()) >= options.advice.max_trials || elapsed() > options.advice.max_seconds) {
      out_of_budget = true;
      break;
    }
    const double trial_started = elapsed();
    AdviceTrial trial = c.trial;
    try {
      const SynthesisReport r = synthesize(c.model, c.options);
      trial.result = to_string(r.outcome);
      trial.summary = r.summary;
      trial.certifies = r.outcome == SynthesisOutcome::kCertified;
    } catch (const common::InputError& e) {
      trial.result = "not applicable";
      trial.summary = e.what();
    } catch (const common::InvalidOption& e) {
      trial.result = "not applicable";
      trial.summary = e.what();
    } catch (const common::NumericalError& e) {
      trial.result = "numerical trouble";
      trial.summary = e.what();
    } catch (const common::InternalError&) {
      throw;  // a bug, not a property of the changed model: exit 3 as any run
    } catch (const std::exception& e) {
      trial.result = "error";
      trial.summary = e.what();
    }
    trial.seconds = elapsed() - trial_started;
    advice.trials.push_back(std::move(trial));
    if (advice.trials.back().certifies) {
      advice.nearest = static_cast<int>(advice.trials.size()) - 1;
      break;
    }
  }
  advice.seconds = elapsed();
  const std::string tried = std::to_string(advice.trials.size()) + " trial(s), " + number(advice.seconds, 3) + " s";
  if (advice.nearest >= 0) {
    const DesignChange& made = changes[static_cast<std::size_t>(advice.nearest)];
    const bool gives_up_27 = made.options.certificate_for(made.model) == models::SynthesisCertificate::kRealizable;
    advice.conclusion = "the first change, in a fixed order of preference, that certifies: " + advice.trials.back().change +
                        (gives_up_27 ? "; this gives up the paper's certificate (27): the gains are certified by "
                                       "Theorem R for the observer that runs, not by (27)"
                                     : "") +
                        " (" + tried + ")";
  } else {
    advice.conclusion = "none of the changes tried certifies (" + tried + ")" +
                        (out_of_budget ? std::string("; the trial budget ended the search before ") +
                                             std::to_string(changes.size() - advice.trials.size()) + " more"
                                       : std::string(""));
  }
  return advice;
}

}  // namespace spoofguard::synth
