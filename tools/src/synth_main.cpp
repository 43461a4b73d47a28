// spoofguard-synth: observer gains K, L, Q for a model, from LMI (27) solved with Ipopt (or NLopt),
// verified by spoofguard-verify's checks on exactly what is written (docs/synth.md).
#include <CLI/CLI.hpp>
#include <unistd.h>

#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>
#include <string>
#include <utility>
#include <system_error>
#include <vector>

#include "spoofguard/common/error.hpp"
#include "spoofguard/models/model.hpp"
#include "spoofguard/codegen/emitter.hpp"
#include "spoofguard/synth/synthesis.hpp"
#include "spoofguard/tools/command_line.hpp"
#include "spoofguard/common/atomic_write.hpp"
#include "spoofguard/common/gnuplot.hpp"  // run_gnuplot: no shell between a user path and gnuplot



namespace {

using spoofguard::tools::kExitCheckFailed;
using spoofguard::tools::kExitOk;
namespace fs = std::filesystem;
namespace sm = spoofguard::models;
namespace ss = spoofguard::synth;
namespace sv = spoofguard::verify;

// --out: an existing writable directory, or a path whose nearest existing ancestor is one.
void check_out_dir(const fs::path& out) {
  if (out.empty()) throw spoofguard::common::InputError(out.string(), "--out", "expected a directory name");
  std::error_code error;
  fs::path probe = out;
  while (!probe.empty() && !fs::exists(probe, error)) probe = probe.parent_path();
  if (probe.empty()) probe = ".";
  if (!fs::is_directory(probe, error)) {
    throw spoofguard::common::InputError(out.string(), "--out", "expected a directory, but " + probe.string() + " is not one");
  }
  if (::access(probe.c_str(), W_OK) != 0) {
    throw spoofguard::common::InputError(out.string(), "--out", "expected a writable directory, " + probe.string() + " is not writable");
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "spoofguard-synth: observer gains K, L (LMI (27) of Theorem 2, margin maximized with Ipopt or\n"
      "NLopt) and Q (attack-error contraction target, smallest alpha_min of (32)) for a model file;\n"
      "writes <name>_gains.hpp and <name>_gains.json only when spoofguard-verify's checks pass on\n"
      "exactly the record written (docs/synth.md).",
      "spoofguard-synth"};
  app.footer(
      "Exit status: 0 written (certified, or NOT CERTIFIED with --trust-declared-constants); 1 the LMI\n"
      "is infeasible or a check failed (the table says which and why; no header or record is written);\n"
      "2 bad input, usage or numerical trouble (one line on stderr; nothing is written).");
  app.set_version_flag("--version", spoofguard::codegen::synth_generator_string());
  std::string model_file, out_dir, solver = "ipopt", scalar = "double", json_file, sdpa_file;
  bool trust = false, verbose = false;
  int sweep_margins = 0, leak_evaluations = 6000;
  bool emit_dead_reckoning = false;
  app.add_option("MODEL", model_file, "model file (TOML, docs/model-format.md)")->required();
  app.add_option("--out", out_dir, "output directory for <name>_gains.hpp and <name>_gains.json (created if missing)")
      ->required();
  app.add_option("--solver", solver, "ipopt (barrier method, exact Hessian) or nlopt (soft-min of eigenvalues)")
      ->check(CLI::IsMember({"ipopt", "nlopt"}));
  app.add_option("--scalar", scalar, "the scalar the firmware holds the gains in; verify checks them rounded to it")
      ->check(CLI::IsMember({"double", "float"}));
  app.add_option("--json", json_file, "also write the report as JSON to this file (written on exit 0 and 1)");
  app.add_option("--export-sdpa", sdpa_file,
                 "also write the margin problem in SDPA sparse format (CSDP, SDPA, DSDP, MOSEK) to this file");
  app.add_flag("--trust-declared-constants", trust,
               "use declared Assumption-3 constants verify finds invalid; the output is marked NOT CERTIFIED");
  app.add_option("--sweep-margin", sweep_margins,
                 "also minimize the leak at N margins from t*/N to the largest t* and write DIR/tradeoff.csv and "
                 "DIR/tradeoff.png (certified margin against leak; DIR = --out)")
      ->check(CLI::Range(2, 200));
  app.add_option("--leak-evaluations", leak_evaluations,
                 "COBYLA evaluations of each leak minimization (objective leak, each --sweep-margin point; default 6000)")
      ->check(CLI::Range(1, 1000000));
  app.add_flag("--emit-dead-reckoning", emit_dead_reckoning,
               "[synthesis] dead_reckoning: write the dead-reckoning gains although (27) cannot hold for them; the "
               "output is marked NOT CERTIFIED");
  app.add_flag("--verbose", verbose, "solver progress (Ipopt's iteration log, the stages) on stderr");
  if (const auto exit_code = spoofguard::tools::parse_command_line(app, argc, argv, "spoofguard-synth")) {
    return *exit_code;
  }

  return spoofguard::tools::run_reporting_errors("spoofguard-synth", model_file, [&]() -> int {
    const sm::Model model = sm::load_model(model_file);
    const std::vector<fs::path> inputs{model_file};
    check_out_dir(out_dir);
    // The header and the record it would write are outputs too: --json and --export-sdpa may not
    // name them (nor each other), and they may not be folders.
    const fs::path header_file = fs::path(out_dir) / (model.name + "_gains.hpp");
    const fs::path record_file = fs::path(out_dir) / (model.name + "_gains.json");
    for (const fs::path& output : {header_file, record_file}) {
      std::error_code ignored;
      if (fs::is_directory(output, ignored)) {
        throw spoofguard::common::InputError(output.string(), "--out", "expected room for the file " + output.filename().string() +
                                                           ", got a directory of that name");
      }
    }
    auto same_file = [](const fs::path& a, const fs::path& b) {
      std::error_code ignored;
      return fs::weakly_canonical(fs::absolute(a), ignored) == fs::weakly_canonical(fs::absolute(b), ignored);
    };
    std::vector<std::pair<std::string, fs::path>> outputs{{"--out", header_file}, {"--out", record_file}};
    if (app.count("--json") > 0) {
      spoofguard::tools::check_output_file(json_file, "--json", inputs);
      outputs.emplace_back("--json", json_file);
    }
    if (app.count("--export-sdpa") > 0) {
      spoofguard::tools::check_output_file(sdpa_file, "--export-sdpa", inputs);
      outputs.emplace_back("--export-sdpa", sdpa_file);
    }
    for (std::size_t i = 0; i < outputs.size(); ++i) {
      for (std::size_t j = 0; j < i; ++j) {
        if (same_file(outputs[i].second, outputs[j].second)) {
          throw spoofguard::common::InputError(outputs[i].second.string(), outputs[i].first,
                               "expected a file different from the " + outputs[j].first + " output " +
                                   outputs[j].second.string());
        }
      }
    }

    ss::SynthesisOptions options;
    options.solver = solver == "nlopt" ? ss::Solver::kNlopt : ss::Solver::kIpopt;
    options.scalar = scalar == "float" ? sv::ScalarType::kFloat : sv::ScalarType::kDouble;
    options.trust_declared_constants = trust;
    options.export_sdpa = app.count("--export-sdpa") > 0;
    options.sweep_margins = sweep_margins;
    options.accept_dead_reckoning = emit_dead_reckoning;
    options.leak_evaluations = leak_evaluations;
    if (verbose) options.solver_options.log = &std::cerr;
    const ss::SynthesisReport report = ss::synthesize(model, options);

    if (report.outcome == ss::SynthesisOutcome::kSolverFailed) {
      // Exit 2 (numerical trouble): one line, nothing written.
      throw spoofguard::common::NumericalError(report.summary);
    }
    // Stage every output before any is committed: a failure leaves no file behind.
    const bool writes = ss::writes_output(report.outcome);
    if (writes) {
      std::error_code error;
      fs::create_directories(out_dir, error);
      if (error) throw spoofguard::common::InputError(out_dir, "--out", "expected a directory that can be created: " + error.message());
    }
    std::vector<spoofguard::common::StagedFile> staged;
    if (writes) {
      staged.emplace_back(header_file, report.emitted->header_text, "--out");
      staged.emplace_back(record_file, report.emitted->record_text, "--out");
    }
    if (report.sdpa) staged.emplace_back(sdpa_file, *report.sdpa, "--export-sdpa");
    const fs::path tradeoff_csv = fs::path(out_dir) / "tradeoff.csv", tradeoff_gp = fs::path(out_dir) / "tradeoff.gp",
                   tradeoff_png = fs::path(out_dir) / "tradeoff.png";
    if (writes && !report.tradeoff.empty()) {
      std::error_code error;
      fs::create_directories(out_dir, error);
      if (error) throw spoofguard::common::InputError(out_dir, "--out", "expected a directory that can be created: " + error.message());
      staged.emplace_back(tradeoff_csv, ss::tradeoff_csv(report), "--sweep-margin");
      staged.emplace_back(tradeoff_gp, ss::tradeoff_gnuplot_script(report, tradeoff_csv, tradeoff_png), "--sweep-margin");
    }
    if (app.count("--json") > 0) staged.emplace_back(json_file, ss::synthesis_report_json(report), "--json");
    for (spoofguard::common::StagedFile& file : staged) file.commit();
    std::fputs(ss::synthesis_report_table(report).c_str(), stdout);
    if (writes && !report.tradeoff.empty()) {
      std::printf("spoofguard-synth: wrote %s (%zu margins)\n", tradeoff_csv.c_str(), report.tradeoff.size());
      const int status = spoofguard::common::run_gnuplot(tradeoff_gp, fs::path(out_dir) / "gnuplot.log");
      if (status == 0) {
        std::printf("spoofguard-synth: wrote %s\n", tradeoff_png.c_str());
      } else {
        std::printf("spoofguard-synth: %s not drawn (%s); the CSV and %s are written\n", tradeoff_png.c_str(),
                    status < 0 ? "gnuplot is not installed" : "gnuplot failed, see gnuplot.log", tradeoff_gp.c_str());
      }
    }
    if (writes) {
      std::printf("spoofguard-synth: wrote %s\nspoofguard-synth: wrote %s\n", header_file.c_str(), record_file.c_str());
      if (report.outcome == ss::SynthesisOutcome::kNotCertified) {
        std::printf("spoofguard-synth: the gains are NOT CERTIFIED (%s)\n",
                    report.dead_reckoning ? "dead reckoning: (27) cannot hold" : "declared constants trusted");
      }
      return kExitOk;
    }
    std::printf("spoofguard-synth: nothing written\n");
    return kExitCheckFailed;
  });
}
