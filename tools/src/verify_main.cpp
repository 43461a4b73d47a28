// spoofguard-verify: every check of Theorem 2, Theorem R and Assumption 3 on candidate gains (docs/verify.md).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "spoofguard/common/atomic_write.hpp"
#include "spoofguard/models/gains_record.hpp"
#include "spoofguard/models/model.hpp"
#include "spoofguard/models/scenario.hpp"
#include "spoofguard/tools/command_line.hpp"
#include "spoofguard/verify/verification.hpp"

namespace {

using spoofguard::tools::kExitCheckFailed;
using spoofguard::tools::kExitOk;

namespace fs = std::filesystem;
namespace sm = spoofguard::models;
namespace sv = spoofguard::verify;

/// The fields of the options structs spoofguard-verify fills, and the flags that fill them.
const spoofguard::tools::OptionFlags kOptionFlags{
    {"VerifyOptions::scalar", "--scalar"},
    {"VerifyOptions::scenarios", "--scenario"},
    {"ErrorSimulationOptions::seed", "--seed"},
    {"ErrorSimulationOptions::runs", "--runs"},
    {sv::kSdpaFileKey, "--export-sdpa"},
};

}  // namespace

int main(int argc, char** argv) {
  spoofguard::tools::adopt_environment_locale();
  CLI::App app{
      "spoofguard-verify: checks candidate observer gains K, L, Q against a model, eight checks:\n"
      "structure, LMI (27) with a certificate that survives rounding, Assumption 3 (13)-(14) with\n"
      "witnesses, detectability of (Aa, Ca), the alpha condition (32), the error decay by simulation,\n"
      "identifiability (the leak of a step attack into the state estimate), and realizable (Theorem R,\n"
      "the observer that runs; docs/math.md 10) (docs/verify.md).",
      "spoofguard-verify"};
  app.footer("Exit status: 0 every check passed; 1 a check failed or was inconclusive (the table says which\n"
             "and why); 2 bad input, usage or numerical trouble (one line on stderr naming the file, the key\n"
             "and what was expected; nothing is written); 3 internal error.");
  std::string model_file;
  std::string gains_file;
  std::string scalar = "double";
  std::string json_file;
  std::vector<std::string> scenario_files;
  unsigned seed = sv::ErrorSimulationOptions{}.seed;
  int runs = sv::ErrorSimulationOptions{}.runs;
  bool quiet = false;
  std::string certificate = "paper";
  std::string sdpa_file;
  app.add_option("model", model_file, "model file (TOML, docs/model-format.md)")->required();
  app.add_option("--gains", gains_file, "candidate gains record (JSON: model, K, L, Q)")->required();
  app.add_option("--scalar", scalar, "check the gains as held in double or rounded to float")
      ->check(CLI::IsMember({"double", "float"}));
  app.add_option("--json", json_file, "also write the report as JSON to this file");
  app.add_option("--scenario", scenario_files, "scenario(s) whose true trajectories the simulation check uses")
      ->take_all();
  app.add_option("--seed", seed, "seed of the random initial errors of the simulation check");
  app.add_option("--runs", runs, "random initial errors per trajectory of the simulation check (100 to 100000)")
      ->check(CLI::Range(100, 100000));
  app.add_flag("--quiet", quiet, "print only the verdict line");
  app.add_option("--certificate", certificate,
                 "which theorem the verdict rests on: paper (Theorem 2, the printed (22)), realizable (Theorem R, "
                 "the observer that runs) or both")
      ->check(CLI::IsMember({"paper", "realizable", "both"}));
  app.add_option("--export-sdpa", sdpa_file,
                 "also write the semidefinite program of Theorem R for these gains (SDPA sparse format)");
  app.set_version_flag("--version", spoofguard::tools::version_string("spoofguard-verify"));
  if (const auto exit_code = spoofguard::tools::parse_command_line(app, argc, argv, "spoofguard-verify")) {
    return *exit_code;
  }

  return spoofguard::tools::run_main("spoofguard-verify", gains_file, kOptionFlags, [&]() -> int {
    // Validate every input before any work.
    const sm::Model model = sm::load_model(model_file);
    const spoofguard::models::GainsRecord gains = spoofguard::models::load_gains_record(gains_file, model);
    std::vector<fs::path> inputs{model_file, gains_file};
    sv::VerifyOptions options;
    options.scalar = scalar == "float" ? sv::ScalarType::kFloat : sv::ScalarType::kDouble;
    options.error_simulation.seed = seed;
    options.error_simulation.runs = runs;
    for (const std::string& file : scenario_files) {
      sm::Scenario scenario = sm::load_scenario(file);
      sv::require_scenario_of(model, scenario);
      inputs.push_back(scenario.model_file);
      options.scenarios.push_back(std::move(scenario));
      inputs.push_back(file);
    }
    options.certificate = certificate == "both"         ? sv::Certificate::kBoth
                          : certificate == "realizable" ? sv::Certificate::kRealizable
                                                        : sv::Certificate::kPaper;
    if (app.count("--json") > 0) spoofguard::tools::check_output_file(json_file, "--json", inputs);
    if (app.count("--export-sdpa") > 0) spoofguard::tools::check_output_file(sdpa_file, "--export-sdpa", inputs);

    const sv::VerificationReport report = sv::verify_gains(model, gains, options);
    if (app.count("--json") > 0) spoofguard::common::StagedFile(json_file, sv::report_json(report), "--json").commit();
    if (app.count("--export-sdpa") > 0) {
      sv::write_sdpa_text(sv::realizable_sdpa_text(model, gains, options.scalar), sdpa_file);
    }
    if (quiet) {
      std::printf("verdict: %s\n", std::string(sv::to_string(report.verdict)).c_str());
    } else {
      std::fputs(sv::report_table(report).c_str(), stdout);
    }
    return report.verdict == sv::Verdict::kPass ? kExitOk : kExitCheckFailed;
  });
}
