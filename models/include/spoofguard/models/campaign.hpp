#pragma once
// Campaign files (docs/robustness.md): N randomized runs of one base scenario, with parameter
// ranges for the disturbances and the attack families, for spoofguard-sim --campaign/--calibrate.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "spoofguard/models/scenario.hpp"

namespace spoofguard::models {

/// A number drawn per run uniformly from [low, high]; low == high is a fixed value.
struct Range {
  double low = 0;
  double high = 0;
};

/// One attack family: which profile, and the ranges of its parameters. The attack direction in
/// the q attack channels is drawn uniformly on the unit sphere per run.
struct AttackFamily {
  enum class Kind { kNone, kDrift, kStep, kOscillation, kReplay } kind = Kind::kNone;
  std::string name;
  double weight = 1;   // share of the runs (relative to the other families)
  Range start;         // [s] onset, drawn per run ("attacks that start at random times")
  Range size;          // drift: rate [m/s]; step, oscillation: amplitude [m]; unused by none, replay
  Range period;        // oscillation [s]
};

/// Per-run ranges of one output channel ([[disturbances.channel]]), drawn for each channel apart.
struct ChannelDisturbanceRanges {
  Range noise_std;         // [m] this channel's measurement noise
  Range dropout_rate;      // per step, this channel alone (besides the all-output dropout_rate)
  int dropout_burst = 1;   // steps
  // Whether the table has the key: a key left out keeps the base scenario's value for the channel.
  bool dropout_rate_given = false, dropout_burst_given = false;
};

/// Per-run disturbance ranges (each key is a number or [low, high] in the file).
struct DisturbanceRanges {
  Range noise_std;           // [m] measurement noise, every output
  Range dropout_rate;        // per step
  int dropout_burst = 1;     // steps
  Range speed_scale_error;   // fraction
  Range speed_noise_std;     // [m/s]
  Range steering_bias;       // [rad]
  Range steering_noise_std;  // [rad]
  Range wheelbase_error;     // fraction of the model's l, for the plant
  Range initial_error;       // [m] distance of the start estimate from the truth, random direction
  std::vector<ChannelDisturbanceRanges> channels;  // one per output, or empty: noise_std on every output
};

/// [calibration]: spoofguard-sim --calibrate.
struct CalibrationSpec {
  double target_false_alarm_rate = 0.01;  // fraction of attack-free runs allowed a false alarm
  std::vector<int> persistence{1, 5, 10, 20, 40};  // on_steps candidates
  double margin = 1.0;  // the threshold is margin times the level the calibration runs allow (>= 1)
};

struct Campaign {
  std::string name;
  std::filesystem::path source;
  Scenario base;                 // model, gains, path, initial state, feedback, plant integration
  int runs = 0;
  std::uint64_t seed = 1;
  std::vector<double> q_values;  // Q = q I_p in (24); empty: the gains record's own Q
  DisturbanceRanges disturbances;
  std::vector<AttackFamily> families;
  CalibrationSpec calibration;
  int chi_square_window = 20;
  double chi_square_false_alarm_probability = 1e-6;
  std::string text_sha256;       // of the campaign file: shards of one campaign must agree
};

/// Reads and validates a campaign and the scenario it names; throws InputError (file, key, expected).
/// `gains_file`, when not empty, is the gains record the runs use instead of the scenario's (then the
/// scenario need not name one: a vehicle's scenario run on the gains synth wrote for it).
Campaign load_campaign(const std::filesystem::path& file, const std::filesystem::path& gains_file = {});

/// Runs the campaign with another model file of the same name, kind and sizes (e.g. the one with the
/// alarm spoofguard-sim --calibrate wrote); InputError(file, key, ...) otherwise.
void replace_model(Campaign& campaign, const std::filesystem::path& model_file, const std::string& file,
                   const std::string& key);

const char* family_kind_name(AttackFamily::Kind kind);

}  // namespace spoofguard::models
