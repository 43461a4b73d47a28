// spoofguard-synth: observer gains K, L, Q for a model, from LMI (27) solved with Ipopt (or NLopt),
// verified by spoofguard-verify's checks on exactly what is written (docs/synth.md).
#include <CLI/CLI.hpp>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "spoofguard/codegen/emitter.hpp"
#include "spoofguard/common/atomic_write.hpp"
#include "spoofguard/common/error.hpp"
#include "spoofguard/common/gnuplot.hpp"  // run_gnuplot: no shell between a user path and gnuplot
#include "spoofguard/models/model.hpp"
#include "spoofguard/synth/sdpa_export.hpp"
#include "spoofguard/synth/synthesis.hpp"
#include "spoofguard/tools/command_line.hpp"

namespace {

using spoofguard::tools::kExitCheckFailed;
using spoofguard::tools::kExitOk;
namespace fs = std::filesystem;
namespace sm = spoofguard::models;
namespace ss = spoofguard::synth;
namespace sv = spoofguard::verify;

/// The fields of the options structs spoofguard-synth fills, and the flags that fill them.
const spoofguard::tools::OptionFlags kOptionFlags{
    {"SynthesisOptions::solver", "--solver"},
    {"SynthesisOptions::scalar", "--scalar"},
    {"SynthesisOptions::export_sdpa", "--export-sdpa"},
    {"SynthesisOptions::sweep_margins", "--sweep-margin"},
    {"SynthesisOptions::leak_evaluations", "--leak-evaluations"},
    {"SynthesisOptions::accept_dead_reckoning", "--emit-dead-reckoning"},
    {"SynthesisOptions::trust_declared_constants", "--trust-declared-constants"},
    {"SynthesisOptions::certificate", "--certificate"},
    {"SynthesisOptions::out_dir", "--out"},
    {"out_dir", "--out"},  // codegen::write_emitted names its out_dir argument
    {ss::kSdpaFileKey, "--export-sdpa"},
};

/// What the command line asked for.
struct SynthCommand {
  std::string model_file, out_dir, solver = "ipopt", scalar = "double", json_file, sdpa_file;
  bool json = false, sdpa = false;
  bool trust = false, verbose = false, emit_dead_reckoning = false, no_advice = false, fixed_dt = false;
  int sweep_margins = 0, leak_evaluations = 6000;
  std::string certificate;  ///< empty: the model's [synthesis] certificate
};

/// Where the outputs go; checked before any work.
struct OutputFiles {
  fs::path header, record, tradeoff_csv, tradeoff_gp, tradeoff_png;
};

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

void add_options(CLI::App& app, SynthCommand& c) {
  app.footer(
      "Exit status: 0 written (certified, or NOT CERTIFIED with --trust-declared-constants); 1 the LMI\n"
      "is infeasible or a check failed (the table says which and why; no header or record is written);\n"
      "2 bad input, usage or numerical trouble (one line on stderr; nothing is written); 3 internal error.");
  app.set_version_flag("--version", spoofguard::codegen::synth_generator_string());
  app.add_option("MODEL", c.model_file, "model file (TOML, docs/model-format.md)")->required();
  app.add_option("--out", c.out_dir, "output directory for <name>_gains.hpp and <name>_gains.json (created if missing)")
      ->required();
  app.add_option("--solver", c.solver, "ipopt (barrier method, exact Hessian) or nlopt (soft-min of eigenvalues)")
      ->check(CLI::IsMember({"ipopt", "nlopt"}));
  app.add_option("--scalar", c.scalar, "the scalar the firmware holds the gains in; verify checks them rounded to it")
      ->check(CLI::IsMember({"double", "float"}));
  app.add_option("--json", c.json_file, "also write the report as JSON to this file (written on exit 0 and 1)");
  app.add_option("--export-sdpa", c.sdpa_file,
                 "also write the margin problem in SDPA sparse format (CSDP, SDPA, DSDP, MOSEK) to this file");
  app.add_flag("--trust-declared-constants", c.trust,
               "use declared Assumption-3 constants verify finds invalid; the output is marked NOT CERTIFIED");
  app.add_option("--sweep-margin", c.sweep_margins,
                 "also minimize the leak at N margins from t*/N to the largest t* and write DIR/tradeoff.csv and "
                 "DIR/tradeoff.png (certified margin against leak; DIR = --out; under --certificate realizable the "
                 "margin is Theorem R's, 1 - rate)")
      ->check(CLI::Range(2, 200));
  app.add_option("--leak-evaluations", c.leak_evaluations,
                 "COBYLA evaluations of each leak minimization (objective leak, each --sweep-margin point; default "
                 "6000); under --certificate realizable the budget of each COBYLA run, of which a search makes up to "
                 "33 (3 starts, each with up to 10 restarts) per point, and objective leak up to 6 searches")
      ->check(CLI::Range(1, 1000000));
  app.add_flag("--emit-dead-reckoning", c.emit_dead_reckoning,
               "[synthesis] dead_reckoning: write the dead-reckoning gains although (27) cannot hold for them; the "
               "output is marked NOT CERTIFIED");
  app.add_option("--certificate", c.certificate,
                 "which theorem the gains must satisfy, overriding [synthesis] certificate: paper (Theorem 2: (27) and "
                 "(32), the printed (22)), realizable (Theorem R, the observer that runs) or both (the default)")
      ->check(CLI::IsMember({"paper", "realizable", "both"}));
  app.add_flag("--no-advice", c.no_advice,
               "on a refusal, do not search what to change (by default synth tries up to 8 changes of A_f, dt, the "
               "certificate and the trusted sensors, each a whole synthesis, and reports the first that certifies, in a fixed order of preference)");
  app.add_flag("--fixed-dt", c.fixed_dt, "the sample time is fixed (by the hardware): the advice leaves dt alone");
  app.add_flag("--verbose", c.verbose, "solver progress (Ipopt's iteration log, the stages) on stderr");
}

/// The header and the record are outputs too: --json and --export-sdpa may not name them (nor each
/// other), and they may not be folders.
OutputFiles check_outputs(const SynthCommand& c, const sm::Model& model) {
  const std::vector<fs::path> inputs{c.model_file};
  check_out_dir(c.out_dir);
  const fs::path dir(c.out_dir);
  const OutputFiles files{dir / (model.name + "_gains.hpp"), dir / (model.name + "_gains.json"), dir / "tradeoff.csv",
                          dir / "tradeoff.gp", dir / "tradeoff.png"};
  for (const fs::path& output : {files.header, files.record}) {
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
  std::vector<std::pair<std::string, fs::path>> outputs{{"--out", files.header}, {"--out", files.record}};
  if (c.json) {
    spoofguard::tools::check_output_file(c.json_file, "--json", inputs, c.out_dir);
    outputs.emplace_back("--json", c.json_file);
  }
  if (c.sdpa) {
    spoofguard::tools::check_output_file(c.sdpa_file, "--export-sdpa", inputs, c.out_dir);
    outputs.emplace_back("--export-sdpa", c.sdpa_file);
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
  return files;
}

ss::SynthesisOptions options_of(const SynthCommand& c) {
  ss::SynthesisOptions options;
  options.solver = c.solver == "nlopt" ? ss::Solver::kNlopt : ss::Solver::kIpopt;
  options.scalar = c.scalar == "float" ? sv::ScalarType::kFloat : sv::ScalarType::kDouble;
  options.trust_declared_constants = c.trust;
  options.export_sdpa = c.sdpa;
  options.sweep_margins = c.sweep_margins;
  options.accept_dead_reckoning = c.emit_dead_reckoning;
  options.leak_evaluations = c.leak_evaluations;
  if (c.certificate == "paper") options.certificate = sm::SynthesisCertificate::kPaper;
  if (c.certificate == "realizable") options.certificate = sm::SynthesisCertificate::kRealizable;
  if (c.certificate == "both") options.certificate = sm::SynthesisCertificate::kBoth;
  if (c.verbose) options.solver_options.log = &std::cerr;
  options.advice.search = !c.no_advice;
  options.advice.sample_time_may_change = !c.fixed_dt;
  return options;
}

void create_out_dir(const std::string& out_dir) {
  std::error_code error;
  fs::create_directories(out_dir, error);
  if (error) throw spoofguard::common::InputError(out_dir, "--out", "expected a directory that can be created: " + error.message());
}

/// Stages every output before any is committed: a failure leaves no file behind.
void write_outputs(const SynthCommand& c, const OutputFiles& files, const ss::SynthesisReport& report) {
  const bool writes = ss::writes_output(report.outcome);
  if (writes) create_out_dir(c.out_dir);
  // --json and --export-sdpa may sit in --out (or a folder it creates): they are written on exit 1 too.
  for (const std::string* file : {c.json ? &c.json_file : nullptr, report.sdpa ? &c.sdpa_file : nullptr}) {
    if (file != nullptr && fs::path(*file).has_parent_path() && !fs::exists(fs::path(*file).parent_path())) {
      create_out_dir(c.out_dir);
    }
  }
  std::vector<spoofguard::common::StagedFile> staged;
  if (writes) {
    staged.emplace_back(files.header, report.emitted->header_text, "--out");
    staged.emplace_back(files.record, report.emitted->record_text, "--out");
  }
  if (report.sdpa) staged.emplace_back(c.sdpa_file, *report.sdpa, "--export-sdpa");
  if (writes && !report.tradeoff.empty()) {
    staged.emplace_back(files.tradeoff_csv, ss::tradeoff_csv(report), "--sweep-margin");
    staged.emplace_back(files.tradeoff_gp, ss::tradeoff_gnuplot_script(report, files.tradeoff_csv, files.tradeoff_png),
                        "--sweep-margin");
  }
  if (c.json) staged.emplace_back(c.json_file, ss::synthesis_report_json(report), "--json");
  for (spoofguard::common::StagedFile& file : staged) file.commit();
}

/// The table, what was written, and the trade-off figure (drawn after the files are in place).
int report_outcome(const SynthCommand& c, const OutputFiles& files, const ss::SynthesisReport& report) {
  const bool writes = ss::writes_output(report.outcome);
  std::fputs(ss::synthesis_report_table(report, kOptionFlags).c_str(), stdout);
  if (writes && !report.tradeoff.empty()) {
    std::printf("spoofguard-synth: wrote %s (%zu margins)\n", files.tradeoff_csv.c_str(), report.tradeoff.size());
    const int status = spoofguard::common::run_gnuplot(files.tradeoff_gp, fs::path(c.out_dir) / "gnuplot.log");
    if (status == 0) {
      std::printf("spoofguard-synth: wrote %s\n", files.tradeoff_png.c_str());
    } else {
      std::printf("spoofguard-synth: %s not drawn (%s); the CSV and %s are written\n", files.tradeoff_png.c_str(),
                  status < 0 ? "gnuplot is not installed" : "gnuplot failed, see gnuplot.log", files.tradeoff_gp.c_str());
    }
  }
  if (!writes) {
    std::printf("spoofguard-synth: nothing written\n");
    return kExitCheckFailed;
  }
  std::printf("spoofguard-synth: wrote %s\nspoofguard-synth: wrote %s\n", files.header.c_str(), files.record.c_str());
  if (report.outcome == ss::SynthesisOutcome::kNotCertified) {
    std::printf("spoofguard-synth: the gains are NOT CERTIFIED (%s)\n",
                report.dead_reckoning ? "dead reckoning: (27) cannot hold" : "declared constants trusted");
  }
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  spoofguard::tools::adopt_environment_locale();
  CLI::App app{
      "spoofguard-synth: observer gains K, L (LMI (27) of Theorem 2, margin maximized with Ipopt or\n"
      "NLopt) and Q (attack-error contraction target, smallest alpha_min of (32)) for a model file;\n"
      "writes <name>_gains.hpp and <name>_gains.json only when spoofguard-verify's checks pass on\n"
      "exactly the record written (docs/synth.md).",
      "spoofguard-synth"};
  SynthCommand command;
  add_options(app, command);
  if (const auto exit_code = spoofguard::tools::parse_command_line(app, argc, argv, "spoofguard-synth")) {
    return *exit_code;
  }
  command.json = app.count("--json") > 0;
  command.sdpa = app.count("--export-sdpa") > 0;

  return spoofguard::tools::run_main("spoofguard-synth", command.model_file, kOptionFlags, [&]() -> int {
    const sm::Model model = sm::load_model(command.model_file);
    const OutputFiles files = check_outputs(command, model);
    const ss::SynthesisReport report = ss::synthesize(model, options_of(command));
    if (report.outcome == ss::SynthesisOutcome::kSolverFailed) {
      // Exit 2 (numerical trouble): one line, nothing written.
      throw spoofguard::common::NumericalError(report.summary);
    }
    write_outputs(command, files, report);
    return report_outcome(command, files, report);
  });
}
