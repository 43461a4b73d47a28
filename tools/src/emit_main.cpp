// spoofguard-emit MODEL.toml --gains RECORD.json --out DIR [--header-only-path]
// Renders the given gains into a C++ header and a JSON gains record, without verifying them.
// Exit 0: written; 2: bad input, usage or numerical trouble (one line on stderr, nothing written);
// 3: internal error.
#include <CLI/CLI.hpp>
#include <iostream>
#include <string>

#include "spoofguard/codegen/emitter.hpp"
#include "spoofguard/models/gains_record.hpp"
#include "spoofguard/models/model.hpp"
#include "spoofguard/tools/command_line.hpp"

namespace codegen = spoofguard::codegen;
namespace models = spoofguard::models;

namespace {

using spoofguard::tools::kExitOk;

/// The fields codegen names in its errors, and the flags that fill them: the output folder
/// (codegen::write_emitted's out_dir).
const spoofguard::tools::OptionFlags kOptionFlags{{"out_dir", "--out"}};

}  // namespace

int main(int argc, char** argv) {
  spoofguard::tools::adopt_environment_locale();
  CLI::App app{
      "spoofguard-emit: write the C++ gains header <name>_gains.hpp and the JSON gains record\n"
      "<name>_gains.json for a model file and GIVEN candidate gains K, L, Q.",
      "spoofguard-emit"};
  app.footer(
      "The gains are emitted as given and NOT verified: nothing here checks Theorem 2 or\n"
      "Assumption 3 (the paper's printed gains, for one, cannot be certified; see\n"
      "docs/math.md). Check a record with spoofguard-verify; spoofguard-synth\n"
      "searches for gains and verifies them.\n"
      "Exit status: 0 written; 2 bad input, usage or numerical trouble (one line on stderr\n"
      "naming the file, the key and what was expected; nothing is written); 3 internal error.");
  app.set_version_flag("--version", codegen::generator_string());

  std::string model_file;
  std::string gains_file;
  std::string out_dir;
  bool header_only_path = false;
  app.add_option("MODEL", model_file, "model file (TOML, docs/model-format.md)")->required();
  app.add_option("--gains", gains_file,
                 "gains record (JSON): {\"model\": name, \"K\": p x p, \"L\": m x p, \"Q\": p x p}")
      ->required();
  app.add_option("--out", out_dir, "output directory (created if missing)")->required();
  app.add_flag("--header-only-path", header_only_path,
               "print only the path of the written header on stdout (for scripts)");

  if (const auto exit_code = spoofguard::tools::parse_command_line(app, argc, argv, "spoofguard-emit")) {
    return *exit_code;
  }

  return spoofguard::tools::run_main("spoofguard-emit", gains_file, kOptionFlags, [&]() -> int {
    // Validate and compute everything before the first byte is written.
    const models::Model model = models::load_model(model_file);
    const models::GainsRecord record = models::load_gains_record(gains_file, model);
    const codegen::EmittedGains emitted = codegen::render_gains(model, record);
    const codegen::WrittenFiles written = codegen::write_emitted(emitted, out_dir);
    if (header_only_path) {
      std::cout << written.header.string() << "\n";
    } else {
      std::cout << "spoofguard-emit: wrote " << written.header.string() << "\n"
                << "spoofguard-emit: wrote " << written.record.string() << "\n"
                << "spoofguard-emit: gains emitted as given, not verified "
                   "(run spoofguard-verify on the record)\n";
    }
    return kExitOk;
  });
}
