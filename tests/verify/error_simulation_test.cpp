// Tests for verify/src/error_simulation.cpp: decay of the printed error system (25)-(26) and of the
// realizable observer from seeded random initial errors.
#include "spoofguard/verify/error_simulation.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "generic_model.hpp"
#include "spoofguard/common/error.hpp"

namespace spoofguard::verify {
namespace {

using ::testing::HasSubstr;

const ErrorDecay& find(const ErrorSimulationCheck& c, const std::string& trajectory, const std::string& system) {
  for (const auto& r : c.results) {
    if (r.trajectory == trajectory && r.system == system) return r;
  }
  throw std::runtime_error("no result for " + trajectory + " / " + system);
}

TEST(ErrorSimulation, HeadingGainsDecayOnTheEnvelope) {
  const models::Model model = models::load_model(SPOOFGUARD_SOURCE_DIR "/models/car_like_heading.toml");
  const models::GainsRecord g = models::load_gains_record(SPOOFGUARD_SOURCE_DIR "/models/gains/heading_hand_gains.json", model);
  const ErrorSimulationCheck c = check_error_simulation(model, g, {});
  EXPECT_EQ(c.verdict, Verdict::kPass) << c.reason;
  const ErrorDecay& printed = find(c, "envelope", "printed (25)-(26)");
  EXPECT_EQ(printed.runs, 100);
  EXPECT_EQ(printed.steps, 2000);
  EXPECT_EQ(printed.runs_reaching_1_percent, 100);
  ASSERT_TRUE(printed.worst_steps_to_1_percent.has_value());
  EXPECT_LT(*printed.worst_steps_to_1_percent, 200);  // rho(G) = 0.5, (26) contracting by 3/7
  EXPECT_LT(printed.worst_final_ratio, 1e-10);
  EXPECT_FALSE(printed.diverged);
  EXPECT_THAT(c.reason, HasSubstr("not a proof"));
  // The realizable observer keeps a position offset paired with an attack offset (docs/math.md 9.2):
  // its error does not vanish.
  const ErrorDecay& realizable = find(c, "envelope", "realizable observer");
  EXPECT_GT(realizable.worst_final_ratio, 1e-3);
  EXPECT_FALSE(realizable.diverged);
}

TEST(ErrorSimulation, DivergingRealizableObserverFailsTheCheck) {
  // LMI-feasible "deadbeat" gains: M_i = [2; 1.5] makes G_i = [1 -2; 0.5 -1] nilpotent, but the joint
  // realizable matrix of the attacked channels, [1 -2 0; 0.5 -1 0.5; -10/7 0 -3/7], has the
  // eigenvalues 1 and the roots of l^2 + (10/7) l + 10/7 (|l|^2 = 10/7 > 1): the runtime diverges.
  const models::Model model = models::load_model(SPOOFGUARD_SOURCE_DIR "/models/car_like_heading.toml");
  models::GainsRecord g;
  g.K = Eigen::MatrixXd::Zero(6, 6);
  g.L = Eigen::MatrixXd::Zero(3, 6);
  for (int i = 0; i < 3; ++i) {
    g.K(i, i) = 2.25, g.K(i, 3 + i) = g.K(3 + i, i) = -2.5, g.K(3 + i, 3 + i) = 6.0;
    g.L(i, i) = 0.75, g.L(i, 3 + i) = 4.0;
  }
  g.Q = 0.1 * Eigen::MatrixXd::Identity(6, 6);
  ErrorSimulationOptions options;
  options.runs = 10;
  const ErrorSimulationCheck c = check_error_simulation(model, g, {}, options);
  EXPECT_EQ(c.verdict, Verdict::kFail);
  EXPECT_EQ(find(c, "envelope", "printed (25)-(26)").runs_reaching_1_percent, 10);
  EXPECT_TRUE(find(c, "envelope", "realizable observer").diverged);
  EXPECT_THAT(c.reason, HasSubstr("realizable observer diverged"));
}

TEST(ErrorSimulation, PaperGainsNeverCorrectTheHeading) {
  const models::Model model = models::load_model(SPOOFGUARD_SOURCE_DIR "/models/car_like_paper.toml");
  const models::GainsRecord g = models::load_gains_record(SPOOFGUARD_SOURCE_DIR "/models/gains/paper_gains.json", model);
  ErrorSimulationOptions options;
  options.envelope_steps = 400;
  const ErrorSimulationCheck c = check_error_simulation(model, g, {}, options);
  EXPECT_EQ(c.verdict, Verdict::kFail);
  const ErrorDecay& printed = find(c, "envelope", "printed (25)-(26)");
  // A heading error stays as it is (G e_3 = e_3, Delta f has no heading row): no run reaches 1 %
  // unless its heading error started below 1 % of the whole, which uniform draws make rare.
  EXPECT_LT(printed.runs_reaching_1_percent, 5);
  EXPECT_FALSE(printed.worst_steps_to_1_percent.has_value());
  EXPECT_GT(printed.median_final_ratio, 0.05);
}

TEST(ErrorSimulation, SeededAndReproducible) {
  const models::Model model = models::load_model(SPOOFGUARD_SOURCE_DIR "/models/car_like_paper.toml");
  const models::GainsRecord g = models::load_gains_record(SPOOFGUARD_SOURCE_DIR "/models/gains/paper_gains.json", model);
  ErrorSimulationOptions options;
  options.envelope_steps = 200;
  options.runs = 20;
  const auto a = check_error_simulation(model, g, {}, options);
  const auto b = check_error_simulation(model, g, {}, options);
  options.seed += 1;
  const auto c = check_error_simulation(model, g, {}, options);
  ASSERT_EQ(a.results.size(), 2u);
  EXPECT_EQ(a.results[0].median_final_ratio, b.results[0].median_final_ratio);
  EXPECT_EQ(a.results[1].worst_final_ratio, b.results[1].worst_final_ratio);
  EXPECT_NE(a.results[0].median_final_ratio, c.results[0].median_final_ratio);
}

TEST(ErrorSimulation, RunsOnTheGivenScenarios) {
  const models::Model model = models::load_model(SPOOFGUARD_SOURCE_DIR "/models/car_like_paper.toml");
  const models::GainsRecord g = models::load_gains_record(SPOOFGUARD_SOURCE_DIR "/models/gains/paper_gains.json", model);
  ErrorSimulationOptions options;
  options.runs = 10;
  const auto c = check_error_simulation(
      model, g, {models::load_scenario(SPOOFGUARD_SOURCE_DIR "/models/scenarios/paper_observer_feedback.toml")},
      options);
  ASSERT_EQ(c.results.size(), 2u);
  EXPECT_EQ(c.results[0].trajectory, "paper_observer_feedback");
  EXPECT_EQ(c.results[0].runs, 10);
  EXPECT_GT(c.results[0].steps, 1000);
}

TEST(ErrorSimulation, ScenarioOfAnotherModelIsBadInput) {
  const models::Model model = models::load_model(SPOOFGUARD_SOURCE_DIR "/models/car_like_heading.toml");
  const models::GainsRecord g = models::load_gains_record(SPOOFGUARD_SOURCE_DIR "/models/gains/heading_hand_gains.json", model);
  try {
    check_error_simulation(model, g, {models::load_scenario(SPOOFGUARD_SOURCE_DIR "/models/scenarios/paper_step_attack.toml")});
    FAIL() << "no common::InputError";
  } catch (const common::InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("paper_step_attack.toml: scenario.model: expected a scenario of model \"car_like_heading\""));
  }
}

TEST(ErrorSimulation, GenericModelIsNotChecked) {
  const models::Model model = model_test::generic_model("[[0.5]]", "[[1]]", "[[1]]", "[[5]]");
  models::GainsRecord g;
  g.K = Eigen::MatrixXd::Identity(2, 2);
  g.L = Eigen::MatrixXd::Zero(1, 2);
  g.Q = Eigen::MatrixXd::Identity(2, 2);
  const auto c = check_error_simulation(model, g, {});
  EXPECT_EQ(c.verdict, Verdict::kNotChecked);
  EXPECT_THAT(c.reason, HasSubstr("generic"));
}

}  // namespace
}  // namespace spoofguard::verify
