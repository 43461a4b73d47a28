#pragma once
// Check 6 of spoofguard-verify: decay of the estimation error by simulation, from random initial
// errors, for the printed error system (25)-(26) and for the realizable observer the runtime runs
// (runtime::Observer itself, built from the gains by models::make_runtime_gains). Evidence, not
// proof (docs/verify.md).
#include <Eigen/Dense>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "spoofguard/models/gains_record.hpp"
#include "spoofguard/models/model.hpp"
#include "spoofguard/models/scenario.hpp"
#include "spoofguard/verify/verdict.hpp"

namespace spoofguard::verify {

struct ErrorSimulationOptions {
  unsigned seed = 20261212;
  int runs = 100;                     ///< random initial errors per trajectory
  double initial_error = 1.0;         ///< each component of (z~_0, theta~_0) uniform in [-e, e]
  /// shortest length of the built-in trajectory (no scenario given); it is lengthened to the steps
  /// the slowest mode of the printed error system needs (ErrorSimulationCheck::steps_needed, (V11)),
  /// at most max_envelope_steps
  int envelope_steps = 2000;
  int max_envelope_steps = 20000;

  /// Throws common::InvalidOption naming the field: runs >= 1, initial_error finite and > 0,
  /// envelope_steps >= 1, max_envelope_steps >= envelope_steps.
  void validate() const;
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
  /// pass: every run of the printed system fell below 1 % and no run diverged; inconclusive: a
  /// printed run did not, on a trajectory shorter than steps_needed (the cap or the scenario cut it)
  Verdict verdict = Verdict::kNotChecked;
  std::string reason;
  std::vector<ErrorDecay> results;
  /// The slowest mode of the printed error system (25)-(26): max(rho(G), rho(I - Phi_a^T Xi Phi_a)),
  /// and the steps (V11) it needs to fall below 1 % twice over, 2 ln(0.01) / ln(slowest); -1 when
  /// slowest >= 1 (it cannot decay, no length would do).
  double slowest_modulus = 0;
  long long steps_needed = 0;
};

/// The steps (V11) a printed error system whose slowest mode has modulus `slowest` needs to fall
/// below 1 % twice over (a transient amplification of up to 100 included): 2 ln(0.01) / ln(slowest),
/// at least 1; -1 when slowest >= 1.
long long printed_decay_steps(double slowest);

/// A true trajectory of check 6: states x_k (n), filter states w_k (m) of (9), attacks theta_k (q)
/// for k = 0..steps; inputs u_k and measurements y_k = C x_k + Phi theta_k for k = 0..steps - 1.
struct TrueTrajectory {
  std::string name;  ///< scenario name, or "envelope"
  std::vector<Eigen::VectorXd> x, w, y, theta;
  std::vector<Eigen::Vector2d> u;
  int steps() const { return static_cast<int>(u.size()); }
};

/// The built-in drive over the envelope (car_like): speed between v_max/2 and v_max, steering
/// sweeping +-delta_max (slow sines of incommensurate periods), no attack, `steps` steps.
TrueTrajectory envelope_trajectory(const models::Model& model, int steps);
/// The true closed-loop trajectory of a scenario run with these gains (require_scenario_of first).
TrueTrajectory scenario_trajectory(const models::Model& model, const models::GainsRecord& gains,
                                   const models::Scenario& scenario);

/// Whether runtime::Observer is instantiated for the sizes of `model` in check 6: car_like
/// (n = 3) with m and q in 1..3, as the simulator.
bool runtime_observer_supports(const models::Model& model);

/// The realizable observer of check 6 on one trajectory: runtime::Observer<double, 3, m, q> with
/// the gains models::make_runtime_gains(model, held) gives, started by set_state at the truth
/// minus the initial errors (x^_0 = x_0 - x~_0, w^_0 = w_0 - w~_0, theta^_0 = theta_0 - theta~_0,
/// its filter state w at w_0) and stepped with (y_k, u_k). Returns [x^_k; w^_k; theta^_k] for
/// k = 0.. up to the last step the runtime accepted (it refuses a step that overflows).
/// Throws common::InternalError unless runtime_observer_supports(model) and the sizes agree.
std::vector<Eigen::VectorXd> realizable_estimates(const models::Model& model, const models::ObserverMatrices& held,
                                                  const TrueTrajectory& trajectory, const Eigen::VectorXd& z_error0,
                                                  const Eigen::VectorXd& theta_error0);

/// Throws common::InputError (naming the scenario file) unless the scenario runs `model`: the same
/// name and the same model file contents (SHA-256), so its trajectory is of this very vehicle.
void require_scenario_of(const models::Model& model, const models::Scenario& scenario);

/// Runs `options.runs` seeded random initial errors on each trajectory: the built-in envelope drive
/// when `scenarios` is empty, otherwise the true trajectory of each scenario (require_scenario_of
/// holds for each, else common::InputError). kNotChecked for a model whose f is unknown (generic)
/// and for sizes runtime::Observer is not instantiated for (runtime_observer_supports).
ErrorSimulationCheck check_error_simulation(const models::Model& model, const models::GainsRecord& gains,
                                            const std::vector<models::Scenario>& scenarios,
                                            const ErrorSimulationOptions& options = {});
/// The same with the observer matrices as the runtime holds them (e.g. rounded to float): the
/// correction gain K^-1 L^T (p x m), the attack gain Phi_a^T Xi (q x p) and C^+ (n x m); `gains`
/// then only drives the scenarios' closed loops.
ErrorSimulationCheck check_error_simulation(const models::Model& model, const models::GainsRecord& gains,
                                            const models::ObserverMatrices& held,
                                            const std::vector<models::Scenario>& scenarios,
                                            const ErrorSimulationOptions& options = {});

}  // namespace spoofguard::verify
