#pragma once
// spoofguard-sim --campaign, --merge and --calibrate (docs/robustness.md). Each validates and
// computes everything before it writes; bad input throws common::InputError (exit 2 in main).
#include <string>
#include <vector>

#include "spoofguard/tools/command_line.hpp"

namespace spoofguard::tools {

/// spoofguard-sim --version ("spoofguard-sim <project version>"); also hashed into campaign.json
/// (shards of different versions do not merge).
inline std::string sim_version() { return version_string("spoofguard-sim"); }

struct CampaignCommand {
  std::string out_dir;
  std::string shard;   ///< "I/N", empty: the whole campaign
  int jobs = 0;        ///< threads, 0: all cores
  bool quiet = false;
  bool no_figures = false;
  int runs = 0;        ///< > 0: only the first `runs` runs (a reduced campaign, the same rows as the full one's first)
  std::string model;   ///< another model file for the campaign (e.g. the calibrated one), empty: the scenario's
  std::string gains;   ///< another gains record for the campaign (e.g. the one synth wrote), empty: the scenario's
};

/// Runs the campaign (or one shard) into out_dir: runs.csv, summary.json, campaign.json, figures.
int run_campaign_command(const std::string& campaign_file, const CampaignCommand& command);
/// Merges the outputs of the shards of one campaign into out_dir, as one run would have written it.
int merge_command(const std::vector<std::string>& shard_dirs, const CampaignCommand& command);
/// Calibrates the alarm on the campaign's attack-free runs: calibration.json, the calibrated model file.
int calibrate_command(const std::string& campaign_file, const CampaignCommand& command);

}  // namespace spoofguard::tools
