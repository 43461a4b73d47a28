// spoofguard-sim's campaign commands (docs/robustness.md).
#include "sim_campaign.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>

#include "spoofguard/models/campaign.hpp"
#include "spoofguard/common/error.hpp"
#include "spoofguard/common/input_file.hpp"
#include "spoofguard/common/number_text.hpp"
#include "spoofguard/tools/output_directory.hpp"
#include "spoofguard/common/atomic_write.hpp"
#include "spoofguard/campaign/calibration.hpp"
#include "spoofguard/campaign/campaign.hpp"
#include "spoofguard/campaign/campaign_figures.hpp"
#include "spoofguard/sim/simulation.hpp"



namespace spoofguard::tools {

namespace {

namespace fs = std::filesystem;
namespace sm = spoofguard::models;

/// "I/N" with 1 <= I <= N <= runs.
std::pair<int, int> parse_shard(const std::string& text, int runs) {
  int shard = 0, shards = 0;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%d/%d%c", &shard, &shards, &tail) != 2 || shard < 1 || shard > shards || shards > runs) {
    throw spoofguard::common::InputError("--shard", "--shard",
                         "expected I/N with 1 <= I <= N <= the campaign's " + std::to_string(runs) + " runs, got \"" + text + "\"");
  }
  return {shard, shards};
}

/// A progress bar on stderr, only when stderr is a terminal.
std::function<void(int, int)> progress_bar(bool quiet) {
  if (quiet || !isatty(STDERR_FILENO)) return {};
  return [](int done, int total) {
    constexpr int kWidth = 40;
    const int filled = total > 0 ? done * kWidth / total : kWidth;
    std::fprintf(stderr, "\r[%s%s] %d/%d runs", std::string(static_cast<std::size_t>(filled), '#').c_str(),
                 std::string(static_cast<std::size_t>(kWidth - filled), ' ').c_str(), done, total);
    if (done == total) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  };
}

/// A table cell: `decimals` after the point and the unit, "-" for none (common::text: any locale).
std::string cell(const nlohmann::json& value, int decimals, const char* unit) {
  if (value.is_null()) return "-";
  return common::text::fixed(value.get<double>(), decimals) + unit;
}

void print_summary(const std::string& summary) {
  const nlohmann::json j = nlohmann::json::parse(summary);
  std::printf("%-14s %5s %6s %6s %9s %9s %9s %10s %10s %11s %8s\n", "family", "runs", "false", "missed", "delay_p50",
              "delay_p95", "delay_max", "theta_p50", "theta_p95", "max_d_p95", "chi2_p95");
  auto row = [&](const std::string& name, const nlohmann::json& g) {
    const auto& m = g["metrics"];
    std::printf("%-14s %5d %6d %6s %9s %9s %9s %10s %10s %11s %8s\n", name.c_str(), g["runs"].get<int>(),
                g["alarm"]["false_alarm_runs"].get<int>(),
                g["attacked_runs"].get<int>() > 0 ? std::to_string(g["alarm"]["missed_runs"].get<int>()).c_str() : "-",
                cell(m["alarm_delay_s"]["median"], 2, " s").c_str(), cell(m["alarm_delay_s"]["p95"], 2, " s").c_str(),
                cell(m["alarm_delay_s"]["max"], 2, " s").c_str(), cell(m["rmse_theta"]["median"], 3, " m").c_str(),
                cell(m["rmse_theta"]["p95"], 3, " m").c_str(), cell(m["max_abs_d_after_onset"]["p95"], 2, " m").c_str(),
                cell(m["chi_square_delay_s"]["p95"], 2, " s").c_str());
  };
  for (const auto& [name, group] : j["families"].items()) row(name, group);
  row("all", j["all"]);
  const auto& all = j["all"]["alarm"];
  std::printf("false alarms: %d runs in %s s watched attack-free; mean time to a false alarm: %s\n",
              all["false_alarm_runs"].get<int>(), common::text::fixed(all["watched_s"].get<double>(), 0).c_str(),
              all["mean_time_to_false_alarm_s"].is_null() ? "none seen" : cell(all["mean_time_to_false_alarm_s"], 1, " s").c_str());
}

/// Writes runs.csv, summary.json, campaign.json (all staged before any is committed), then figures.
void write_campaign_output(const fs::path& dir, const std::vector<spoofguard::campaign::RunRecord>& records, const spoofguard::campaign::CampaignIdentity& identity,
                           int shard, int shards, const CampaignCommand& command) {
  const std::string summary = spoofguard::campaign::summary_json(identity, records);
  OutputDirectory output(dir);
  spoofguard::common::StagedFile runs_file(dir / "runs.csv", spoofguard::campaign::runs_csv(records), "out_dir");
  spoofguard::common::StagedFile summary_file(dir / "summary.json", summary, "out_dir");
  spoofguard::common::StagedFile campaign_file(dir / "campaign.json", spoofguard::campaign::campaign_json(identity, shard, shards), "out_dir");
  runs_file.commit();
  summary_file.commit();
  campaign_file.commit();
  output.keep();
  std::string figures_note;
  if (command.no_figures) {
    spoofguard::campaign::remove_campaign_figures(dir);
  } else {
    const spoofguard::sim::FigureOutcome figures = spoofguard::campaign::draw_campaign_figures(records, dir, identity.name);
    if (figures.drawn) figures_note = ", summary.png, noise_sweep.png";
    else std::fprintf(stderr, "spoofguard-sim: warning: no figures: %s\n", figures.reason.c_str());
  }
  if (!command.quiet) {
    print_summary(summary);
    std::printf("wrote %s: runs.csv, summary.json, campaign.json%s\n", dir.string().c_str(), figures_note.c_str());
  }
}

sm::Campaign load(const std::string& campaign_file, const CampaignCommand& command) {
  sm::Campaign campaign = sm::load_campaign(campaign_file, command.gains);
  if (!command.model.empty()) sm::replace_model(campaign, command.model, command.model, "--model");
  if (command.runs > campaign.runs) {
    throw spoofguard::common::InputError(campaign_file, "--runs", "expected at most the campaign's " + std::to_string(campaign.runs) +
                                                      " runs, got " + std::to_string(command.runs));
  }
  if (command.runs > 0) campaign.runs = command.runs;
  return campaign;
}

}  // namespace

int run_campaign_command(const std::string& campaign_file, const CampaignCommand& command) {
  const sm::Campaign campaign = load(campaign_file, command);
  const spoofguard::models::GainsRecord gains = spoofguard::models::load_gains_record(campaign.base.gains_file, campaign.base.model);
  int shard = 1, shards = 1;
  if (!command.shard.empty()) std::tie(shard, shards) = parse_shard(command.shard, campaign.runs);
  const std::vector<int> indices = spoofguard::campaign::shard_indices(campaign.runs, shard, shards);
  const std::vector<spoofguard::campaign::RunRecord> records = spoofguard::campaign::run_campaign(campaign, gains, indices, command.jobs, progress_bar(command.quiet));
  write_campaign_output(command.out_dir, records, spoofguard::campaign::identity_of(campaign, gains, sim_version()), shard, shards, command);
  return 0;
}

int merge_command(const std::vector<std::string>& shard_dirs, const CampaignCommand& command) {
  std::optional<spoofguard::campaign::CampaignIdentity> identity;
  std::vector<spoofguard::campaign::RunRecord> records;
  std::set<int> seen;
  for (const std::string& dir : shard_dirs) {
    const fs::path json_file = fs::path(dir) / "campaign.json", csv_file = fs::path(dir) / "runs.csv";
    const spoofguard::campaign::CampaignIdentity found = spoofguard::campaign::parse_campaign_json(spoofguard::common::read_input_file(json_file), json_file.string());
    if (identity && (found.name != identity->name || found.campaign_sha256 != identity->campaign_sha256 ||
                     found.runs != identity->runs || found.duration != identity->duration)) {
      throw spoofguard::common::InputError(json_file.string(), "campaign_sha256",
                           "expected shards of one campaign (" + identity->name + ", " + identity->campaign_sha256.substr(0, 12) +
                               "...), got " + found.name + ", " + found.campaign_sha256.substr(0, 12) + "...");
    }
    if (identity) {
      const std::string differs = spoofguard::campaign::differing_input(*identity, found);
      if (!differs.empty()) {
        throw spoofguard::common::InputError(dir, "inputs_sha256." + differs,
                             "expected the shard to be run with the same " + differs + " as " + shard_dirs.front() +
                                 " (its SHA-256 differs: another --model, an edited file or another tool version)");
      }
    }
    identity = found;
    for (spoofguard::campaign::RunRecord& r : spoofguard::campaign::parse_runs_csv(spoofguard::common::read_input_file(csv_file), csv_file.string())) {
      if (r.setup.run < 0 || r.setup.run >= found.runs || !seen.insert(r.setup.run).second) {
        throw spoofguard::common::InputError(csv_file.string(), "run", "expected each run index of [0, " + std::to_string(found.runs) +
                                                           ") once over all shards, got run " + std::to_string(r.setup.run) +
                                                           (r.setup.run >= 0 && r.setup.run < found.runs ? " twice" : ""));
      }
      records.push_back(std::move(r));
    }
  }
  if (static_cast<int>(seen.size()) != identity->runs) {
    throw spoofguard::common::InputError(shard_dirs.front(), "--merge",
                         "expected the shards to hold all " + std::to_string(identity->runs) + " runs of the campaign, got " +
                             std::to_string(seen.size()) + " (a shard is missing)");
  }
  write_campaign_output(command.out_dir, records, *identity, 1, 1, command);
  return 0;
}

int calibrate_command(const std::string& campaign_file, const CampaignCommand& command) {
  const sm::Campaign campaign = load(campaign_file, command);
  spoofguard::campaign::check_calibration_runs(campaign);  // refuse before simulating
  const spoofguard::models::GainsRecord gains = spoofguard::models::load_gains_record(campaign.base.gains_file, campaign.base.model);
  std::vector<int> indices(static_cast<std::size_t>(campaign.runs));
  for (int i = 0; i < campaign.runs; ++i) indices[static_cast<std::size_t>(i)] = i;
  std::vector<spoofguard::sim::DetectorTrace> traces;
  const std::vector<spoofguard::campaign::RunRecord> records =
      spoofguard::campaign::run_campaign(campaign, gains, indices, command.jobs, progress_bar(command.quiet), &traces);
  const spoofguard::campaign::CalibrationResult result = spoofguard::campaign::calibrate(campaign, records, traces);
  const std::string model_file = campaign.base.model_file.string();
  const std::string model_text = spoofguard::campaign::calibrated_model_text(spoofguard::common::read_input_file(campaign.base.model_file), model_file,
                                                           campaign.base.model, result.alarm.threshold, result.alarm.persistence);
  const std::string report = spoofguard::campaign::calibration_json(result);

  const fs::path dir(command.out_dir);
  OutputDirectory output(dir);
  const std::string model_name = campaign.base.model_file.filename().string();
  spoofguard::common::StagedFile calibration_file(dir / "calibration.json", report, "out_dir");
  spoofguard::common::StagedFile calibrated_model(dir / model_name, model_text, "out_dir");
  spoofguard::common::StagedFile runs_file(dir / "runs.csv", spoofguard::campaign::runs_csv(records), "out_dir");
  calibration_file.commit();
  calibrated_model.commit();
  runs_file.commit();
  output.keep();
  if (!command.quiet) {
    std::printf("calibrated on %d attack-free runs (held out: %d), target false-alarm rate %s per run of %s s: "
                "each threshold is the conformal rank %zu of the %d calibration levels%s\n",
                result.calibration_runs, result.held_out_runs, common::text::number(result.target_false_alarm_rate, 4).c_str(),
                common::text::fixed(campaign.base.duration, 0).c_str(), result.conformal_rank, result.calibration_runs,
                result.margin != 1 ? (", times the margin " + common::text::number(result.margin, 4) +
                                      " (outside the conformal guarantee)").c_str() : "");
    auto show = [&](const char* name, const spoofguard::campaign::DetectorEvaluation& e) {
      const spoofguard::campaign::MeanTimeToFalseAlarm& m = e.mean_time_to_false_alarm;
      std::printf("%-24s threshold %-10s persistence %3d steps  false alarms: calibration %s, held out %s; "
                  "mean time to a false alarm (Kaplan-Meier, restricted to %s s): %s (%d of %d held-out runs alarm)\n",
                  name, common::text::number(e.threshold, 4).c_str(), e.persistence,
                  common::text::fixed(e.calibration_rate, 4).c_str(), common::text::fixed(e.held_out_rate, 4).c_str(),
                  common::text::fixed(m.restricted_to_s, 0).c_str(), cell(m.restricted_mean_s, 1, " s").c_str(), m.alarms,
                  m.runs);
      for (const auto& f : e.families) {
        std::printf("  %-16s detected %4d/%-4d  early %3d  delay median %7s  p95 %7s  max %7s\n", f.family.c_str(), f.detected,
                    f.runs, f.false_alarm_before_onset,
                    f.delays.empty() ? "-" : cell(spoofguard::campaign::percentile(f.delays, 0.5), 2, " s").c_str(),
                    f.delays.empty() ? "-" : cell(spoofguard::campaign::percentile(f.delays, 0.95), 2, " s").c_str(),
                    f.delays.empty() ? "-" : cell(f.delays.back(), 2, " s").c_str());
      }
    };
    show("alarm |theta^|", result.alarm);
    show("chi-square (nominal)", result.chi_square_nominal);
    show("chi-square (calibrated)", result.chi_square_calibrated);
    show("CUSUM (calibrated)", result.cusum);
    std::printf("wrote %s: calibration.json, %s (the model with the calibrated [alarm]: give it to spoofguard-synth or "
                "spoofguard-emit for the header), runs.csv\n",
                dir.string().c_str(), model_name.c_str());
  }
  return 0;
}

}  // namespace spoofguard::tools
