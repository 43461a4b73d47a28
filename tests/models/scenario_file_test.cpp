// Scenario files: the four paper scenarios (path, initial state, attack profile) and bad input.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <string>

#include "spoofguard/common/error.hpp"
#include "spoofguard/models/scenario.hpp"

namespace sm = spoofguard::models;
using ::testing::HasSubstr;

namespace {

const std::filesystem::path kSource = SPOOFGUARD_SOURCE_DIR;
const std::filesystem::path kScenarios = kSource / "models/scenarios";

// Distance from a point to a polyline (brute force over every segment, closing one included).
double distance_to_path(const sm::PathSpec& path, const Eigen::Vector2d& p) {
  const auto& w = path.waypoints;
  const std::size_t segments = path.closed ? w.size() : w.size() - 1;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < segments; ++i) {
    const Eigen::Vector2d a = w[i];
    const Eigen::Vector2d b = w[(i + 1) % w.size()];
    const double t = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
    best = std::min(best, (a + t * (b - a) - p).norm());
  }
  return best;
}

// Radius of the circle through three points (inf when collinear).
double circumradius(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  const double cross = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
  if (std::abs(cross) < 1e-12) return std::numeric_limits<double>::infinity();
  return (b - a).norm() * (c - b).norm() * (a - c).norm() / (2.0 * std::abs(cross));
}

std::string write_temp(const std::string& name, const std::string& text) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "spoofguard_scenario_test";
  std::filesystem::create_directories(dir);
  const std::filesystem::path file = dir / name;
  std::ofstream(file) << text;
  return file.string();
}

std::string scenario_error(const std::string& name, const std::string& text) {
  const std::string file = write_temp(name, text);
  try {
    sm::load_scenario(file);
  } catch (const spoofguard::common::InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("WRONG EXCEPTION TYPE: ") + e.what();
  }
  return "NO ERROR";
}

// A valid scenario text with absolute model path; `replace` swaps one line for another.
std::string valid_text() {
  return "[scenario]\n"
         "name = \"t\"\n"
         "model = \"" + (kSource / "models/car_like_paper.toml").string() + "\"\n"
         "duration = 10.0\n"
         "feedback = \"observer\"\n"
         "[plant]\n"
         "initial_state = [0.0, 0.0, 0.0]\n"
         "[noise]\n"
         "std = [0.1, 0.2]\n"
         "seed = 7\n"
         "[path]\n"
         "waypoints = [[0, 0], [10, 0], [10, 10]]\n"
         "[[attack.channel]]\n"
         "components = [ { kind = \"ramp\", start = 1.0, duration = 2.0, amplitude = 3.0 } ]\n"
         "[[attack.channel]]\n";
}

std::string with(std::string text, const std::string& old_line, const std::string& new_line) {
  const auto pos = text.find(old_line);
  EXPECT_NE(pos, std::string::npos) << old_line;
  if (pos != std::string::npos) text.replace(pos, old_line.size(), new_line);
  return text;
}

}  // namespace

class PaperScenario : public ::testing::TestWithParam<const char*> {};

TEST_P(PaperScenario, MeetsTheDesignRequirements) {
  const sm::Scenario s = sm::load_scenario(kScenarios / (std::string(GetParam()) + ".toml"));
  EXPECT_EQ(s.name, GetParam());
  EXPECT_EQ(s.model.name, "car_like_paper");
  EXPECT_EQ(s.model_file, (kSource / "models/car_like_paper.toml").lexically_normal());
  EXPECT_EQ(s.gains_file, (kSource / "models/gains/paper_gains.json").lexically_normal());
  EXPECT_GE(s.duration, 150.0);
  EXPECT_EQ(s.integration, sm::Integration::kDiscrete);
  EXPECT_EQ(s.attack_update, sm::AttackUpdate::kRealizable);
  ASSERT_EQ(s.initial_state.size(), 3);
  EXPECT_TRUE(s.initial_prior.isApprox(s.initial_state));  // known initial state (docs/math.md 4.5)
  EXPECT_TRUE(s.noise_std.isZero());
  ASSERT_EQ(s.attack.size(), 2u);

  // The path: closed, spacing <= 0.5 m, straights and turns tighter than l / tan(delta_max).
  const auto& w = s.path.waypoints;
  ASSERT_GE(w.size(), 100u);
  EXPECT_TRUE(s.path.closed);
  double length = 0;
  for (std::size_t i = 0; i < w.size(); ++i) {
    const double seg = (w[(i + 1) % w.size()] - w[i]).norm();
    EXPECT_LE(seg, 0.5 + 1e-9) << i;
    EXPECT_GT(seg, 1e-6) << i;
    length += seg;
  }
  EXPECT_NEAR(length, 188.0 + 6 * 1.5 * M_PI, 0.1);  // 6 quarter circles of radius 3 m (chords)
  const double min_saturated_radius = 3.0 / std::tan(M_PI / 5.0);  // 4.13 m
  double min_radius = std::numeric_limits<double>::infinity();
  int straight_points = 0;
  for (std::size_t i = 0; i < w.size(); ++i) {
    const double r = circumradius(w[i], w[(i + 1) % w.size()], w[(i + 2) % w.size()]);
    min_radius = std::min(min_radius, r);
    if (std::isinf(r)) ++straight_points;
  }
  EXPECT_LT(min_radius, 0.8 * min_saturated_radius);
  EXPECT_NEAR(min_radius, 3.0, 0.01);
  EXPECT_GT(straight_points, 200);

  // The vehicle starts off the path: 2 m away, heading 0.3 rad off the path heading (east).
  EXPECT_NEAR(distance_to_path(s.path, s.initial_state.head<2>()), 2.0, 1e-9);
  EXPECT_DOUBLE_EQ(s.initial_state(2), 0.3);
  // The path passes the paper's attack point (47.56, 8.18) m (the vehicle is there at 70 s).
  EXPECT_LT(distance_to_path(s.path, Eigen::Vector2d(47.56, 8.18)), 0.2);
}

INSTANTIATE_TEST_SUITE_P(Scenario, PaperScenario,
                         ::testing::Values("paper_no_attack", "paper_spoofed_feedback",
                                           "paper_observer_feedback", "paper_step_attack"));

TEST(Scenario, FeedbackPerScenario) {
  EXPECT_EQ(sm::load_scenario(kScenarios / "paper_spoofed_feedback.toml").feedback, sm::Feedback::kMeasurement);
  EXPECT_EQ(sm::load_scenario(kScenarios / "paper_observer_feedback.toml").feedback, sm::Feedback::kObserver);
  EXPECT_EQ(sm::load_scenario(kScenarios / "paper_step_attack.toml").feedback, sm::Feedback::kObserver);
  EXPECT_EQ(sm::load_scenario(kScenarios / "paper_no_attack.toml").feedback, sm::Feedback::kObserver);
}

TEST(Scenario, NoAttackIsZeroEverywhere) {
  const sm::Scenario s = sm::load_scenario(kScenarios / "paper_no_attack.toml");
  EXPECT_TRUE(std::isinf(s.attack_onset()));
  for (double t = 0; t <= s.duration; t += 0.5) EXPECT_TRUE(s.attack_at(t).isZero()) << t;
}

TEST(Scenario, SmoothSpoofingProfile) {
  for (const char* name : {"paper_spoofed_feedback", "paper_observer_feedback"}) {
    SCOPED_TRACE(name);
    const sm::Scenario s = sm::load_scenario(kScenarios / (std::string(name) + ".toml"));
    EXPECT_DOUBLE_EQ(s.attack_onset(), 70.0);
    const double dt = s.model.dt;
    // Zero before the onset, at most 0.05 m per sample afterwards (no jump), and the rate is
    // continuous too (second differences are O(dt^2)).
    double max_abs[2] = {0, 0};
    double crossed = std::numeric_limits<double>::infinity();
    const int steps = static_cast<int>(std::round(s.duration / dt));
    Eigen::VectorXd prev = s.attack_at(0);
    Eigen::VectorXd prev_rate = Eigen::VectorXd::Zero(2);
    for (int k = 1; k <= steps; ++k) {
      const double t = k * dt;
      const Eigen::VectorXd th = s.attack_at(t);
      if (t <= 70.0) {
        EXPECT_TRUE(th.isZero()) << t;
      }
      const Eigen::VectorXd rate = (th - prev) / dt;
      EXPECT_LT((th - prev).cwiseAbs().maxCoeff(), 0.05) << t;
      EXPECT_LT((rate - prev_rate).cwiseAbs().maxCoeff(), 0.01) << t;  // C1: rate changes by O(dt)
      for (int j = 0; j < 2; ++j) max_abs[j] = std::max(max_abs[j], std::abs(th(j)));
      if (th.norm() > 0.3 && std::isinf(crossed)) crossed = t;
      prev = th;
      prev_rate = rate;
    }
    EXPECT_GE(max_abs[0], 5.0);
    EXPECT_GE(max_abs[1], 5.0);
    EXPECT_LE(crossed - 70.0, 3.0);  // the alarm (0.3 m, 5 steps) can fire within 5 s
    EXPECT_GE(crossed - 70.0, 1.0);  // but it is a drift, not a jump
    // ramp midpoint: smoothstep(1/2) = 1/2 -> channel 1 ramp is 4 m at 85 s; the sine adds
    // 1.5 sin(2 pi 15 / 40) (faded in fully after 10 s).
    EXPECT_NEAR(s.attack_at(85.0)(0), 4.0 + 1.5 * std::sin(2 * M_PI * 15.0 / 40.0), 1e-12);
    EXPECT_NEAR(s.attack_at(150.0)(1), -6.0 - 1.0 * std::sin(2 * M_PI * 80.0 / 55.0), 1e-12);
  }
}

TEST(Scenario, StepAttackJumpsByFiveMetres) {
  const sm::Scenario s = sm::load_scenario(kScenarios / "paper_step_attack.toml");
  EXPECT_DOUBLE_EQ(s.attack_onset(), 70.0);
  EXPECT_TRUE(s.attack_at(69.99).isZero());
  EXPECT_TRUE(s.attack_at(70.0).isApprox(Eigen::Vector2d(5.0, -5.0)));
  EXPECT_TRUE(s.attack_at(109.99).isApprox(Eigen::Vector2d(5.0, -5.0)));
  EXPECT_TRUE(s.attack_at(110.0).isApprox(Eigen::Vector2d(0.0, -10.0)));
}

TEST(Scenario, AllPaperScenariosShareOnePath) {
  const sm::Scenario a = sm::load_scenario(kScenarios / "paper_no_attack.toml");
  for (const char* name : {"paper_spoofed_feedback", "paper_observer_feedback", "paper_step_attack"}) {
    const sm::Scenario b = sm::load_scenario(kScenarios / (std::string(name) + ".toml"));
    ASSERT_EQ(a.path.waypoints.size(), b.path.waypoints.size());
    for (std::size_t i = 0; i < a.path.waypoints.size(); ++i) EXPECT_EQ(a.path.waypoints[i], b.path.waypoints[i]);
    EXPECT_EQ(a.initial_state, b.initial_state);
    EXPECT_EQ(a.duration, b.duration);
  }
}

TEST(Scenario, ValidTextDefaultsAndWaypointsAsGiven) {
  const sm::Scenario s = sm::load_scenario(write_temp("valid.toml", valid_text()));
  EXPECT_EQ(s.integration, sm::Integration::kDiscrete);
  EXPECT_EQ(s.rk4_substeps, 10);
  EXPECT_EQ(s.attack_update, sm::AttackUpdate::kRealizable);
  EXPECT_TRUE(s.gains_file.empty());
  EXPECT_EQ(s.noise_seed, 7u);
  EXPECT_TRUE(s.noise_std.isApprox(Eigen::Vector2d(0.1, 0.2)));
  EXPECT_FALSE(s.path.closed);
  ASSERT_EQ(s.path.waypoints.size(), 3u);  // no spacing given: waypoints are used as written
  ASSERT_EQ(s.attack.size(), 2u);
  EXPECT_TRUE(s.attack[1].components.empty());
  EXPECT_DOUBLE_EQ(s.attack_onset(), 1.0);
  EXPECT_DOUBLE_EQ(s.attack_at(2.0)(0), 1.5);  // smoothstep midpoint
  EXPECT_DOUBLE_EQ(s.attack_at(5.0)(0), 3.0);
}

// The disturbance keys of docs/scenarios.md are read as documented; leaving them out disturbs nothing.
TEST(Scenario, DisturbanceKeysAndTheirDefaults) {
  const sm::Scenario plain = sm::load_scenario(write_temp("plain.toml", valid_text()));
  EXPECT_EQ(plain.dropouts.rate, 0.0);
  EXPECT_FALSE(plain.odometry.any());
  EXPECT_EQ(plain.plant_wheelbase, plain.model.vehicle.wheelbase);
  EXPECT_TRUE(plain.initial_estimate_error.isZero(0));
  EXPECT_TRUE(std::isinf(plain.replay_start));

  std::string text = with(valid_text(), "seed = 7", "seed = 7\ndropout_rate = 0.02\ndropout_burst = 4");
  text = with(text, "[path]\n", "[odometry]\nspeed_scale_error = 0.01\nspeed_noise_std = 0.02\n"
                                "steering_bias = -0.003\nsteering_noise_std = 0.004\n[path]\n");
  text = with(text, "[plant]\n", "[plant]\nwheelbase = 3.3\n");
  text = with(text, "[noise]", "[observer]\ninitial_estimate_error = [0.5, -0.25, 0.0]\n[noise]");
  text = with(text, "[[attack.channel]]\ncomponents", "[attack]\nreplay_start = 4.5\n[[attack.channel]]\ncomponents");
  text = with(text, "kind = \"ramp\", start = 1.0, duration = 2.0, amplitude = 3.0", "kind = \"drift\", start = 6.0, rate = 0.2");
  const sm::Scenario s = sm::load_scenario(write_temp("disturbed.toml", text));
  EXPECT_EQ(s.dropouts.rate, 0.02);
  EXPECT_EQ(s.dropouts.burst_steps, 4);
  EXPECT_EQ(s.odometry.speed_scale_error, 0.01);
  EXPECT_EQ(s.odometry.speed_noise_std, 0.02);
  EXPECT_EQ(s.odometry.steering_bias, -0.003);
  EXPECT_EQ(s.odometry.steering_noise_std, 0.004);
  EXPECT_EQ(s.plant_wheelbase, 3.3);
  EXPECT_EQ(s.initial_estimate_error, Eigen::Vector3d(0.5, -0.25, 0.0));
  EXPECT_EQ(s.replay_start, 4.5);
  EXPECT_EQ(s.attack_onset(), 4.5);  // the replay starts before the drift
  EXPECT_EQ(s.attack_at(5.9)(0), 0.0);
  EXPECT_NEAR(s.attack_at(16.0)(0), 0.2 * 10.0, 1e-12);  // rate * (t - start), not bounded

  // A replay alone needs no channel tables.
  std::string replay_only = valid_text();
  replay_only = replay_only.substr(0, replay_only.find("[[attack.channel]]")) + "[attack]\nreplay_start = 2.0\n";
  const sm::Scenario r = sm::load_scenario(write_temp("replay_only.toml", replay_only));
  EXPECT_EQ(r.attack_onset(), 2.0);
  EXPECT_EQ(r.attack.size(), 2u);
}

TEST(Scenario, WaypointsAreDensifiedAndClosed) {
  std::string text = with(valid_text(), "waypoints = [[0, 0], [10, 0], [10, 10]]",
                          "closed = true\nspacing = 1.0\nwaypoints = [[0, 0], [10, 0], [10, 10]]");
  text = with(text, "duration = 10.0", "duration = 10.0\nattack_update = \"oracle\"");
  text = with(text, "[plant]\n", "[plant]\nintegration = \"rk4\"\nsubsteps = 4\n");
  const sm::Scenario s = sm::load_scenario(write_temp("closed.toml", text));
  EXPECT_EQ(s.attack_update, sm::AttackUpdate::kOracle);
  EXPECT_EQ(s.integration, sm::Integration::kRk4);
  EXPECT_EQ(s.rk4_substeps, 4);
  EXPECT_TRUE(s.path.closed);
  // 10 + 10 + closing chord 14.14 -> 10 + 10 + 15 pieces; the start is not repeated.
  EXPECT_EQ(s.path.waypoints.size(), 35u);
  const auto& w = s.path.waypoints;
  for (std::size_t i = 0; i < w.size(); ++i) EXPECT_LE((w[(i + 1) % w.size()] - w[i]).norm(), 1.0 + 1e-12);
}

TEST(Scenario, ArcSegmentsTurnTheRightWay) {
  std::string text = with(valid_text(), "waypoints = [[0, 0], [10, 0], [10, 10]]",
                          "start = [1.0, 2.0]\nheading_deg = 90.0\nspacing = 0.1\n"
                          "[[path.segment]]\nkind = \"arc\"\nradius = 2.0\nangle_deg = 180.0\nturn = \"right\"\n"
                          "[[path.segment]]\nkind = \"straight\"\nlength = 3.0\n");
  const sm::Scenario s = sm::load_scenario(write_temp("arc.toml", text));
  // heading north, right half-turn of radius 2: ends at (5, 2) heading south, then 3 m south.
  const auto& w = s.path.waypoints;
  EXPECT_TRUE(w.front().isApprox(Eigen::Vector2d(1, 2)));
  EXPECT_NEAR((w.back() - Eigen::Vector2d(5, -1)).norm(), 0, 1e-12);
  double max_x = -1e9;
  for (const auto& p : w) max_x = std::max(max_x, p.x());
  EXPECT_NEAR(max_x, 5.0, 1e-12);
  for (const auto& p : w) EXPECT_GE(p.y(), -1.0 - 1e-12);
}

struct BadScenarioCase {
  const char* name;
  const char* old_text;
  const char* new_text;
  const char* key;
  const char* expected;
};

class BadScenario : public ::testing::TestWithParam<BadScenarioCase> {};

TEST_P(BadScenario, IsRejectedWithFileAndKey) {
  const BadScenarioCase& c = GetParam();
  const std::string file = std::string(c.name) + ".toml";
  const std::string msg = scenario_error(file, with(valid_text(), c.old_text, c.new_text));
  EXPECT_THAT(msg, HasSubstr(c.key)) << msg;
  EXPECT_THAT(msg, HasSubstr(c.expected)) << msg;
  EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
}

INSTANTIATE_TEST_SUITE_P(
    Scenario, BadScenario,
    ::testing::Values(
        BadScenarioCase{"unknown_key", "duration = 10.0", "duration = 10.0\nspeed = 3", "unknown_key.toml: scenario.speed", "unknown key"},
        BadScenarioCase{"unknown_table", "[plant]", "[weather]\nrain = 1\n[plant]", "weather", "unknown table"},
        BadScenarioCase{"state_size", "initial_state = [0.0, 0.0, 0.0]", "initial_state = [0.0, 0.0]", "plant.initial_state", "expected 3 entries"},
        BadScenarioCase{"prior_size", "[noise]", "[observer]\ninitial_prior = [1.0]\n[noise]", "observer.initial_prior", "expected 3 entries"},
        BadScenarioCase{"noise_size", "std = [0.1, 0.2]", "std = [0.1]", "noise.std", "expected 2 entries"},
        BadScenarioCase{"noise_negative", "std = [0.1, 0.2]", "std = [0.1, -0.2]", "noise.std", "expected standard deviations >= 0"},
        BadScenarioCase{"noise_nan", "std = [0.1, 0.2]", "std = [0.1, nan]", "noise.std[1]", "expected a finite number"},
        BadScenarioCase{"channels", " } ]\n[[attack.channel]]\n", " } ]\n", "attack.channel", "expected 2 [[attack.channel]] tables"},
        BadScenarioCase{"feedback", "feedback = \"observer\"", "feedback = \"gps\"", "scenario.feedback", "expected \"observer\" or \"measurement\""},
        BadScenarioCase{"missing_model", "model = \"", "model = \"nowhere/", "scenario.model", "expected an existing file"},
        BadScenarioCase{"missing_duration", "duration = 10.0\n", "", "scenario.duration", "missing key"},
        BadScenarioCase{"duration_zero", "duration = 10.0", "duration = 0.0", "scenario.duration", "expected a number > 0"},
        BadScenarioCase{"duration_huge", "duration = 10.0", "duration = 1e12", "scenario.duration", "expected at most 1e7 steps"},
        BadScenarioCase{"integration", "[plant]\n", "[plant]\nintegration = \"euler\"\n", "plant.integration", "expected \"discrete\" or \"rk4\""},
        BadScenarioCase{"substeps", "[plant]\n", "[plant]\nsubsteps = 0\n", "plant.substeps", "expected an integer in [1, 100000]"},
        BadScenarioCase{"component_kind", "kind = \"ramp\"", "kind = \"saw\"", "attack.channel[0].components[0].kind", "expected \"ramp\", \"sine\", \"step\" or \"drift\""},
        BadScenarioCase{"component_key", "duration = 2.0,", "duration = 2.0, period = 3.0,", "attack.channel[0].components[0].period", "unknown key"},
        BadScenarioCase{"ramp_duration", "duration = 2.0,", "duration = 0.0,", "attack.channel[0].components[0].duration", "expected a number > 0"},
        BadScenarioCase{"both_path_kinds", "waypoints = [[0, 0], [10, 0], [10, 10]]",
                        "waypoints = [[0, 0], [10, 0]]\n[[path.segment]]\nkind = \"straight\"\nlength = 1.0", "path.waypoints", "expected exactly one of"},
        BadScenarioCase{"waypoint_shape", "waypoints = [[0, 0], [10, 0], [10, 10]]", "waypoints = [[0, 0, 1], [10, 0, 1]]", "path.waypoints", "2 columns"},
        BadScenarioCase{"duplicate_waypoints", "waypoints = [[0, 0], [10, 0], [10, 10]]", "waypoints = [[0, 0], [0, 0]]", "path.waypoints", "distinct consecutive"},
        BadScenarioCase{"arc_turn", "waypoints = [[0, 0], [10, 0], [10, 10]]",
                        "[[path.segment]]\nkind = \"arc\"\nradius = 3.0\nangle_deg = 90.0\nturn = \"up\"", "path.segment[0].turn", "expected \"left\" or \"right\""},
        BadScenarioCase{"missing_path_file", "waypoints = [[0, 0], [10, 0], [10, 10]]", "file = \"nowhere.toml\"", "path.file", "expected an existing file"},
        BadScenarioCase{"syntax", "seed = 7", "seed = = 7", "line 10", "expected valid TOML"},
        BadScenarioCase{"dropout_rate", "seed = 7", "seed = 7\ndropout_rate = 1.5", "noise.dropout_rate", "expected a probability per step in [0, 1]"},
        BadScenarioCase{"dropout_burst", "seed = 7", "seed = 7\ndropout_burst = 0", "noise.dropout_burst", "expected an integer in [1, 1000000]"},
        BadScenarioCase{"sample_period_size", "seed = 7", "seed = 7\nsample_period = [0.05]", "noise.sample_period", "expected 2 entries"},
        BadScenarioCase{"sample_period_zero", "seed = 7", "seed = 7\nsample_period = [0.05, 0.0]", "noise.sample_period", "expected periods > 0"},
        BadScenarioCase{"sample_period_below_dt", "seed = 7", "seed = 7\nsample_period = [0.05, 1e-12]", "noise.sample_period", "expected a positive multiple of model.dt"},
        BadScenarioCase{"sample_period_multiple", "seed = 7", "seed = 7\nsample_period = [0.05, 0.12]", "noise.sample_period", "expected a multiple of model.dt"},
        BadScenarioCase{"sample_phase_range", "seed = 7", "seed = 7\nsample_period = [0.05, 0.2]\nsample_phase = [0.0, 0.2]", "noise.sample_phase", "expected a phase in [0, sample_period)"},
        BadScenarioCase{"sample_phase_multiple", "seed = 7", "seed = 7\nsample_period = [0.05, 0.2]\nsample_phase = [0.0, 0.07]", "noise.sample_phase", "expected a multiple of model.dt"},
        BadScenarioCase{"channel_dropout_rate", "seed = 7", "seed = 7\nchannel_dropout_rate = [0.0, -0.1]", "noise.channel_dropout_rate", "expected probabilities per step in [0, 1]"},
        BadScenarioCase{"channel_dropout_burst", "seed = 7", "seed = 7\nchannel_dropout_burst = [1, 2.5]", "noise.channel_dropout_burst", "expected integers in [1, 1000000]"},
        BadScenarioCase{"odometry_key", "[path]\n", "[odometry]\nspeed_bias = 1.0\n[path]\n", "odometry.speed_bias", "unknown key"},
        BadScenarioCase{"odometry_scale", "[path]\n", "[odometry]\nspeed_scale_error = -1.0\n[path]\n", "odometry.speed_scale_error", "expected a fraction in (-1, 1)"},
        BadScenarioCase{"odometry_noise", "[path]\n", "[odometry]\nsteering_noise_std = -0.1\n[path]\n", "odometry.steering_noise_std", "expected a number >= 0"},
        BadScenarioCase{"wheelbase", "[plant]\n", "[plant]\nwheelbase = 0.0\n", "plant.wheelbase", "expected a number > 0"},
        BadScenarioCase{"estimate_error_size", "[noise]", "[observer]\ninitial_estimate_error = [1.0, 0.0]\n[noise]", "observer.initial_estimate_error", "expected 3 entries"},
        BadScenarioCase{"replay_start", "[[attack.channel]]\ncomponents", "[attack]\nreplay_start = -1.0\n[[attack.channel]]\ncomponents", "attack.replay_start", "expected a number >= 0"},
        BadScenarioCase{"drift_amplitude", "kind = \"ramp\", start = 1.0, duration = 2.0, amplitude = 3.0", "kind = \"drift\", start = 1.0, amplitude = 3.0", "attack.channel[0].components[0].amplitude", "unknown key"}),
    [](const ::testing::TestParamInfo<BadScenarioCase>& info) { return std::string(info.param.name); });

// Per-channel sampling: periods and phases in seconds become whole steps of dt = 0.05; a channel is
// due where k mod period == phase, and at step 0 whatever its phase; no key: every channel every step.
TEST(Scenario, PerChannelSamplePeriodsPhasesAndDropouts) {
  const sm::Scenario plain = sm::load_scenario(write_temp("plain_sampling.toml", valid_text()));
  for (int k = 0; k < 20; ++k) EXPECT_TRUE(plain.channel_due(0, k) && plain.channel_due(1, k));
  const std::string text =
      with(valid_text(), "seed = 7",
           "seed = 7\nsample_period = [0.05, 0.2]\nsample_phase = [0.0, 0.1]\nchannel_dropout_rate = [0.0, 0.25]\n"
           "channel_dropout_burst = [1, 3]");
  const sm::Scenario s = sm::load_scenario(write_temp("sampling.toml", text));
  ASSERT_EQ(s.channels.size(), 2u);
  EXPECT_EQ(s.channels[0].period_steps, 1);
  EXPECT_EQ(s.channels[1].period_steps, 4);
  EXPECT_EQ(s.channels[1].phase_steps, 2);
  EXPECT_EQ(s.channels[1].dropouts.rate, 0.25);
  EXPECT_EQ(s.channels[1].dropouts.burst_steps, 3);
  EXPECT_EQ(s.channels[0].dropouts.rate, 0.0);
  EXPECT_TRUE(s.channel_due(1, 0));  // y_0 is complete
  for (int k = 1; k < 40; ++k) {
    EXPECT_TRUE(s.channel_due(0, k));
    EXPECT_EQ(s.channel_due(1, k), k % 4 == 2) << k;
  }
}

TEST(Scenario, BadModelIsReportedAgainstTheModelFile) {
  const std::string text = with(valid_text(), (kSource / "models/car_like_paper.toml").string(),
                                (kSource / "tests/models/bad_models/non_hurwitz_A_f.toml").string());
  EXPECT_THAT(scenario_error("bad_model.toml", text), HasSubstr("non_hurwitz_A_f.toml: sensors.A_f"));
}

TEST(Scenario, UnreadableScenario) {
  try {
    sm::load_scenario(kScenarios / "nope.toml");
    FAIL();
  } catch (const spoofguard::common::InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("nope.toml: file: expected a readable file"));
  }
}
