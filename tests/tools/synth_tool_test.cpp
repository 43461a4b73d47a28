// spoofguard-synth as a user runs it (docs/synth.md): the heading-trusted model is certified with
// both solvers and verify passes on what was written; the paper's model fails for the reasons
// docs/math.md 5.2 and 7.1 give (invalid declared rho with a witness; with valid constants, the undetectable
// heading); --trust-declared-constants writes gains marked NOT CERTIFIED; bad input exits 2 and
// writes nothing. The written record is checked against (27) assembled independently here.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>

#include "tool_run.hpp"
#include "dense_lmi27.hpp"
#include "json_matrix.hpp"
#include "model_settings.hpp"
#include "sanitizers.hpp"
#include "spoofguard/common/sha256.hpp"
#include "spoofguard/models/model.hpp"

namespace {

namespace fs = std::filesystem;
using spoofguard::tool_test::matrix;
using spoofguard::tool_test::read;
using spoofguard::tool_test::run_tool;
using spoofguard::tool_test::scratch;
using testing::HasSubstr;
using testing::Not;

const std::string kSynth = SPOOFGUARD_SYNTH;
const std::string kVerify = SPOOFGUARD_VERIFY;

std::string source(const std::string& relative) { return std::string(SPOOFGUARD_SOURCE_DIR) + "/" + relative; }
std::string shell_quoted(const fs::path& p) { return "'" + p.string() + "'"; }

bool empty_dir(const fs::path& dir) { return !fs::exists(dir) || fs::is_empty(dir); }

// Field `index` (from 0) of a CSV row without quoting.
std::string csv_field(const std::string& row, std::size_t index) {
  std::istringstream fields(row);
  std::string field;
  for (std::size_t i = 0; i <= index && std::getline(fields, field, ','); ++i) {
  }
  return field;
}

// (27) from the record alone and the model file (dense_lmi27.hpp): returns lambda_max.
double lambda_max_27(const spoofguard::models::Model& model, const nlohmann::json& record) {
  spoofguard::verify::LmiConstants c;
  c.epsilon1 = record.at("epsilon1");
  c.epsilon2 = record.at("epsilon2");
  c.nu = record.at("nu");
  c.rho = record.at("rho");
  c.beta = record.at("beta");
  c.eta = record.at("eta");
  using spoofguard::test_support::dense_lmi27;
  using spoofguard::test_support::lambda_max;
  return lambda_max(dense_lmi27(model, matrix(record.at("K")), matrix(record.at("L")), c));
}

struct Synthesized {
  spoofguard::tool_test::ToolRun run;
  fs::path out;
  nlohmann::json report;
};

Synthesized synthesize(const std::string& name, const std::string& model, const std::string& options) {
  const fs::path work = scratch("synth_tool", name);
  Synthesized s;
  s.out = work / "out";
  const fs::path report = work / "report.json";
  s.run = run_tool(kSynth, shell_quoted(model) + " --out " + shell_quoted(s.out) + " --json " + shell_quoted(report) + " " + options, work);
  if (fs::exists(report)) s.report = nlohmann::json::parse(read(report));
  return s;
}

void expect_certified_heading(const std::string& solver, const std::string& scalar) {
  const std::string model_file = source("models/car_like_heading.toml");
  const Synthesized s = synthesize("heading_" + solver + "_" + scalar, model_file, "--solver " + solver + " --scalar " + scalar);
  ASSERT_EQ(s.run.exit_code, 0) << s.run.stdout_text << s.run.stderr_text;
  EXPECT_THAT(s.run.stdout_text, HasSubstr("outcome        certified"));
  const fs::path header = s.out / "car_like_heading_gains.hpp", record_file = s.out / "car_like_heading_gains.json";
  ASSERT_TRUE(fs::exists(header));
  ASSERT_TRUE(fs::exists(record_file));
  const std::string header_text = read(header);
  EXPECT_THAT(header_text, HasSubstr("#pragma once"));
  EXPECT_THAT(header_text, Not(HasSubstr("NOT CERTIFIED")));
  EXPECT_THAT(header_text, HasSubstr("using Scalar = " + scalar + ";"));
  EXPECT_THAT(header_text, HasSubstr("kCertified = true"));
  EXPECT_THAT(header_text, HasSubstr("kCertifiedByTheorem2 = true;"));
  EXPECT_THAT(header_text, HasSubstr("kAlphaConditionHolds = true;"));
  // certificate "both" (the default) runs check realizable on the record too.
  EXPECT_THAT(header_text, HasSubstr("kCertifiedByTheoremR = true;"));
  EXPECT_THAT(header_text, HasSubstr("kModelSha256[] = \"" + spoofguard::common::sha256_file_hex(model_file) + "\";"));

  // The record alone satisfies (27), recomputed here, by at least the reported margin's order.
  const auto model = spoofguard::models::load_model(model_file);
  const nlohmann::json record = nlohmann::json::parse(read(record_file));
  EXPECT_TRUE(record.at("certified").get<bool>());
  EXPECT_EQ(record.at("solver").get<std::string>(), solver);
  const double t = record.at("t");
  EXPECT_GT(t, 1e-3);  // heading-trusted: a comfortable margin relative to k_max = 1 (docs/math.md 7.3)
  EXPECT_LT(lambda_max_27(model, record), 0.0);
  // "auto" constants are the tight ones for car_like (docs/math.md D19-D21): rho* = dt v_max / 2.
  EXPECT_NEAR(record.at("rho").get<double>(), model.dt * model.vehicle.v_max / 2, 1e-9);
  EXPECT_GT(record.at("alpha_min").get<double>(), 0.0);

  // spoofguard-verify agrees on the written record.
  const spoofguard::tool_test::ToolRun v =
      run_tool(kVerify, shell_quoted(model_file) + " --gains " + shell_quoted(record_file) + " --scalar " + scalar + " --quiet",
               s.out.parent_path());
  EXPECT_EQ(v.exit_code, 0) << v.stdout_text << v.stderr_text;

  EXPECT_EQ(s.report.at("outcome"), "certified");
  EXPECT_EQ(s.report.at("verification").at("verdict"), "pass");
  EXPECT_GT(s.report.at("solve").at("margin").get<double>(), 0.0);
}

TEST(SynthTool, HeadingModelIsCertifiedWithIpopt) { expect_certified_heading("ipopt", "double"); }
TEST(SynthTool, HeadingModelIsCertifiedWithNlopt) { expect_certified_heading("nlopt", "double"); }
TEST(SynthTool, HeadingModelIsCertifiedForFloat) { expect_certified_heading("ipopt", "float"); }

TEST(SynthTool, PaperModelWithDeclaredConstantsFailsWithTheWitness) {
  const Synthesized s = synthesize("paper_declared", source("models/car_like_paper.toml"), "");
  EXPECT_EQ(s.run.exit_code, 1) << s.run.stdout_text << s.run.stderr_text;
  EXPECT_THAT(s.run.stdout_text, HasSubstr("invalid_constants"));
  EXPECT_THAT(s.run.stdout_text, HasSubstr("rho"));
  EXPECT_TRUE(empty_dir(s.out));
  EXPECT_EQ(s.report.at("outcome"), "invalid_constants");
  EXPECT_EQ(s.report.at("assumption3").at("verdict"), "fail");
  // The way out, as the flag on the console and as the options field in the JSON report.
  EXPECT_THAT(s.run.stdout_text, HasSubstr("with --trust-declared-constants the gains are written marked NOT CERTIFIED"));
  EXPECT_THAT(s.report.at("explanation").get<std::string>(),
              HasSubstr("with SynthesisOptions::trust_declared_constants the gains are written marked NOT CERTIFIED"));
  EXPECT_EQ(s.report.at("options"), nlohmann::json::array({"SynthesisOptions::trust_declared_constants"}));
}

TEST(SynthTool, TrustedDeclaredConstantsWriteGainsMarkedNotCertified) {
  const Synthesized s = synthesize("paper_trusted", source("models/car_like_paper.toml"), "--trust-declared-constants");
  ASSERT_EQ(s.run.exit_code, 0) << s.run.stdout_text << s.run.stderr_text;
  EXPECT_THAT(s.run.stdout_text, HasSubstr("written NOT CERTIFIED: declared constants trusted (--trust-declared-constants)"));
  const std::string header_text = read(s.out / "car_like_paper_gains.hpp");
  EXPECT_THAT(header_text, HasSubstr("NOT CERTIFIED"));
  EXPECT_THAT(header_text, HasSubstr("kCertified = false"));
  // (27) holds with the trusted constants, but they violate Assumption 3: Theorem 2 does not apply.
  EXPECT_THAT(header_text, HasSubstr("kCertifiedByTheorem2 = false;"));
  const nlohmann::json record = nlohmann::json::parse(read(s.out / "car_like_paper_gains.json"));
  EXPECT_FALSE(record.at("certified").get<bool>());
  EXPECT_EQ(record.at("rho").get<double>(), -10.0);  // the declared value, trusted
  EXPECT_EQ(s.report.at("outcome"), "not_certified");
}

TEST(SynthTool, PaperSensorsWithValidConstantsNameTheUndetectableHeading) {
  const fs::path work = scratch("synth_tool", "paper_auto_model");
  std::string text = read(source("models/car_like_paper.toml"));
  text = std::regex_replace(text, std::regex(R"(\nrho = [^\n]*)"), "\nrho = \"auto\"");
  text = std::regex_replace(text, std::regex(R"(\nbeta = [^\n]*)"), "\nbeta = \"auto\"");
  text = std::regex_replace(text, std::regex(R"(\neta = [^\n]*)"), "\neta = \"auto\"");
  const fs::path model = work / "paper_auto.toml";
  std::ofstream(model) << text;
  const Synthesized s = synthesize("paper_auto", model.string(), "");
  EXPECT_EQ(s.run.exit_code, 1) << s.run.stdout_text << s.run.stderr_text;
  EXPECT_THAT(s.run.stdout_text, HasSubstr("undetectable"));
  EXPECT_THAT(s.run.stdout_text, HasSubstr("phi"));
  EXPECT_TRUE(empty_dir(s.out));
  EXPECT_EQ(s.report.at("outcome"), "infeasible");
  ASSERT_FALSE(s.report.at("detectability").at("modes").empty());
  EXPECT_NEAR(s.report.at("detectability").at("modes").at(0).at("eigenvalue_real").get<double>(), 1.0, 1e-9);
  // With the paper's sensors no K, L reach a positive margin.
  EXPECT_LE(s.report.at("solve").at("margin").get<double>(), 0.0);
}

TEST(SynthTool, ExportsTheMarginProblemInSdpaFormat) {
  const fs::path work = scratch("synth_tool", "sdpa");
  const fs::path sdpa = work / "heading.dat-s";
  const auto run = run_tool(kSynth, shell_quoted(source("models/car_like_heading.toml")) + " --out " + shell_quoted(work / "out") +
                                        " --export-sdpa " + shell_quoted(sdpa),
                            work);
  ASSERT_EQ(run.exit_code, 0) << run.stderr_text;
  const std::string text = read(sdpa);
  // p = 6: 21 entries of K, 18 of L, epsilon1, epsilon2 and t; blocks 18, 6, 6 and the multiplier box (4).
  EXPECT_THAT(text, HasSubstr("\n42"));
  EXPECT_THAT(text, HasSubstr("18 6 6 -4"));
}

void expect_bad_input(const std::string& name, const std::string& arguments, const std::string& message) {
  const fs::path work = scratch("synth_tool", name);
  const auto run = run_tool(kSynth, arguments + " --out " + shell_quoted(work / "out"), work);
  EXPECT_EQ(run.exit_code, 2) << run.stdout_text << run.stderr_text;
  EXPECT_EQ(spoofguard::tool_test::lines(run.stderr_text), 1) << run.stderr_text;
  EXPECT_THAT(run.stderr_text, HasSubstr(message));
  EXPECT_TRUE(empty_dir(work / "out"));
}

TEST(SynthTool, BadInputExitsTwoWithOneLineAndWritesNothing) {
  expect_bad_input("missing", shell_quoted(source("models/no_such_model.toml")), "no_such_model.toml");
  expect_bad_input("solver", shell_quoted(source("models/car_like_heading.toml")) + " --solver cvx", "--solver");
  expect_bad_input("json_over_input",
                   shell_quoted(source("models/car_like_heading.toml")) + " --json " + shell_quoted(source("models/car_like_heading.toml")),
                   "--json");
  expect_bad_input("sdpa_dir", shell_quoted(source("models/car_like_heading.toml")) + " --export-sdpa /tmp", "--export-sdpa");
}

TEST(SynthTool, OutMustBeADirectory) {
  const fs::path work = scratch("synth_tool", "out_file");
  const fs::path file = work / "a_file";
  std::ofstream(file) << "x";
  const auto run = run_tool(kSynth, shell_quoted(source("models/car_like_heading.toml")) + " --out " + shell_quoted(file), work);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_THAT(run.stderr_text, HasSubstr("--out"));
  EXPECT_EQ(read(file), "x");
}

}  // namespace

namespace {

// The LMI is homogeneous in the normalization: a model normalized at k_max = 1e9 is as solvable as
// at 1 (the solvers work on x / k_max); it once stopped at the start point and said "infeasible".
TEST(SynthTool, CertifiesAtALargeNormalization) {
  const fs::path work = scratch("synth_tool", "k_max_1e9");
  const fs::path model = work / "generic_k_max.toml";
  std::ofstream(model) << read(source("models/generic_example.toml")) << "\n[synthesis]\nk_max = 1e9\nmultiplier_max = 1e12\n";
  const auto run = run_tool(kSynth, shell_quoted(model) + " --out " + shell_quoted(work / "out"), work);
  EXPECT_EQ(run.exit_code, 0) << run.stdout_text << run.stderr_text;
  EXPECT_THAT(run.stdout_text, HasSubstr("outcome        certified"));
}

TEST(SynthTool, OutputsMayNotNameEachOther) {
  const fs::path work = scratch("synth_tool", "collision");
  const auto run = run_tool(kSynth, shell_quoted(source("models/car_like_heading.toml")) + " --out " +
                                        shell_quoted(work / "out") + " --json " +
                                        shell_quoted(work / "out" / "car_like_heading_gains.json"),
                            work);
  EXPECT_EQ(run.exit_code, 2) << run.stdout_text;
  EXPECT_THAT(run.stderr_text, HasSubstr("--json"));
  EXPECT_TRUE(empty_dir(work / "out"));
}

}  // namespace

namespace {

// --sweep-margin: the CSV has one row per margin, t*/N .. t*, every point certified, and the figure is
// drawn (gnuplot is a dependency, scripts/install-deps).
TEST(SynthTool, SweepMarginWritesTheTradeoffCsvAndFigure) {
  const Synthesized s = synthesize("sweep", source("models/car_like_heading.toml"),
                                   "--sweep-margin 2 --leak-evaluations 200");
  ASSERT_EQ(s.run.exit_code, 0) << s.run.stdout_text << s.run.stderr_text;
  const std::string csv = read(s.out / "tradeoff.csv");
  std::istringstream lines(csv);
  std::string header, first, second, extra;
  std::getline(lines, header);
  std::getline(lines, first);
  std::getline(lines, second);
  // x axis: the certified margin (verify's, nu = t/2 written); the search's t is margin_t, and the
  // last column says whose margin it is: (27)'s, Theorem 2.
  EXPECT_EQ(header, "certified_margin,certified,max_leak,leak_theta1,leak_theta2,margin_t,theorem");
  EXPECT_FALSE(std::getline(lines, extra));
  const double t_star = s.report.at("margin_optimal").at("margin").get<double>();
  const double certified_star = s.report.at("margin_optimal").at("certified_margin").get<double>();
  EXPECT_LT(certified_star, t_star);  // the written nu costs margin
  EXPECT_EQ(std::stod(csv_field(second, 0)), certified_star);
  EXPECT_EQ(std::stod(csv_field(second, 5)), t_star);
  EXPECT_GE(std::stod(csv_field(first, 5)), t_star / 2 * (1 - 1e-12));
  EXPECT_GT(std::stod(first), 0.0);
  EXPECT_THAT(read(s.out / "tradeoff.gp"), HasSubstr("set xlabel 'certified margin of LMI (27)"));
  for (const std::string* row : {&first, &second}) {
    EXPECT_EQ(csv_field(*row, 1), "1");
    EXPECT_EQ(csv_field(*row, 6), "2");
  }
  EXPECT_GT(fs::file_size(s.out / "tradeoff.png"), 1000u);
  EXPECT_EQ(s.report.at("tradeoff").size(), 2u);
}

TEST(SynthTool, DeadReckoningIsRefusedThenWrittenNotCertifiedWithConsent) {
  const fs::path work = scratch("synth_tool", "dead_reckoning_model");
  const fs::path model = work / "car_like_heading.toml";
  std::ofstream(model) << read(source("models/car_like_heading.toml"))
                       << "\n[synthesis]\ndead_reckoning = [\"x\", \"y\", \"phi\"]\n";
  const Synthesized refused = synthesize("dead_reckoning_refused", model.string(), "");
  EXPECT_EQ(refused.run.exit_code, 1) << refused.run.stdout_text << refused.run.stderr_text;
  EXPECT_THAT(refused.run.stdout_text, HasSubstr("c1 = nu + epsilon1 rho + epsilon2 beta < 0"));
  EXPECT_THAT(refused.run.stdout_text, HasSubstr("| With --emit-dead-reckoning they are written marked NOT CERTIFIED."));
  EXPECT_THAT(refused.report.at("explanation").get<std::string>(),
              HasSubstr("With SynthesisOptions::accept_dead_reckoning they are written marked NOT CERTIFIED."));
  EXPECT_EQ(refused.report.at("options"), nlohmann::json::array({"SynthesisOptions::accept_dead_reckoning"}));
  EXPECT_TRUE(empty_dir(refused.out));
  const Synthesized written = synthesize("dead_reckoning_written", model.string(), "--emit-dead-reckoning");
  ASSERT_EQ(written.run.exit_code, 0) << written.run.stdout_text << written.run.stderr_text;
  EXPECT_THAT(read(written.out / "car_like_heading_gains.hpp"), HasSubstr("NOT CERTIFIED"));
  EXPECT_EQ(written.report.at("outcome"), "not_certified");
  EXPECT_THAT(written.run.stdout_text, HasSubstr("written NOT CERTIFIED: dead-reckoning gains (--emit-dead-reckoning)"));
  EXPECT_LE(written.report.at("dead_reckoning").at("max_leak").get<double>(), 1e-14);
}

// Options that would be silently dropped are bad input: one line naming the option, exit 2, nothing written.
TEST(SynthTool, DeadReckoningWithSweepMarginIsBadInput) {
  const fs::path work = scratch("synth_tool", "dead_reckoning_sweep_model");
  const fs::path model = work / "car_like_heading.toml";
  std::ofstream(model) << read(source("models/car_like_heading.toml"))
                       << "\n[synthesis]\ndead_reckoning = [\"x\", \"y\", \"phi\"]\n";
  expect_bad_input("dead_reckoning_sweep", shell_quoted(model) + " --emit-dead-reckoning --sweep-margin 2",
                   "spoofguard-synth: --sweep-margin: expected a model without [synthesis] dead_reckoning");
}

TEST(SynthTool, MinMarginWithoutTheLeakObjectiveIsBadInput) {
  const fs::path work = scratch("synth_tool", "min_margin_model");
  const fs::path model = work / "car_like_heading.toml";
  std::ofstream(model) << read(source("models/car_like_heading.toml")) << "\n[synthesis]\nmin_margin = 0.01\n";
  expect_bad_input("min_margin_without_leak", shell_quoted(model),
                   "car_like_heading.toml: synthesis.min_margin: expected only with objective = \"leak\"");
}

// The heading model with the slow attack update of tests/support/slow_attack_update.toml (Q = 2.25 I):
// each attack error contracts by g = 0.2 per step, and with the positions not corrected from the
// attacked channels the quotient keeps the eigenvalue 1 - g = 0.8 at D = 0 (docs/math.md 10.8), so no
// Theorem R margin 1 - rate above 0.2 exists; correcting the positions from the attacked channels
// buys more, and leaks. `synthesis` is appended to its [synthesis] table.
fs::path slow_attack_update_model(const fs::path& work, const std::string& synthesis) {
  const fs::path model = work / "car_like_heading.toml";
  fs::create_directories(work);
  std::ofstream(model) << read(source("models/car_like_heading.toml")) << "\n"
                       << read(source("tests/support/slow_attack_update.toml")) << synthesis;
  return model;
}

// The check named `name` of a spoofguard-verify JSON report (null when absent).
nlohmann::json verify_check(const nlohmann::json& report, const std::string& name) {
  for (const nlohmann::json& c : report.at("checks")) {
    if (c.at("name") == name) return c;
  }
  return nlohmann::json();
}

// The redundant model (a trusted position source every 0.2 s, docs/math.md 10.9): its [synthesis]
// certificate = "realizable" is synthesized and spoofguard-verify, run here on the written record,
// certifies it over the declared sampling pattern (4 modes, N = {0}: full convergence).
// The model the test certifies over its sampling pattern. Release: models/car_like_redundant.toml
// (GNSS attacked, a trusted 5 Hz position source, the heading; about a minute of synthesis and
// verification, nearly all of it the multi-P barrier's Newton steps). Under the sanitizers, where
// that minute grows several times, the same tool path on the smallest model with the same structure:
// one state seen by an attacked channel and by a trusted one sampled every 4th step (4 modes, N = {0}).
struct SampledModel {
  std::string file;
  std::string name;
};
SampledModel sampled_model(const fs::path& work) {
#if defined(SPOOFGUARD_ADDRESS_SANITIZER)
  const fs::path model = work / "scalar_slow_source.toml";
  fs::create_directories(work);
  std::ofstream(model) << "[model]\nname = \"scalar_slow_source\"\nkind = \"generic\"\ndt = 0.05\n"
                          "[linear]\nA = [[1]]\n"
                          "[sensors]\nC = [[1], [1]]\nPhi = [[1], [0]]\nA_f = [[5, 0], [0, 5]]\n"
                          "sample_period = [0.05, 0.2]\n"
                          "[assumption3]\nrho = 0\nbeta = 0\neta = 0\n"
                          "[lmi]\nepsilon1 = \"search\"\nepsilon2 = \"search\"\nnu = \"search\"\n"
                          "[synthesis]\ncertificate = \"realizable\"\n";
  return {model.string(), "scalar_slow_source"};
#else
  (void)work;
  return {source("models/car_like_redundant.toml"), "car_like_redundant"};
#endif
}

TEST(SynthTool, TheRedundantModelIsCertifiedByTheoremROverItsSamplingPattern) {
  const fs::path work = scratch("synth_tool", "redundant");
  const SampledModel model = sampled_model(work / "model");
  const Synthesized s = synthesize("redundant_run", model.file, "");
  ASSERT_EQ(s.run.exit_code, 0) << s.run.stdout_text << s.run.stderr_text;
  EXPECT_EQ(s.report.at("outcome"), "certified");
  EXPECT_EQ(s.report.at("certificate_required"), "realizable");
  const fs::path verified = work / "verify.json";
  const auto run = run_tool(kVerify, shell_quoted(model.file) + " --gains " + shell_quoted(s.out / (model.name + "_gains.json")) +
                                         " --certificate realizable --quiet --json " + shell_quoted(verified), work);
  ASSERT_EQ(run.exit_code, 0) << run.stdout_text << run.stderr_text;
  const nlohmann::json report = nlohmann::json::parse(read(verified));
  const nlohmann::json theorem_r = verify_check(report, "realizable");
  EXPECT_EQ(theorem_r.at("verdict"), "pass");
  EXPECT_EQ(theorem_r.at("neutral_dimension"), 0);
  EXPECT_EQ(theorem_r.at("modes"), 4);  // the trusted source's counter: 0.2 s / 0.05 s
  EXPECT_LT(theorem_r.at("rate").get<double>(), 1.0);
  EXPECT_THAT(theorem_r.at("reason").get<std::string>(), HasSubstr("not random dropouts"));
}

// Objective leak under certificate "realizable" (--certificate overriding the model's "both"), the
// wiring: min_margin 0.15 is below the bound 0.2, so the structured search's point (positions read
// w_phi only: no leak) keeps it and no COBYLA runs; spoofguard-verify, run here on the record, certifies
// it with 1 - rate >= min_margin. The leak search itself is tested in tests/synth/realizable_objectives_test.cpp.
TEST(SynthTool, TheLeakObjectiveUnderCertificateRealizableWritesARecordVerifyCertifiesWithMinMargin) {
  const fs::path work = scratch("synth_tool", "leak_realizable");
  const fs::path model = slow_attack_update_model(work / "model", "objective = \"leak\"\nmin_margin = 0.15\n");
  const Synthesized s = synthesize("leak_realizable_run", model.string(), "--certificate realizable");
  ASSERT_EQ(s.run.exit_code, 0) << s.run.stdout_text << s.run.stderr_text;
  EXPECT_EQ(s.report.at("objective"), "leak");
  EXPECT_EQ(s.report.at("certificate_required"), "realizable");
  EXPECT_EQ(s.report.at("leak_optimal").at("theorem"), "R");
  EXPECT_EQ(s.report.at("leak_search").at("status"), "a start leaks nothing");
  EXPECT_THAT(read(s.out / "car_like_heading_gains.hpp"), HasSubstr("//   objective:      leak (the smallest largest leak"));
  const fs::path verified = work / "verify.json";
  const auto run = run_tool(kVerify, shell_quoted(model) + " --gains " + shell_quoted(s.out / "car_like_heading_gains.json") +
                                         " --certificate realizable --quiet --json " + shell_quoted(verified), work);
  ASSERT_EQ(run.exit_code, 0) << run.stdout_text << run.stderr_text;
  const nlohmann::json report = nlohmann::json::parse(read(verified));
  const nlohmann::json theorem_r = verify_check(report, "realizable");
  EXPECT_EQ(theorem_r.at("verdict"), "pass");
  EXPECT_GE(1.0 - theorem_r.at("rate").get<double>(), 0.15);
  // The record leaks nothing (check 7 at rounding level), less than the margin optimum, which leaks.
  // The check is held in a variable: a range-for over a member of a temporary reads freed memory.
  const nlohmann::json identifiability = verify_check(report, "identifiability");
  double leak = 0;
  for (const auto& l : identifiability.at("leak")) leak = std::max(leak, l.get<double>());
  EXPECT_LT(leak, 1e-9);
  EXPECT_GT(s.report.at("margin_optimal").at("max_leak").get<double>(), 1e-3);
}

TEST(SynthTool, AMinMarginTheDeadReckonedPositionsCannotKeepExitsOneAndWritesNothing) {
  const fs::path work = scratch("synth_tool", "leak_realizable_refused");
  const fs::path model = slow_attack_update_model(
      work / "model", "certificate = \"realizable\"\nobjective = \"leak\"\nmin_margin = 0.3\ndead_reckoning = [\"x\", \"y\"]\n");
  const Synthesized s = synthesize("leak_realizable_refused_run", model.string(), "");
  EXPECT_EQ(s.run.exit_code, 1) << s.run.stdout_text << s.run.stderr_text;
  EXPECT_THAT(s.run.stdout_text, HasSubstr("min_margin = 0.3 is above the largest Theorem R margin found"));
  EXPECT_THAT(s.run.stdout_text, HasSubstr("spoofguard-synth: nothing written"));
  EXPECT_TRUE(empty_dir(s.out));
  EXPECT_EQ(s.report.at("outputs"), nullptr);
}

// A model file that asks for dead reckoning with the leak objective under "realizable" is bad input
// when --certificate both overrides it (those gains are fixed there); so is min_margin >= 1 when
// --certificate realizable overrides a file whose min_margin is a (27) margin.
TEST(SynthTool, OverridingCertificatesThatTheModelFileCannotMeetAreBadInput) {
  const fs::path work = scratch("synth_tool", "certificate_override_model");
  const fs::path leak = work / "leak" / "car_like_heading.toml";
  fs::create_directories(leak.parent_path());
  std::ofstream(leak) << read(source("models/car_like_heading.toml"))
                      << "\n[synthesis]\ncertificate = \"realizable\"\nobjective = \"leak\"\ndead_reckoning = [\"x\", \"y\"]\n";
  expect_bad_input("leak_dead_reckoning_under_both", shell_quoted(leak) + " --certificate both",
                   "car_like_heading.toml: synthesis.dead_reckoning: expected no objective = \"leak\" with it under "
                   "certificate \"paper\" or \"both\"");
  const fs::path margin = work / "margin" / "car_like_heading.toml";
  fs::create_directories(margin.parent_path());
  std::ofstream(margin) << read(source("models/car_like_heading.toml"))
                        << "\n[synthesis]\nobjective = \"leak\"\nmin_margin = 1.5\n";
  expect_bad_input("min_margin_under_realizable", shell_quoted(margin) + " --certificate realizable",
                   "car_like_heading.toml: synthesis.min_margin: expected < 1 under certificate \"realizable\"");
}

// --sweep-margin under "realizable": the same CSV and figure, every point certified by Theorem R.
// With 2 points the first target is half the margin optimum's 1 - rho (0.58 / 2, above the bound 0.2),
// so the first point must correct the positions too: a genuine trade-off point. The last point is the
// margin objective's design, the record written (as under "paper").
TEST(SynthTool, SweepMarginUnderCertificateRealizableWritesTheoremRPoints) {
  const fs::path work = scratch("synth_tool", "sweep_realizable");
  const fs::path model = slow_attack_update_model(work / "model", "certificate = \"realizable\"\n");
  const Synthesized s = synthesize("sweep_realizable_run", model.string(), "--sweep-margin 2 --leak-evaluations 300");
  ASSERT_EQ(s.run.exit_code, 0) << s.run.stdout_text << s.run.stderr_text;
  std::istringstream lines(read(s.out / "tradeoff.csv"));
  std::string header, row;
  std::getline(lines, header);
  EXPECT_EQ(header, "certified_margin,certified,max_leak,leak_theta1,leak_theta2,margin_t,theorem");
  std::vector<std::string> rows;
  while (std::getline(lines, row)) rows.push_back(row);
  ASSERT_EQ(rows.size(), 2u);
  for (const std::string& r : rows) {
    EXPECT_EQ(csv_field(r, 1), "1") << r;
    EXPECT_EQ(csv_field(r, 6), "R") << r;
    // (D30): no certified rate is below the quotient's spectral radius, 1 - rate <= 1 - radius.
    EXPECT_LE(std::stod(csv_field(r, 0)), std::stod(csv_field(r, 5))) << r;
  }
  const double target = std::stod(csv_field(rows.back(), 5)) / 2;
  EXPECT_GT(target, 0.2);
  EXPECT_GE(std::stod(csv_field(rows.front(), 5)), target * (1 - 1e-12));  // i/N of it, formed in rounding
  // The leak does not rise as the margin asked for falls (within kNegligibleLeak, 1e-12: among leaks at
  // rounding level the larger margin is kept), and here it falls: the trade-off is real.
  EXPECT_LT(std::stod(csv_field(rows.front(), 2)), std::stod(csv_field(rows.back(), 2)));
  // The record written is the last point: verify's certified 1 - rate on it is the CSV's.
  ASSERT_TRUE(s.report.at("realizable").is_object());
  EXPECT_EQ(1.0 - s.report.at("realizable").at("rate").get<double>(), std::stod(csv_field(rows.back(), 0)));
  EXPECT_THAT(read(s.out / "tradeoff.gp"), HasSubstr("set xlabel 'certified margin of Theorem R: 1 - rate"));
  EXPECT_GT(fs::file_size(s.out / "tradeoff.png"), 1000u);
}

// --out is "created if missing": a --json inside it is valid before it exists, and is written with it.
TEST(SynthTool, JsonInsideAnOutDirectoryThatDoesNotExistYet) {
  const fs::path work = scratch("synth_tool", "json_in_new_out");
  const fs::path out = work / "new" / "out";
  ASSERT_FALSE(fs::exists(out));
  const auto run = run_tool(kSynth, shell_quoted(source("models/car_like_heading.toml")) + " --out " + shell_quoted(out) +
                                        " --json " + shell_quoted(out / "report.json"), work);
  EXPECT_EQ(run.exit_code, 0) << run.stdout_text << run.stderr_text;
  ASSERT_TRUE(fs::exists(out / "report.json")) << run.stderr_text;
  const nlohmann::json report = nlohmann::json::parse(read(out / "report.json"));
  EXPECT_EQ(report.at("outcome").get<std::string>(), "certified");
  EXPECT_TRUE(fs::exists(out / "car_like_heading_gains.json"));
  // still bad input when --json's folder is not created by --out, and then nothing is made
  const fs::path elsewhere = work / "other" / "report.json";
  expect_bad_input("json_elsewhere", shell_quoted(source("models/car_like_heading.toml")) + " --json " + shell_quoted(elsewhere),
                   "--json");
  EXPECT_FALSE(fs::exists(elsewhere.parent_path()));
}

}  // namespace

namespace {

// A road vehicle beyond walking pace (docs/synth.md, "Advice"): the sedan at 20 Hz, dt 0.05 s,
// wheelbase 2.7 m, v_max 15 m/s, A_f = 10 I, certificate "both" (the default: (27) asked for).
// Theorem 2 refuses it; the advice must name a change that certifies when a user makes it in the
// model file and runs synth again.
TEST(SynthTool, TheSedanAt20HzIsAdvisedAChangeThatCertifiesWhenApplied) {
  using spoofguard::test_support::sedan_54kmh_model_text;
  using spoofguard::test_support::with_setting;
  const fs::path work = scratch("synth_tool", "sedan_20hz");
  const fs::path model = work / "sedan.toml";
  const std::string text = sedan_54kmh_model_text(0.05, 10);
  std::ofstream(model) << text;
  const Synthesized refused = synthesize("sedan_20hz_refused", model.string(), "");
  ASSERT_EQ(refused.run.exit_code, 1) << refused.run.stdout_text << refused.run.stderr_text;
  EXPECT_THAT(refused.run.stdout_text,
              HasSubstr("  advice         the first change, in a fixed order of preference, that certifies: "));
  const nlohmann::json& advice = refused.report.at("advice");
  ASSERT_TRUE(advice.is_array()) << refused.report.dump(2);
  ASSERT_FALSE(refused.report.at("advice_nearest").is_null()) << refused.run.stdout_text;
  const nlohmann::json& nearest = advice.at(refused.report.at("advice_nearest").get<std::size_t>());
  EXPECT_TRUE(nearest.at("certifies").get<bool>());
  EXPECT_EQ(nearest.at("result"), "certified");
  EXPECT_TRUE(nearest.at("option").is_null());  // the certificate came from the model file
  bool to_realizable = false;
  for (const nlohmann::json& setting : nearest.at("settings")) {
    to_realizable = to_realizable || setting.at("key") == "synthesis.certificate";
  }
  const bool says_27_given_up =
      refused.report.at("advice_conclusion").get<std::string>().find("gives up the paper's certificate (27)") !=
      std::string::npos;
  EXPECT_EQ(says_27_given_up, to_realizable) << refused.report.at("advice_conclusion");
  for (const nlohmann::json& trial : advice) {
    EXPECT_TRUE(trial.contains("change") && trial.contains("result")) << trial.dump();
  }
  // Apply it to the file as a user would and run synth again: certified, exit 0.
  std::string changed = text;
  for (const nlohmann::json& setting : nearest.at("settings")) {
    changed = with_setting(changed, setting.at("key").get<std::string>(), setting.at("value").get<std::string>());
  }
  const fs::path changed_model = work / "sedan_changed.toml";
  std::ofstream(changed_model) << changed;
  const Synthesized applied = synthesize("sedan_20hz_applied", changed_model.string(), "--no-advice");
  EXPECT_EQ(applied.run.exit_code, 0) << nearest.dump(2) << applied.run.stdout_text << applied.run.stderr_text;
  EXPECT_EQ(applied.report.at("outcome"), "certified");
  EXPECT_TRUE(applied.report.at("advice").is_null());
}

// The sedan at 50 Hz with A_f = 25 I: (27) is feasible, and the checks of the observer that runs
// scale with its slowest mode and its own scales (docs/verify.md, (V9)-(V11)): it is certified
// (the step run on theta1 used to stop at a fixed 20000 steps and refuse it as inconclusive), and
// the leak from the projector and the one from the simulated step run, two independent routes,
// agree to well within the (V10) tolerance.
TEST(SynthTool, TheSedanAt50HzIsNotRefusedAsInconclusive) {
  const fs::path work = scratch("synth_tool", "sedan_50hz");
  const fs::path model = work / "sedan.toml";
  std::ofstream(model) << spoofguard::test_support::sedan_54kmh_model_text(0.02, 25);
  const Synthesized s = synthesize("sedan_50hz_run", model.string(), "--no-advice");
  ASSERT_EQ(s.run.exit_code, 0) << s.run.stdout_text << s.run.stderr_text;
  EXPECT_EQ(s.report.at("outcome"), "certified");
  ASSERT_FALSE(s.report.at("verification").is_null()) << s.run.stdout_text;
  for (const nlohmann::json& check : s.report.at("verification").at("checks")) {
    EXPECT_EQ(check.at("verdict"), "pass") << check.dump(2);
  }
  bool compared = false;
  for (const nlohmann::json& check : s.report.at("verification").at("checks")) {
    if (check.at("name") != "identifiability") continue;
    const nlohmann::json& leak = check.at("leak");
    const nlohmann::json& simulated = check.at("leak_simulated");
    ASSERT_TRUE(simulated.is_array()) << check.dump(2);
    ASSERT_EQ(leak.size(), simulated.size());
    for (std::size_t j = 0; j < leak.size(); ++j) {
      EXPECT_LE(std::abs(leak[j].get<double>() - simulated[j].get<double>()), 1e-5) << check.dump(2);
    }
    compared = true;
  }
  EXPECT_TRUE(compared) << "no identifiability check in the report";
}

}  // namespace
