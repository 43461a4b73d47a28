#pragma once
// Alarm calibration (spoofguard-sim --calibrate, docs/robustness.md): from the attack-free runs of a
// campaign, the alarm threshold and persistence (on_steps) for a target false-alarm rate per run,
// the detection delay this gives per attack family, the Kaplan-Meier mean time to a false alarm,
// and the same for the chi-square and CUSUM anchors, all thresholds chosen by one conformal rule.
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

/// ceil((1 - target)(n + 1)): the rank (1-based) among n exchangeable calibration levels whose
/// value, as a threshold, a fresh level exceeds with probability at most target
/// (docs/robustness.md, "The conformal threshold"). May exceed n: then no finite threshold does.
/// The target is clamped to [0, 1] (1: rank 0, every level may be exceeded).
std::size_t conformal_rank(std::size_t n, double target);
/// The smallest n with conformal_rank(n, target) <= n (0 < target < 1).
std::size_t smallest_conformal_sample(double target);
/// The conformal_rank-th smallest of the levels, or nothing when that rank exceeds their number.
std::optional<double> conformal_threshold(std::vector<double> levels, double target);

/// One run for the mean time to a false alarm: its first alarm at `time`, or (alarm false) no
/// alarm up to `time`, the run's end (censored).
struct AlarmTime {
  double time = 0;
  bool alarm = false;
};
/// The Kaplan-Meier restricted mean: the integral over [0, tau] of the Kaplan-Meier estimate of
/// P(first alarm > t) (alarms before censorings at tied times). Without censoring before tau it is
/// the plain mean of min(T, tau). 0 for no runs.
double kaplan_meier_restricted_mean(std::vector<AlarmTime> runs, double tau);

struct MeanTimeToFalseAlarm {
  double restricted_mean_s = 0;  ///< kaplan_meier_restricted_mean over the held-out attack-free runs
  double restricted_to_s = 0;    ///< tau: the run duration (with no alarm the mean is tau: a lower bound)
  int alarms = 0, runs = 0;
};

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
  MeanTimeToFalseAlarm mean_time_to_false_alarm;  ///< on the held-out attack-free runs
  std::vector<DetectorDelays> families;
};

struct CalibrationResult {
  double target_false_alarm_rate = 0;
  double margin = 1;             ///< opt-in factor on the conformal thresholds (> 1 leaves the guarantee)
  std::size_t conformal_rank = 0;  ///< ceil((1 - target)(calibration_runs + 1))
  int calibration_runs = 0, held_out_runs = 0, attacked_runs = 0;
  DetectorEvaluation alarm;                   ///< the chosen threshold and persistence for |theta^|
  std::vector<DetectorEvaluation> candidates; ///< one per persistence of the campaign
  DetectorEvaluation chi_square_nominal;      ///< the anchor with its chi-square threshold
  DetectorEvaluation chi_square_calibrated;   ///< the anchor with a threshold calibrated like the alarm
  DetectorEvaluation cusum;                   ///< the CUSUM anchor, calibrated like the alarm
  double dt = 0;
};

/// Chooses the alarm from the attack-free runs with an even run index (held out: odd): per
/// persistence the conformal threshold (times the campaign's margin), then the persistence with the
/// fewest missed attacks and, among those, the smallest p95 delay; the anchors by the same rule.
/// Throws common::InputError(campaign file, "family", ...) without attack-free runs in both halves,
/// and InputError(campaign file, "runs", ...) when too few calibration runs for the target.
CalibrationResult calibrate(const models::Campaign& campaign, const std::vector<RunRecord>& records,
                            const std::vector<sim::DetectorTrace>& traces);

/// The checks calibrate() makes on the runs before any threshold, from the campaign's draws alone
/// (cheap: no simulation), so that --calibrate refuses before running: InputError(campaign file,
/// "family" | "target_false_alarm_rate" | "runs", ...).
void check_calibration_runs(const models::Campaign& campaign);
/// The same on given counts of calibration, held-out and all runs.
void check_calibration_runs(const models::Campaign& campaign, std::size_t calibration_runs, std::size_t held_out_runs,
                            std::size_t runs);

std::string calibration_json(const CalibrationResult& result);

/// The model file's text with its [alarm] table set to the calibrated threshold and on_steps
/// (clear_threshold keeps its ratio to the threshold, off_steps its value); validated by parsing it
/// back as a model. `label` names the model file in errors.
std::string calibrated_model_text(const std::string& model_text, const std::string& label, const models::Model& model,
                                  double threshold, int on_steps);

}  // namespace spoofguard::campaign
