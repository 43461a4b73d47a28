#pragma once
// Robustness campaigns (docs/robustness.md): the runs of a campaign file, drawn from the campaign
// seed and the run index alone (so any slice of the runs, on any machine, in any order, gives the
// same rows), run in parallel, one row of parameters and metrics per run.
#include <Eigen/Dense>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "spoofguard/models/campaign.hpp"
#include "spoofguard/models/gains_record.hpp"
#include "spoofguard/sim/simulation.hpp"

namespace spoofguard::campaign {

/// The parameters of one run (what runs.csv records before the metrics).
struct RunSetup {
  int run = 0;                  ///< index in [0, campaign.runs)
  std::uint64_t seed = 0;       ///< the run's scenario seed ([noise] seed): every random disturbance
  std::string family;           ///< attack family name
  models::AttackFamily::Kind kind = models::AttackFamily::Kind::kNone;
  double q = 0;                 ///< Q = q I_p in (24); 0: the gains record's own Q
  double noise_std = 0, dropout_rate = 0, speed_scale_error = 0, speed_noise_std = 0;
  double steering_bias = 0, steering_noise_std = 0, wheelbase_error = 0, initial_error = 0;
  std::optional<double> attack_start;  ///< none for the family "none"
  double attack_size = 0;       ///< drift rate [m/s] or amplitude [m]
  double attack_period = 0;     ///< oscillation [s]
  Eigen::VectorXd direction;    ///< unit vector in the q attack channels
  double initial_error_angle = 0;  ///< [rad] direction of the start error in the plane
  /// [[disturbances.channel]] draws, one per output (empty without those tables): each channel's
  /// noise std [m] and dropout rate. Drawn after everything above, so a campaign without them draws
  /// as before. Like the direction, not in runs.csv (its noise_std column is then the largest).
  Eigen::VectorXd channel_noise_std, channel_dropout_rate;
};

/// One row of runs.csv: the setup and the run's metrics (docs/robustness.md defines each column).
struct RunRecord {
  RunSetup setup;
  double rmse_d = 0, rmse_psi = 0;
  double rmse_theta = 0;        ///< RMS over the run of |theta - theta^| (all channels)
  double max_abs_d_after_onset = 0;
  std::optional<double> alarm_delay_s, first_false_alarm_s;
  std::optional<double> chi_square_delay_s, chi_square_first_false_alarm_s;
  double exposure_s = 0;        ///< attack-free time watched before the first false alarm (or onset, or the end)
  int rejected_steps = 0;
  int steps = 0;
};

/// The setup of run `index`, from (campaign.seed, index) alone.
RunSetup draw_run(const models::Campaign& campaign, int index);
/// The base scenario with the run's disturbances and attack (the base's own attack is replaced).
models::Scenario scenario_for(const models::Campaign& campaign, const RunSetup& setup);
/// The gains record of the run's Q choice.
models::GainsRecord gains_for(const models::GainsRecord& base, double q);

/// The runs of shard `shard` (1-based) of `shards`: indices i with i % shards == shard - 1.
std::vector<int> shard_indices(int runs, int shard, int shards);

/// What run_campaign is asked to run; checked before the first run starts.
struct CampaignRunOptions {
  std::vector<int> indices;  ///< run indices, each in [0, the campaign's runs), none twice
  int jobs = 0;              ///< threads, 0: all cores
  /// Throws common::InvalidOption naming "CampaignRunOptions::indices" or "CampaignRunOptions::jobs".
  void validate(int campaign_runs) const;
};

/// Runs the given indices on `jobs` threads (0: all cores); `progress(done, total)` is called from
/// the calling thread only. Rows come back in the order of `indices`. With `traces`, each run's
/// detector trace is kept (same order). Exceptions of a run are rethrown here; the options
/// (indices, jobs) are validated first (CampaignRunOptions::validate).
std::vector<RunRecord> run_campaign(const models::Campaign& campaign, const models::GainsRecord& gains,
                                    const std::vector<int>& indices, int jobs,
                                    const std::function<void(int, int)>& progress,
                                    std::vector<sim::DetectorTrace>* traces = nullptr);

/// runs.csv (header, one row per run sorted by run index, 17 significant digits, empty cell = none).
std::string runs_csv(std::vector<RunRecord> records);
/// Reads runs.csv back exactly; throws common::InputError(label, "line N", ...).
std::vector<RunRecord> parse_runs_csv(const std::string& text, const std::string& label);

/// What identifies a campaign's output: shards can be merged only when these agree.
struct CampaignIdentity {
  std::string name;
  std::string campaign_sha256;
  int runs = 0;
  double duration = 0;
  /// SHA-256 of every resolved input, in this order: "campaign" (the file), "scenario" (the file),
  /// "model" (the model actually run, --model included), "gains" (the record's bytes), "path" (the
  /// expanded waypoints and closedness, 17 significant digits), "tool" (the tool's version string).
  std::vector<std::pair<std::string, std::string>> inputs;
};
/// `gains` is the record the runs use, `tool` the version string of the program that runs them.
CampaignIdentity identity_of(const models::Campaign& campaign, const models::GainsRecord& gains, const std::string& tool);
/// The first input of `b` whose hash differs from `a`'s (or that one of them lacks); empty when all agree.
std::string differing_input(const CampaignIdentity& a, const CampaignIdentity& b);
/// campaign.json of an output folder: the identity (with the input hashes) and which runs the folder holds.
std::string campaign_json(const CampaignIdentity& identity, int shard, int shards);
CampaignIdentity parse_campaign_json(const std::string& text, const std::string& label);

/// summary.json: per attack family and for all runs, median, p95 and max of each metric, and the
/// alarm counts; a function of the rows alone (sorted by run index), so shards merged give the
/// same bytes as one run.
std::string summary_json(const CampaignIdentity& identity, std::vector<RunRecord> records);

/// Linear interpolation between closest ranks (Hyndman-Fan type 7) of sorted values, p in [0, 1].
double percentile(const std::vector<double>& sorted, double p);

}  // namespace spoofguard::campaign
