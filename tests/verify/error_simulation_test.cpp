// Tests for verify/src/error_simulation.cpp: decay of the printed error system (25)-(26) and of the
// realizable observer (runtime::Observer) from seeded random initial errors; the runtime-driven
// trajectories against an independent Eigen implementation of (21) + realizable (22) + (9).
#include "spoofguard/verify/error_simulation.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "deadbeat_gains.hpp"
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

using Eigen::MatrixXd;
using Eigen::VectorXd;

// The second route: the realizable observer written in Eigen from docs/math.md (21) (errata: + sign,
// correction on w - w^), realizable (22) theta^+ = theta^ + Gamma_w A_ft (y - C x^ - Phi theta^),
// with the trajectory's own filter state w_k (data of (9)). Returns [x^_k; w^_k; theta^_k], k = 0..steps.
std::vector<VectorXd> eigen_realizable(const models::Model& model, const models::ObserverMatrices& held,
                                       const TrueTrajectory& t, const VectorXd& z_err0, const VectorXd& theta_err0) {
  const models::AugmentedSystem sys = models::augment(model);
  const int n = model.n(), m = model.m(), q = model.q();
  const MatrixXd gamma_w = held.attack_gain.rightCols(m);
  VectorXd x_hat = t.x[0] - z_err0.head(n);
  VectorXd w_hat = t.w[0] - z_err0.tail(m);
  VectorXd theta_hat = t.theta[0] - theta_err0;
  std::vector<VectorXd> out;
  const auto record = [&] {
    VectorXd e(n + m + q);
    e << x_hat, w_hat, theta_hat;
    out.push_back(e);
  };
  record();
  for (std::size_t i = 0; i < t.u.size(); ++i) {
    const VectorXd y_hat = model.C * x_hat + model.Phi * theta_hat;
    const VectorXd correction = held.correction_gain * (t.w[i] - w_hat);
    const VectorXd x_next = model.A * x_hat + models::nonlinearity(model, x_hat, t.u[i]) + correction.head(n);
    const VectorXd w_next = w_hat + sys.A_ft * (y_hat - w_hat) + correction.tail(m);
    theta_hat = theta_hat + gamma_w * (sys.A_ft * (t.y[i] - y_hat));
    x_hat = x_next;
    w_hat = w_next;
    record();
  }
  return out;
}

// Largest |a - b| / (1 + |b|) over every component of every step; infinity if the lengths differ.
double largest_relative_difference(const std::vector<VectorXd>& a, const std::vector<VectorXd>& b) {
  if (a.size() != b.size()) return std::numeric_limits<double>::infinity();
  double worst = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    worst = std::max(worst, ((a[k] - b[k]).array().abs() / (1.0 + b[k].array().abs())).maxCoeff());
  }
  return worst;
}

VectorXd uniform_vector(std::mt19937_64& rng, Eigen::Index size) {
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  VectorXd v(size);
  for (Eigen::Index i = 0; i < size; ++i) v(i) = uniform(rng);
  return v;
}

models::ObserverMatrices matrices_of(const models::Model& model, const models::GainsRecord& g) {
  return models::derive_observer_matrices(model, g.K, g.L, g.Q);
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
  const models::GainsRecord g = test_support::deadbeat_gains();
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

// The two routes add the same products in another order (the runtime accumulates f + A x^ + M e and
// w^ + sum_j (A_ft (y^ - w^) + M_w e)_j term by term; Eigen forms A x^, f, M e and A_ft (y^ - w^)
// first), so each step differs by a few roundings of the state's size: at most ~4 u (1 + |x|) per
// component. The error dynamics on these trajectories are at most neutrally stable (the realizable
// system's neutral direction, docs/math.md 9.2), so the differences add up at most linearly:
// 2000 steps x 4 x 1.1e-16 ~ 1e-12 relative to 1 + |x|. That is the tolerance; measured: ~3e-15.
constexpr double kRouteTolerance = 1e-12;

TEST(ErrorSimulationRoutes, RuntimeAgreesWithEigenOnTheShippedGains) {
  struct Case {
    const char* model;
    const char* gains;
  };
  for (const Case& c : {Case{"car_like_paper.toml", "paper_gains.json"}, Case{"car_like_heading.toml", "heading_hand_gains.json"}}) {
    const models::Model model = models::load_model(std::string(SPOOFGUARD_SOURCE_DIR "/models/") + c.model);
    const models::GainsRecord g =
        models::load_gains_record(std::string(SPOOFGUARD_SOURCE_DIR "/models/gains/") + c.gains, model);
    const models::ObserverMatrices held = matrices_of(model, g);
    const TrueTrajectory t = envelope_trajectory(model, 2000);
    std::mt19937_64 rng(7);
    for (int run = 0; run < 5; ++run) {
      const VectorXd z_err = uniform_vector(rng, model.p()), theta_err = uniform_vector(rng, model.q());
      const auto runtime = realizable_estimates(model, held, t, z_err, theta_err);
      const auto eigen = eigen_realizable(model, held, t, z_err, theta_err);
      ASSERT_EQ(runtime.size(), 2001u);
      EXPECT_LT(largest_relative_difference(runtime, eigen), kRouteTolerance) << c.model << " run " << run;
    }
  }
}

// Dense gains (the heading gains plus a 1e-2 dense perturbation) exercise every product of both routes.
TEST(ErrorSimulationRoutes, RuntimeAgreesWithEigenOnDenseGainsToRounding) {
  const models::Model model = models::load_model(SPOOFGUARD_SOURCE_DIR "/models/car_like_heading.toml");
  const models::GainsRecord g = models::load_gains_record(SPOOFGUARD_SOURCE_DIR "/models/gains/heading_hand_gains.json", model);
  models::ObserverMatrices held = matrices_of(model, g);
  std::mt19937_64 rng(11);
  for (Eigen::Index j = 0; j < held.correction_gain.cols(); ++j) {
    held.correction_gain.col(j) += 1e-2 * uniform_vector(rng, held.correction_gain.rows());
  }
  held.attack_gain.rightCols(model.m()) += 1e-2 * MatrixXd::Ones(model.q(), model.m());
  const TrueTrajectory t = envelope_trajectory(model, 2000);
  const VectorXd z_err = uniform_vector(rng, model.p()), theta_err = uniform_vector(rng, model.q());
  const auto runtime = realizable_estimates(model, held, t, z_err, theta_err);
  const auto eigen = eigen_realizable(model, held, t, z_err, theta_err);
  const double difference = largest_relative_difference(runtime, eigen);
  EXPECT_LT(difference, kRouteTolerance);
}

// On a scenario the trajectory's w is the simulator's runtime filter state, advanced by the same (9).
TEST(ErrorSimulationRoutes, RuntimeAgreesWithEigenOnAScenarioTrajectory) {
  const models::Model model = models::load_model(SPOOFGUARD_SOURCE_DIR "/models/car_like_paper.toml");
  const models::GainsRecord g = models::load_gains_record(SPOOFGUARD_SOURCE_DIR "/models/gains/paper_gains.json", model);
  const models::Scenario scenario = models::load_scenario(SPOOFGUARD_SOURCE_DIR "/models/scenarios/paper_observer_feedback.toml");
  const TrueTrajectory t = scenario_trajectory(model, g, scenario);
  ASSERT_GT(t.steps(), 1000);
  std::mt19937_64 rng(3);
  const VectorXd z_err = uniform_vector(rng, model.p()), theta_err = uniform_vector(rng, model.q());
  const models::ObserverMatrices held = matrices_of(model, g);
  EXPECT_LT(largest_relative_difference(realizable_estimates(model, held, t, z_err, theta_err),
                                        eigen_realizable(model, held, t, z_err, theta_err)),
            kRouteTolerance);
}

TEST(ErrorSimulation, SizesTheRuntimeIsNotBuiltForAreInconclusiveNotAPassNorACrash) {
  models::Model model = models::load_model(SPOOFGUARD_SOURCE_DIR "/models/car_like_paper.toml");
  model.C = MatrixXd::Zero(4, 3);  // four position sensors
  model.C << 1, 0, 0, 0, 1, 0, 1, 0, 0, 0, 1, 0;
  model.Phi = MatrixXd::Zero(4, 1);
  model.Phi(0, 0) = 1;
  model.A_f = 10 * MatrixXd::Identity(4, 4);
  EXPECT_FALSE(runtime_observer_supports(model));
  models::GainsRecord g;
  g.K = MatrixXd::Identity(7, 7);
  g.L = MatrixXd::Zero(4, 7);
  g.Q = MatrixXd::Identity(7, 7);
  const ErrorSimulationCheck c = check_error_simulation(model, g, {});
  EXPECT_EQ(c.verdict, Verdict::kInconclusive);  // blocks the overall pass (verification.cpp)
  EXPECT_THAT(c.reason, HasSubstr("m = 4, q = 1"));
  EXPECT_TRUE(c.results.empty());
}

TEST(ErrorSimulation, WrongHeldShapesAreAnInternalError) {
  const models::Model model = models::load_model(SPOOFGUARD_SOURCE_DIR "/models/car_like_paper.toml");
  const models::GainsRecord g = models::load_gains_record(SPOOFGUARD_SOURCE_DIR "/models/gains/paper_gains.json", model);
  models::ObserverMatrices held = matrices_of(model, g);
  held.correction_gain = MatrixXd::Zero(5, 3);
  try {
    check_error_simulation(model, g, held, {});
    FAIL() << "no common::InternalError";
  } catch (const common::InternalError& e) {
    EXPECT_THAT(e.what(), HasSubstr("verify/error_simulation"));
    EXPECT_THAT(e.what(), HasSubstr("5 x 3"));
  }
}

// Gains ten times slower than the hand-built ones would need longer than the default envelope:
// the built-in drive is lengthened to the steps (V11) of the printed system's slowest mode, and a
// cap below them makes a run that has not decayed inconclusive instead of a failure.
TEST(ErrorSimulation, TheEnvelopeIsAsLongAsTheSlowestModeNeeds) {
  const models::Model model = models::load_model(SPOOFGUARD_SOURCE_DIR "/models/car_like_heading.toml");
  const models::GainsRecord g = models::load_gains_record(SPOOFGUARD_SOURCE_DIR "/models/gains/heading_hand_gains.json", model);
  models::ObserverMatrices held = models::derive_observer_matrices(model, g.K, g.L, g.Q);
  held.correction_gain *= 0.02;  // M_i = [0.01; 0.01]: G_i has the eigenvalues 0.99 and 0.5
  const models::AugmentedSystem sys = models::augment(model);
  const MatrixXd G = sys.Aa - held.correction_gain * sys.Ca;
  const double slowest = Eigen::EigenSolver<MatrixXd>(G, false).eigenvalues().cwiseAbs().maxCoeff();
  ASSERT_NEAR(slowest, 0.99, 1e-9);  // the closed form: roots of l^2 - 1.49 l + 0.495
  const long long needed = static_cast<long long>(std::ceil(2 * std::log(0.01) / std::log(0.99)));  // 917
  EXPECT_EQ(printed_decay_steps(slowest), needed);
  EXPECT_EQ(printed_decay_steps(1.0), -1);
  ErrorSimulationOptions options;
  options.runs = 10;
  options.envelope_steps = 100;
  const ErrorSimulationCheck c = check_error_simulation(model, g, held, {}, options);
  EXPECT_EQ(c.steps_needed, needed);
  EXPECT_EQ(find(c, "envelope", "printed (25)-(26)").steps, needed);
  EXPECT_EQ(c.verdict, Verdict::kPass) << c.reason;
  options.max_envelope_steps = static_cast<int>(needed / 4);  // 0.99^(needed/4) = 0.1: not yet 1 %
  const ErrorSimulationCheck short_run = check_error_simulation(model, g, held, {}, options);
  EXPECT_EQ(find(short_run, "envelope", "printed (25)-(26)").steps, needed / 4);
  EXPECT_EQ(short_run.verdict, Verdict::kInconclusive) << short_run.reason;
  EXPECT_THAT(short_run.reason, HasSubstr("(V11)"));
}

TEST(ErrorSimulationOptions, ValidateNamesTheField) {
  const auto field_of = [](ErrorSimulationOptions o) {
    try {
      o.validate();
    } catch (const common::InvalidOption& e) {
      return e.field();
    }
    return std::string("(valid)");
  };
  EXPECT_EQ(field_of({}), "(valid)");
  ErrorSimulationOptions o;
  o.runs = 0;
  EXPECT_EQ(field_of(o), "ErrorSimulationOptions::runs");
  o = {};
  o.initial_error = std::nan("");
  EXPECT_EQ(field_of(o), "ErrorSimulationOptions::initial_error");
  o = {};
  o.envelope_steps = 0;
  EXPECT_EQ(field_of(o), "ErrorSimulationOptions::envelope_steps");
  o = {};
  o.max_envelope_steps = o.envelope_steps - 1;
  EXPECT_EQ(field_of(o), "ErrorSimulationOptions::max_envelope_steps");
  o = {};
  // checked before any work, even for a model the check would not run on
  const models::Model generic = model_test::generic_model("[[0.5]]", "[[1]]", "[[1]]", "[[5]]");
  o.envelope_steps = 0;
  EXPECT_THROW(check_error_simulation(generic, models::GainsRecord{}, {}, o), common::InvalidOption);
}

}  // namespace
}  // namespace spoofguard::verify
