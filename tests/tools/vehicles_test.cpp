// The shipped vehicles (models/vehicles/, their scenarios and campaigns; docs/vehicles.md), as a user
// runs them: every vehicle file parses as a car_like model with the GNSS position attacked and the
// heading trusted; the path follower's gains are stable at the vehicle's speeds (the follower
// (15)-(16) linearized on the exact straight-path step (D7) of docs/math.md, computed here);
// spoofguard-synth certifies every vehicle by Theorem R (exit 0) and spoofguard-verify, run
// separately, passes on the record it wrote, whose position rows are dead reckoning; each vehicle
// scenario runs on that record with the spoofing detected and the vehicle kept in its lane; each
// vehicle campaign runs on it, the robot's detecting every large step. Synth runs once per vehicle:
// one test covers all that needs the record (each test is its own process under ctest).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "spoofguard/common/error.hpp"
#include "spoofguard/models/campaign.hpp"
#include "spoofguard/models/model.hpp"
#include "spoofguard/models/scenario.hpp"
#include "json_matrix.hpp"
#include "tool_run.hpp"

namespace {

namespace fs = std::filesystem;
namespace sm = spoofguard::models;
using spoofguard::tool_test::matrix;
using spoofguard::tool_test::read;
using spoofguard::tool_test::run_tool;
using spoofguard::tool_test::ToolRun;
using testing::HasSubstr;

const fs::path kSource = SPOOFGUARD_SOURCE_DIR;

std::string quoted(const fs::path& p) { return "'" + p.string() + "'"; }

/// The *.toml files of a folder of the source tree, sorted (globbed, never listed by name).
std::vector<fs::path> toml_files(const fs::path& relative) {
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(kSource / relative)) {
    if (entry.path().extension() == ".toml") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

/// An empty folder of this test process: named by the running test, so that tests run in parallel
/// processes never share one.
fs::path scratch(const std::string& name) {
  return spoofguard::tool_test::scratch(
      std::string("spoofguard_vehicles_test_") + testing::UnitTest::GetInstance()->current_test_info()->name(), name);
}

nlohmann::json check_of(const nlohmann::json& report, const std::string& name) {
  for (const auto& c : report.at("checks")) {
    if (c.at("name") == name) return c;
  }
  return nlohmann::json();
}

/// Spectral radius of the follower (15)-(16) linearized on a straight and stepped as the plant (4)-(6)
/// steps (docs/math.md (D7)): d+ = d + dt v psi, psi+ = psi - dt (k_psi psi + v d).
double follower_spectral_radius(double dt, double v, double k_psi) {
  Eigen::Matrix2d G;
  G << 1.0, dt * v, -dt * v, 1.0 - dt * k_psi;
  return G.eigenvalues().cwiseAbs().maxCoeff();
}

TEST(Vehicles, TheSedanTheTruckAndTheRobotAreShipped) {
  std::vector<std::string> names;
  for (const fs::path& file : toml_files("models/vehicles")) names.push_back(file.stem().string());
  EXPECT_THAT(names, testing::IsSupersetOf(std::vector<std::string>{"highway_sedan", "heavy_truck", "delivery_robot"}));
}

TEST(Vehicles, EveryVehicleFileIsACarLikeModelWithTheGnssPositionAttackedAndTheHeadingTrusted) {
  for (const fs::path& file : toml_files("models/vehicles")) {
    SCOPED_TRACE(file.string());
    const sm::Model model = sm::load_model(file);
    EXPECT_EQ(model.kind, sm::ModelKind::kCarLike);
    EXPECT_EQ(model.name, file.stem().string());  // the scripts find the record by the file's name
    EXPECT_TRUE(model.C.isApprox(Eigen::Matrix3d::Identity()));
    Eigen::MatrixXd phi = Eigen::MatrixXd::Zero(3, 2);
    phi.topRows(2).setIdentity();
    EXPECT_TRUE(model.Phi.isApprox(phi)) << "x, y attacked, the heading not";
    EXPECT_EQ(model.synthesis.certificate, sm::SynthesisCertificate::kRealizable);
    EXPECT_EQ(model.synthesis.objective, sm::SynthesisObjective::kLeak);
    EXPECT_EQ(model.synthesis.dead_reckoning, (std::vector<int>{0, 1}));
  }
}

// The follower's gains suit the vehicle's speed: the linearized loop is stable from walking pace to
// v_max (the speed law (15) slows the vehicle when it is off the path), with a damping
// k_psi / (2 v) of the continuous loop d'' + k_psi d' + v^2 d = 0 between 0.4 and 1.5 at v_max.
TEST(Vehicles, ThePathFollowersGainsAreStableAtEverySpeedUpToVMax) {
  for (const fs::path& file : toml_files("models/vehicles")) {
    SCOPED_TRACE(file.string());
    const sm::Model model = sm::load_model(file);
    for (const double fraction : {0.1, 0.25, 0.5, 0.75, 1.0}) {
      EXPECT_LT(follower_spectral_radius(model.dt, fraction * model.vehicle.v_max, model.vehicle.k_psi), 1.0) << fraction;
    }
    const double damping = model.vehicle.k_psi / (2 * model.vehicle.v_max);
    EXPECT_GT(damping, 0.4);
    EXPECT_LT(damping, 1.5);
  }
}

// The check above can fail: the sedan's v_max (33 m/s) with the paper's k_psi = 2 is an unstable loop.
TEST(Vehicles, TheFollowerCheckRejectsThePapersGainAtTheSedansVMax) {
  EXPECT_GT(follower_spectral_radius(0.02, 33.0, 2.0), 1.0);
}

/// spoofguard-synth on a vehicle file as shipped, then spoofguard-verify on the record it wrote;
/// returns the record (empty on failure, with the failure reported).
fs::path certified_record(const fs::path& file) {
  const fs::path work = scratch(file.stem().string());
  const ToolRun s = run_tool(SPOOFGUARD_SYNTH, quoted(file) + " --out " + quoted(work / "out"), work);
  EXPECT_EQ(s.exit_code, 0) << s.stdout_text << s.stderr_text;
  EXPECT_THAT(s.stdout_text, HasSubstr("outcome        certified"));
  const fs::path record = work / "out" / (sm::load_model(file).name + "_gains.json");
  if (s.exit_code != 0 || !fs::exists(record)) return fs::path();

  const ToolRun v = run_tool(SPOOFGUARD_VERIFY, quoted(file) + " --gains " + quoted(record) +
                                                     " --certificate realizable --quiet --json " + quoted(work / "verify.json"),
                             work);
  EXPECT_EQ(v.exit_code, 0) << v.stdout_text << v.stderr_text;
  if (v.exit_code != 0) return fs::path();
  const nlohmann::json report = nlohmann::json::parse(read(work / "verify.json"));
  const nlohmann::json theorem_r = check_of(report, "realizable");
  EXPECT_EQ(theorem_r.at("verdict"), "pass");
  EXPECT_LT(theorem_r.at("rate").get<double>(), 1.0);
  const nlohmann::json identifiability = check_of(report, "identifiability");
  for (const auto& leak : identifiability.at("leak")) EXPECT_LT(leak.get<double>(), 1e-9);

  // Dead reckoning, read from the record alone: rows x, y of M = K^-1 L^T (p x m = 6 x 3, a row per
  // state of (x, y, phi, w), a column per channel) are zero, and the heading row reads no attacked
  // channel (columns x, y).
  const nlohmann::json gains = nlohmann::json::parse(read(record));
  const Eigen::MatrixXd M = matrix(gains.at("K")).ldlt().solve(matrix(gains.at("L")).transpose());
  EXPECT_EQ(M.rows(), 6);
  if (M.rows() != 6) return record;
  EXPECT_EQ(M.topRows(2).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_LT(M.block(2, 0, 1, 2).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_GT(std::abs(M(2, 2)), 0.0) << "the heading is corrected from its trusted sensor";
  return record;
}

// Half a lane: the spoofed vehicle must not leave its lane. A motorway lane is 3.5 m
// (models/paths/highway_lane_changes.toml); the depot's aisles are taken as 1.5 m wide.
double half_lane(const std::string& scenario_name) {
  return scenario_name.rfind("delivery_robot", 0) == 0 ? 0.75 : 1.75;
}

void expect_scenario_detects_the_spoofing_and_keeps_the_lane(const fs::path& file, const fs::path& record) {
  const sm::Scenario scenario = sm::load_scenario(file);
  const fs::path work = scratch("sim_" + scenario.name);
  const ToolRun run =
      run_tool(SPOOFGUARD_SIM, quoted(file) + " --gains " + quoted(record) + " --no-figures --quiet --out " + quoted(work / "out"), work);
  ASSERT_EQ(run.exit_code, 0) << run.stderr_text;
  const nlohmann::json metrics = nlohmann::json::parse(read(work / "out" / "metrics.json"));
  EXPECT_FALSE(metrics.at("alarm_delay_s").is_null()) << "the spoofing is detected";
  EXPECT_EQ(metrics.at("false_alarm_steps").get<int>(), 0);
  EXPECT_LT(metrics.at("max_abs_d_after_onset").get<double>(), half_lane(scenario.name));
  EXPECT_LT(metrics.at("rmse_d").get<double>(), half_lane(scenario.name) / 2);
}

/// The rows of a runs.csv, each a map from its header's column names.
std::vector<std::map<std::string, std::string>> csv_rows(const std::string& text) {
  std::istringstream lines(text);
  std::string line;
  std::getline(lines, line);
  std::vector<std::string> header;
  for (std::istringstream cells(line); std::getline(cells, line, ',');) header.push_back(line);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(lines, line)) {
    std::map<std::string, std::string> row;
    std::istringstream cells(line);
    for (std::size_t c = 0; c < header.size() && std::getline(cells, row[header[c]], ','); ++c) {
    }
    rows.push_back(row);
  }
  return rows;
}

// The bound on the robot's campaign, derived, not read from any output. A step of amplitude A on the
// GNSS position is a constant attack; with position dead reckoning it leaks nothing into the position
// estimate (docs/math.md 9.3, 10.5), so the attack estimate takes the whole step: |theta^| >= A - e,
// e the dead-reckoning error. The encoder's scale error (at most 0.5 %) makes e at most 0.005 times
// the distance from the start fix, under 0.005 * 30 m = 0.15 m on the depot loop (a closed course within
// 24 m by 14 m); its speed noise (0.01 m/s per 0.1 s step) adds a random walk of
// 0.01 * 0.1 * sqrt(1200) = 0.035 m (one deviation) over the 120 s run; the start error is at most
// 0.05 m. So e < 0.3 m = tau, and with A >= 2 tau, |theta^| > tau from the step on: the alarm, tau for
// 0.5 s, trips in every such run (each step lasts 40 s or more: it starts by 80 s of 120 s).
void expect_large_steps_detected(const fs::path& runs_csv, double threshold) {
  int large_steps = 0;
  for (const auto& row : csv_rows(read(runs_csv))) {
    if (row.at("kind") != "step" || std::stod(row.at("attack_size")) < 2 * threshold) continue;
    ++large_steps;
    EXPECT_FALSE(row.at("alarm_delay_s").empty()) << "step of " << row.at("attack_size") << " m missed in run " << row.at("run");
  }
  EXPECT_GT(large_steps, 10) << "the campaign's runs hold steps of at least twice the threshold";
}

void expect_campaign_runs_on_the_record(const fs::path& file, const fs::path& model_file, const fs::path& record) {
  try {
    (void)sm::load_campaign(file);
    ADD_FAILURE() << "a vehicle scenario names no gains record: the campaign needs one given";
  } catch (const spoofguard::common::InputError& error) {
    EXPECT_THAT(error.what(), HasSubstr("or a gains record given for the campaign"));
  }
  const sm::Campaign campaign = sm::load_campaign(file, record);
  EXPECT_EQ(fs::canonical(campaign.base.model_file), model_file);
  // The robot's campaign in full (about 2 s): its runs carry the bound; the road vehicles' are ten
  // times slower and run 6.
  const bool robot = campaign.name == "delivery_robot";
  const std::string runs = robot ? std::to_string(campaign.runs) : "6";
  const fs::path work = scratch("campaign_" + campaign.name);
  const ToolRun run = run_tool(SPOOFGUARD_SIM, "--campaign " + quoted(file) + " --gains " + quoted(record) + " --runs " + runs +
                                                   " --jobs 2 --no-figures --quiet --out " + quoted(work / "out"),
                               work);
  ASSERT_EQ(run.exit_code, 0) << run.stderr_text;
  const nlohmann::json summary = nlohmann::json::parse(read(work / "out" / "summary.json"));
  EXPECT_EQ(summary.at("all").at("runs").get<int>(), std::stoi(runs));
  if (robot) expect_large_steps_detected(work / "out" / "runs.csv", sm::load_model(model_file).alarm.threshold);
}

// Synth once per vehicle (3 runs for the whole file); every scenario and campaign of a vehicle on it.
TEST(Vehicles, SynthCertifiesEveryVehicleAndItsScenariosAndCampaignRunOnTheRecord) {
  std::map<fs::path, fs::path> records;
  for (const fs::path& file : toml_files("models/vehicles")) {
    SCOPED_TRACE(file.string());
    records[fs::canonical(file)] = certified_record(file);
  }
  const std::vector<fs::path> scenarios = toml_files("models/scenarios/vehicles");
  ASSERT_GE(scenarios.size(), 3u);
  for (const fs::path& file : scenarios) {
    SCOPED_TRACE(file.string());
    const sm::Scenario scenario = sm::load_scenario(file);
    EXPECT_EQ(fs::canonical(scenario.model_file).parent_path(), fs::canonical(kSource / "models/vehicles"));
    EXPECT_TRUE(scenario.gains_file.empty()) << "run on the gains synth certifies, not a shipped record";
    const fs::path record = records[fs::canonical(scenario.model_file)];
    if (!record.empty()) expect_scenario_detects_the_spoofing_and_keeps_the_lane(file, record);
  }
  const std::vector<fs::path> campaigns = toml_files("models/campaigns/vehicles");
  ASSERT_GE(campaigns.size(), 3u);
  for (const fs::path& file : campaigns) {
    SCOPED_TRACE(file.string());
    // models/campaigns/vehicles/NAME.toml is the campaign of models/vehicles/NAME.toml (scripts/vehicle-table).
    const fs::path model_file = fs::canonical(kSource / "models/vehicles" / file.filename());
    const fs::path record = records[model_file];
    if (!record.empty()) expect_campaign_runs_on_the_record(file, model_file, record);
  }
}

}  // namespace
