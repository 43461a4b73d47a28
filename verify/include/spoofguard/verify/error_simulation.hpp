#pragma once
// Check 6 of spoofguard-verify: decay of the estimation error by simulation, from random initial
// errors, for the printed error system (25)-(26) and for the realizable observer the runtime runs.
// Evidence, not proof (docs/verify.md).
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "spoofguard/models/model.hpp"
#include "spoofguard/models/scenario.hpp"
#include "spoofguard/models/gains_record.hpp"
#include "spoofguard/verify/verdict.hpp"

namespace spoofguard::verify {

struct ErrorSimulationOptions {
  unsigned seed = 20261212;
  int runs = 100;                     ///< random initial errors per trajectory
  double initial_error = 1.0;         ///< each component of (z~_0, theta~_0) uniform in [-e, e]
  int envelope_steps = 2000;          ///< length of the built-in trajectory (no scenario given)
};

/// Decay of |error_k| / |error_0| over the runs of one system on one trajectory.
struct ErrorDecay {
  std::string trajectory;     ///< scenario name, or "envelope" (built-in drive)
  std::string system;         ///< "printed (25)-(26)" or "realizable observer"
  int runs = 0;
  int steps = 0;
  double worst_final_ratio = 0;    ///< max over runs of |e_final| / |e_0|
  double median_final_ratio = 0;
  int runs_reaching_1_percent = 0; ///< runs whose error fell below 1 % of the initial
  std::optional<int> worst_steps_to_1_percent;  ///< max over runs of the first step below 1 % (when all reach it)
  bool diverged = false;           ///< some run became non-finite or grew above 1e6 |e_0|
};

struct ErrorSimulationCheck {
  Verdict verdict = Verdict::kNotChecked;  ///< pass: every run of the printed system fell below 1 %
  std::string reason;
  std::vector<ErrorDecay> results;
};

/// Throws common::InputError (naming the scenario file) unless the scenario runs `model`: the same
/// name and the same model file contents (SHA-256), so its trajectory is of this very vehicle.
void require_scenario_of(const models::Model& model, const models::Scenario& scenario);

/// Runs `options.runs` seeded random initial errors on each trajectory: the built-in envelope drive
/// when `scenarios` is empty, otherwise the true trajectory of each scenario (require_scenario_of
/// holds for each, else common::InputError). kNotChecked for a model whose f is unknown (generic).
ErrorSimulationCheck check_error_simulation(const models::Model& model, const models::GainsRecord& gains,
                                            const std::vector<models::Scenario>& scenarios,
                                            const ErrorSimulationOptions& options = {});
/// The same with the correction gain K^-1 L^T (p x m) and the attack gain Phi_a^T Xi (q x p) as the
/// runtime holds them (e.g. rounded to float); `gains` then only drives the scenarios' closed loops.
ErrorSimulationCheck check_error_simulation(const models::Model& model, const models::GainsRecord& gains,
                                            const Eigen::MatrixXd& correction_gain,
                                            const Eigen::MatrixXd& attack_gain,
                                            const std::vector<models::Scenario>& scenarios,
                                            const ErrorSimulationOptions& options = {});

}  // namespace spoofguard::verify
