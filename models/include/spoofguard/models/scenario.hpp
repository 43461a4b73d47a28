#pragma once
// Scenario files (docs/scenarios.md): path, initial state, attack profile, plant options.
#include <Eigen/Dense>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "spoofguard/models/model.hpp"

namespace spoofguard::models {

enum class Feedback { kMeasurement, kObserver };
enum class Integration { kDiscrete, kRk4 };
enum class AttackUpdate { kRealizable, kOracle };  // oracle = printed (22), reads the simulated truth

/// One additive component of an attack channel theta_j(t). All components are zero before `start`.
struct AttackComponent {
  enum class Kind { kRamp, kSine, kStep, kDrift } kind = Kind::kRamp;
  double start = 0;      // [s]
  double duration = 0;   // ramp: time to reach amplitude (smoothstep, C1: no jump in value or rate)
  double amplitude = 0;  // [m]
  double period = 0;     // sine: [s]; value amplitude * sin(2 pi (t - start) / period), faded in
  double fade_in = 0;    // sine: amplitude grows smoothly from 0 over fade_in seconds
  double rate = 0;       // drift: [m/s]; value rate * (t - start), unbounded (a spoofer walking off)
};
struct AttackChannel {
  std::vector<AttackComponent> components;
};

struct PathSpec {
  bool closed = false;
  std::vector<Eigen::Vector2d> waypoints;  // after expanding segments, spacing <= path.spacing
};

/// Odometry error (docs/scenarios.md [odometry]): the plant gets the inputs the controller
/// commands, the observer the measured ones, v_meas = (1 + speed_scale_error) v + N(0, speed_noise_std^2),
/// delta_meas = delta + steering_bias + N(0, steering_noise_std^2).
struct OdometryError {
  double speed_scale_error = 0;   // fraction (0.01 = the wheel-speed reading is 1 % high)
  double speed_noise_std = 0;     // [m/s]
  double steering_bias = 0;       // [rad]
  double steering_noise_std = 0;  // [rad]
  bool any() const { return speed_scale_error != 0 || speed_noise_std > 0 || steering_bias != 0 || steering_noise_std > 0; }
};

/// Measurement dropouts: at each step a burst of NaN samples (all outputs) starts with
/// probability `rate` and lasts `burst_steps` steps.
struct Dropouts {
  double rate = 0;      // per step, in [0, 1]
  int burst_steps = 1;  // >= 1
};

/// Sampling of one output channel (docs/scenarios.md [noise] sample_period, sample_phase,
/// channel_dropout_rate, channel_dropout_burst): the channel is measured at the steps k with
/// k mod period_steps == phase_steps (a slower sensor), NaN at the others, and has dropouts of its
/// own besides the all-output ones of Scenario::dropouts.
struct ChannelSampling {
  int period_steps = 1;  // >= 1: the sample period in steps of dt
  int phase_steps = 0;   // in [0, period_steps)
  Dropouts dropouts;     // this channel alone
};

struct Scenario {
  std::string name;
  std::filesystem::path source;
  std::filesystem::path model_file;  // resolved relative to the scenario file
  std::filesystem::path gains_file;  // default gains record (resolved), may be empty
  Model model;                       // loaded from model_file
  double duration = 0;               // [s]
  Feedback feedback = Feedback::kObserver;
  AttackUpdate attack_update = AttackUpdate::kRealizable;
  Integration integration = Integration::kDiscrete;
  int rk4_substeps = 10;
  double plant_wheelbase = 0;        // true l of the plant [m]; the model's unless [plant] wheelbase (mismatch)
  Eigen::VectorXd initial_state;     // true x_0 (n)
  Eigen::VectorXd initial_prior;     // observer prior for components C does not measure (n)
  Eigen::VectorXd initial_estimate_error;  // added to x^_0 after initialization (n): unknown start
  Eigen::VectorXd noise_std;         // per output channel (m), zeros = noise-free
  std::uint64_t noise_seed = 1;      // seeds every random disturbance (separate streams per kind)
  Dropouts dropouts;                 // every output at once
  std::vector<ChannelSampling> channels;  // one per output; empty: every channel at every step
  OdometryError odometry;
  PathSpec path;
  std::vector<AttackChannel> attack; // q channels
  /// Replay/freeze: from this time on the attacked outputs (rows of Phi that are not zero) repeat
  /// the sample they had at that time (+inf = no replay). Its theta is state dependent: the simulator forms it.
  double replay_start = std::numeric_limits<double>::infinity();
  double attack_onset() const;       // earliest start of any component or of the replay (+inf if none)
  Eigen::VectorXd attack_at(double t) const;  // theta(t), q entries
  /// Channel `channel` is due at step k by its period and phase (channels). Step 0 is due on every
  /// channel: the observer initializes from a complete y_0 (docs/math.md 4.6).
  bool channel_due(Eigen::Index channel, int step) const;
};

/// Reads and validates a scenario and the model it names; throws InputError (file, key, expected).
Scenario load_scenario(const std::filesystem::path& file);

}  // namespace spoofguard::models
