#pragma once
// Alarm calibration (spoofguard-sim --calibrate, docs/robustness.md): from the attack-free runs of a
// campaign, the alarm threshold and persistence (on_steps) for a target false-alarm rate per run,
// the detection delay this gives per attack family, and the same for the chi-square anchor.
#include <optional>
#include <string>
#include <vector>

#include "spoofguard/campaign/campaign.hpp"

namespace spoofguard::campaign {

/// The runtime alarm's raising rule (runtime/alarm.hpp) on a trace: the first step k at which the
/// last `persistence` values, k included, are all > threshold (NaN values break a streak).
std::optional<std::size_t> first_raise(const std::vector<double>& trace, double threshold, int persistence);
/// The largest threshold that `persistence` consecutive values exceed: max over k of the minimum of
/// trace[k - persistence + 1 .. k] (-inf for a trace shorter than persistence). The alarm with that
/// persistence raises on the trace exactly when its threshold is below this value.
double sustained_level(const std::vector<double>& trace, int persistence);

struct DetectorDelays {
  std::string family;
  int runs = 0;               ///< attacked runs of the family
  int detected = 0;           ///< raised at or after the onset, never before
  int false_alarm_before_onset = 0;
  std::vector<double> delays; ///< [s] of the detected runs, sorted
};

struct DetectorEvaluation {
  double threshold = 0;
  int persistence = 1;
  double calibration_rate = 0;  ///< fraction of the calibration runs (attack-free, even index) raising
  double held_out_rate = 0;     ///< same on the held-out attack-free runs (odd index)
  std::vector<DetectorDelays> families;
};

struct CalibrationResult {
  double target_false_alarm_rate = 0;
  double margin = 1;
  int calibration_runs = 0, held_out_runs = 0, attacked_runs = 0;
  DetectorEvaluation alarm;                   ///< the chosen threshold and persistence for |theta^|
  std::vector<DetectorEvaluation> candidates; ///< one per persistence of the campaign
  DetectorEvaluation chi_square_nominal;      ///< the anchor with its chi-square threshold
  DetectorEvaluation chi_square_calibrated;   ///< the anchor with a threshold calibrated like the alarm
  double dt = 0;
};

/// Chooses the alarm from the attack-free runs with an even run index (held out: odd), then the
/// persistence with the fewest missed attacks and, among those, the smallest p95 delay. Throws
/// common::InputError(campaign file, "family", ...) without attack-free runs in both halves.
CalibrationResult calibrate(const models::Campaign& campaign, const std::vector<RunRecord>& records,
                            const std::vector<sim::DetectorTrace>& traces);

std::string calibration_json(const CalibrationResult& result);

/// The model file's text with its [alarm] table set to the calibrated threshold and on_steps
/// (clear_threshold keeps its ratio to the threshold, off_steps its value); validated by parsing it
/// back as a model. `label` names the model file in errors.
std::string calibrated_model_text(const std::string& model_text, const std::string& label, const models::Model& model,
                                  double threshold, int on_steps);

}  // namespace spoofguard::campaign
