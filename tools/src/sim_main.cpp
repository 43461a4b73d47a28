// spoofguard-sim: closed-loop simulation of a scenario file (docs/simulation.md).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

// Generated at build time (cmake/SpoofguardGenerateGains.cmake): the paper's gains as given
// (spoofguard::paper_gains) and gains synthesized for the heading-trusted model (spoofguard::heading_gains).
#include "car_like_heading_gains.hpp"
#include "car_like_paper_gains.hpp"
#include "sim_campaign.hpp"
#include "spoofguard/common/atomic_write.hpp"
#include "spoofguard/common/error.hpp"
#include "spoofguard/common/number_text.hpp"
#include "spoofguard/models/gains_record.hpp"
#include "spoofguard/models/scenario.hpp"
#include "spoofguard/sim/simulation.hpp"
#include "spoofguard/sim/simulation_output.hpp"
#include "spoofguard/tools/command_line.hpp"
#include "spoofguard/tools/output_directory.hpp"

namespace sim = spoofguard::sim;

namespace {

using spoofguard::tools::kExitBadInput;
using spoofguard::tools::kExitOk;
using spoofguard::tools::one_line;
using spoofguard::tools::OutputDirectory;

namespace fs = std::filesystem;
namespace sm = spoofguard::models;

/// The fields of the options structs spoofguard-sim fills, and the flags that fill them.
const spoofguard::tools::OptionFlags kOptionFlags{
    {"CampaignRunOptions::jobs", "--jobs"},
    {"CampaignRunOptions::indices", "--shard"},
    {"out_dir", "--out"},  // the output folder, as the libraries (sim's and campaign's figures) and StagedFile name it
};

/// What the command line asked for.
struct SimCommand {
  std::string scenario_file, gains_file, out_dir, json_file;
  bool quiet = false, no_figures = false, compiled = false;
  std::string campaign_file, calibrate_file, shard, campaign_model;
  std::vector<std::string> merge_dirs;
  int jobs = 0, reduced_runs = 0;
};

/// The metrics table (numbers through common::text: the same bytes in every locale).
void print_metrics(const spoofguard::sim::SimulationResult& result, const std::string& name, const std::string& gains) {
  using spoofguard::common::text::fixed;
  const auto& m = result.metrics;
  auto row = [](const std::string& key, const std::string& value) {
    std::printf("%-28s %s\n", key.c_str(), value.c_str());
  };
  row("scenario", name);
  row("gains", gains);
  row("rmse_d", fixed(m.rmse_d, 4) + " m");
  row("rmse_psi", fixed(m.rmse_psi, 4) + " rad");
  for (std::size_t i = 0; i < m.rmse_theta.size(); ++i) {
    row("rmse_theta" + std::to_string(i + 1), fixed(m.rmse_theta[i], 4) + " m");
  }
  row("max_abs_d_after_onset", fixed(m.max_abs_d_after_onset, 3) + " m");
  row("alarm_delay_s", m.alarm_delay_s ? fixed(*m.alarm_delay_s, 2) + " s" : std::string("never raised"));
  row("false_alarm_steps", std::to_string(m.false_alarm_steps));
  row("steps", std::to_string(m.steps) + (m.path_end_reached ? " (path end reached)" : ""));
  row("sim_wall_s", fixed(m.sim_wall_s, 3) + " s");
  row("mean_step_ns", fixed(m.mean_step_ns, 0) + " ns");
}

/// Gains compiled into this tool from a generated header, for --compiled-gains.
struct CompiledGains {
  const char* model_name;
  const char* header;  ///< the generated header's file name, for messages
  /// The gains record generated beside the header: its "provenance" names the SHA-256 of the model
  /// file the header was generated from.
  const char* record_file;
  spoofguard::sim::SimulationResult (*simulate)(const sm::Scenario&);
};

const CompiledGains kCompiledGains[] = {
    {"car_like_paper", "car_like_paper_gains.hpp", SPOOFGUARD_PAPER_GAINS_RECORD,
     [](const sm::Scenario& s) { return spoofguard::sim::simulate(s, spoofguard::gains::car_like_paper::kGains<double>); }},
    {"car_like_heading", "car_like_heading_gains.hpp", SPOOFGUARD_HEADING_GAINS_RECORD,
     [](const sm::Scenario& s) { return spoofguard::sim::simulate(s, spoofguard::gains::car_like_heading::kGains<double>); }},
};

std::string compiled_model_names() {
  std::string names;
  for (const CompiledGains& compiled : kCompiledGains) names += std::string(names.empty() ? "" : ", ") + compiled.model_name;
  return names;
}

/// The model SHA-256 the compiled header was generated from (its record's provenance.model_sha256).
std::string compiled_model_sha256(const CompiledGains& compiled) {
  std::ifstream stream(compiled.record_file);
  nlohmann::json record;
  try {
    if (!stream) throw std::runtime_error("cannot be read");
    record = nlohmann::json::parse(stream);
    const std::string sha = record.at("provenance").at("model_sha256").get<std::string>();
    if (sha.size() != 64) throw std::runtime_error("model_sha256 is not a SHA-256");
    return sha;
  } catch (const std::exception& error) {
    throw spoofguard::common::InputError(compiled.record_file, "provenance.model_sha256",
                         std::string("expected the gains record generated with ") + compiled.header +
                             " when spoofguard-sim was built (" + one_line(error.what()) +
                             "; rebuild spoofguard-sim)");
  }
}

/// The compiled gains for the scenario's model, refused unless they were generated from exactly
/// the scenario's model file.
const CompiledGains& compiled_gains_for(const sm::Scenario& scenario, const std::string& scenario_file) {
  for (const CompiledGains& compiled : kCompiledGains) {
    if (scenario.model.name != compiled.model_name) continue;
    const std::string expected = compiled_model_sha256(compiled);
    if (scenario.model.source_sha256 != expected) {
      throw spoofguard::common::InputError(scenario.model_file.string(), "(file contents)",
                           std::string("expected the model file ") + compiled.header +
                               " was generated from (SHA-256 " + expected + "), got SHA-256 " +
                               scenario.model.source_sha256 +
                               ": rebuild spoofguard-sim to regenerate the header, or run without --compiled-gains");
    }
    return compiled;
  }
  throw spoofguard::common::InputError(scenario_file, "scenario.model",
                       "expected a model whose gains are compiled into spoofguard-sim (" + compiled_model_names() +
                           ") with --compiled-gains, got \"" + scenario.model.name + "\" (" +
                           scenario.model_file.string() + ")");
}

void add_options(CLI::App& app, SimCommand& c) {
  app.footer("Exit status: 0 done; 2 bad input, usage or numerical trouble (one line on stderr naming\n"
             "the file, the key and what was expected; nothing is written), also when --compiled-gains\n"
             "has no header for the scenario's model or the header was generated from another model file;\n"
             "3 internal error.");
  auto* scenario_option = app.add_option("scenario", c.scenario_file, "scenario file (TOML, docs/scenarios.md)");
  auto* campaign_option = app.add_option("--campaign", c.campaign_file,
                                         "run a robustness campaign (TOML, docs/robustness.md): DIR/runs.csv, "
                                         "summary.json, summary.png, noise_sweep.png");
  auto* calibrate_option = app.add_option("--calibrate", c.calibrate_file,
                                          "calibrate the alarm on the campaign's attack-free runs: DIR/calibration.json "
                                          "and the model file with the calibrated [alarm]");
  auto* merge_option = app.add_option("--merge", c.merge_dirs, "merge the output folders of a campaign's shards into --out");
  auto* shard_option = app.add_option("--shard", c.shard, "with --campaign: run the I-th of N disjoint slices (I/N)");
  auto* runs_option = app.add_option("--runs", c.reduced_runs,
                                     "with --campaign/--calibrate: only the first N runs (the same rows as the full "
                                     "campaign's first N)")->check(CLI::PositiveNumber);
  auto* model_option = app.add_option("--model", c.campaign_model,
                 "with --campaign/--calibrate: this model file instead of the scenario's (same name, kind and sizes; "
                 "e.g. the one --calibrate wrote)");
  app.add_option("--jobs", c.jobs, "with --campaign/--calibrate: threads (default: all cores)")->check(CLI::NonNegativeNumber);
  shard_option->needs(campaign_option);
  model_option->excludes(merge_option)->excludes(scenario_option);
  runs_option->excludes(merge_option)->excludes(scenario_option);
  scenario_option->excludes(campaign_option)->excludes(calibrate_option)->excludes(merge_option);
  campaign_option->excludes(calibrate_option)->excludes(merge_option);
  calibrate_option->excludes(merge_option);
  auto* gains_option =
      app.add_option("--gains", c.gains_file,
                     "gains record (JSON) for the scenario, or with --campaign/--calibrate for every run; default: the one "
                     "the scenario names");
  app.add_flag("--compiled-gains", c.compiled,
               "run with the gains compiled into spoofguard-sim from the generated headers (" +
                   compiled_model_names() + "), refused unless generated from the scenario's very model file")
      ->excludes(gains_option);
  app.add_option("--out", c.out_dir, "output directory (created if missing)")->required();
  app.add_option("--json", c.json_file, "also write the metrics (as in DIR/metrics.json) to this file");
  app.add_flag("--quiet", c.quiet, "print only errors and warnings (no metrics table)");
  app.add_flag("--no-figures", c.no_figures, "skip path.png and attack.png (a campaign's summary.png and noise_sweep.png)");
  app.set_version_flag("--version", spoofguard::tools::sim_version());
}

/// The combinations CLI11 cannot express; one line and exit 2 when the command line has none of them.
bool usage_is_valid(const SimCommand& c) {
  if (c.scenario_file.empty() && c.campaign_file.empty() && c.calibrate_file.empty() && c.merge_dirs.empty()) {
    std::fprintf(stderr, "spoofguard-sim: expected a SCENARIO, --campaign, --calibrate or --merge (see --help)\n");
    return false;
  }
  if (c.scenario_file.empty() && (c.compiled || !c.json_file.empty())) {
    std::fprintf(stderr, "spoofguard-sim: --compiled-gains and --json go with a SCENARIO (see --help)\n");
    return false;
  }
  if (!c.merge_dirs.empty() && !c.gains_file.empty()) {
    std::fprintf(stderr, "spoofguard-sim: --gains goes with a SCENARIO, --campaign or --calibrate (see --help)\n");
    return false;
  }
  return true;
}

/// The scenario simulated with the gains the command line chose; `gains_note` says which.
spoofguard::sim::SimulationResult simulate_scenario(const SimCommand& c, const sm::Scenario& scenario,
                                                    std::string& gains_note) {
  if (c.compiled) {
    const CompiledGains& gains = compiled_gains_for(scenario, c.scenario_file);
    gains_note = std::string("compiled ") + gains.header;
    return gains.simulate(scenario);
  }
  const fs::path record_file = c.gains_file.empty() ? scenario.gains_file : fs::path(c.gains_file);
  if (record_file.empty()) {
    throw spoofguard::common::InputError(c.scenario_file, "scenario.gains",
                                         "expected a gains record (here or with --gains), or --compiled-gains");
  }
  const spoofguard::models::GainsRecord gains = spoofguard::models::load_gains_record(record_file, scenario.model);
  gains_note = record_file.string();
  return spoofguard::sim::simulate(scenario, gains);
}

/// One scenario: trajectory.csv, metrics.json (and --json), figures, the metrics table.
int scenario_command(const SimCommand& c) {
  const sm::Scenario scenario = sm::load_scenario(c.scenario_file);
  std::string gains_note;
  const spoofguard::sim::SimulationResult result = simulate_scenario(c, scenario, gains_note);
  const std::string metrics = spoofguard::sim::metrics_json(result, scenario.name);

  // Everything is validated and computed: only now touch the file system. Every file is staged
  // complete before the first one is renamed into place; a failure removes a folder this run made.
  const fs::path dir(c.out_dir);
  OutputDirectory output(dir);
  spoofguard::common::StagedFile trajectory(dir / "trajectory.csv", spoofguard::sim::trajectory_csv(result), "out_dir");
  spoofguard::common::StagedFile metrics_file(dir / "metrics.json", metrics, "out_dir");
  std::optional<spoofguard::common::StagedFile> json_copy;
  if (!c.json_file.empty()) json_copy.emplace(fs::path(c.json_file), metrics, "--json");
  trajectory.commit();
  metrics_file.commit();
  if (json_copy) json_copy->commit();
  output.keep();

  std::string figures_note;
  if (c.no_figures) {
    spoofguard::sim::remove_figures(dir);
  } else {
    const spoofguard::sim::FigureOutcome figures = spoofguard::sim::draw_figures(result, dir, scenario.name);
    if (figures.drawn) {
      figures_note = "; path.png, attack.png";
    } else {
      std::fprintf(stderr, "spoofguard-sim: warning: no figures: %s\n", figures.reason.c_str());
    }
  }
  if (!c.quiet) {
    print_metrics(result, scenario.name, gains_note);
    std::printf("wrote %s: trajectory.csv, metrics.json%s\n", dir.string().c_str(), figures_note.c_str());
  }
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  spoofguard::tools::adopt_environment_locale();
  CLI::App app{
      "spoofguard-sim: closed-loop simulation of the observer (21) with the realizable attack "
      "update (22) and the path-following controller (15)-(16).\nWrites DIR/trajectory.csv, "
      "DIR/metrics.json, DIR/path.png and DIR/attack.png (docs/simulation.md).\nWith --campaign, --merge or "
      "--calibrate: robustness campaigns and the calibrated alarm (docs/robustness.md).",
      "spoofguard-sim"};
  SimCommand c;
  add_options(app, c);
  if (const auto exit_code = spoofguard::tools::parse_command_line(app, argc, argv, "spoofguard-sim")) {
    return *exit_code;
  }
  if (!usage_is_valid(c)) return kExitBadInput;

  // What a message about numerical trouble names: the input of the chosen mode.
  const std::string input_label = !c.scenario_file.empty()   ? c.scenario_file
                                  : !c.campaign_file.empty()  ? c.campaign_file
                                  : !c.calibrate_file.empty() ? c.calibrate_file
                                                              : c.merge_dirs.front();
  return spoofguard::tools::run_main("spoofguard-sim", input_label, kOptionFlags, [&]() -> int {
    const spoofguard::tools::CampaignCommand command{c.out_dir, c.shard, c.jobs, c.quiet, c.no_figures, c.reduced_runs,
                                                     c.campaign_model, c.gains_file};
    if (!c.campaign_file.empty()) return spoofguard::tools::run_campaign_command(c.campaign_file, command);
    if (!c.calibrate_file.empty()) return spoofguard::tools::calibrate_command(c.calibrate_file, command);
    if (!c.merge_dirs.empty()) return spoofguard::tools::merge_command(c.merge_dirs, command);
    return scenario_command(c);
  });
}
