// Tests for Theorem R over a declared sampling pattern (verify/src/sampling_pattern.cpp and the
// multi-P program of verify/src/realizable*.cpp; docs/math.md 10.9). A scalar generic model with an
// attacked and a trusted channel, the trusted one every second step: the mode matrices J(S) are built
// here from (S3) directly, and the verdict is compared with their periodic product (refusal), with
// CSDP on the exported multi-P program and a dense check of the Lyapunov matrices found (pass), and
// with the check of the same model without a declared pattern (period 1 everywhere).
#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include <Eigen/Eigenvalues>
#include <functional>
#include <string>
#include <vector>

#include "csdp_runner.hpp"
#include "spoofguard/common/error.hpp"
#include "spoofguard/models/model.hpp"
#include "spoofguard/runtime/observer.hpp"
#include "spoofguard/verify/identifiability.hpp"
#include "spoofguard/verify/realizable.hpp"
#include "spoofguard/verify/sampling_pattern.hpp"
#include "spoofguard/verify/verification.hpp"

namespace spoofguard::verify {
namespace {

using Eigen::MatrixXd;
using ::testing::HasSubstr;

// A generic model x_{k+1} = x_k with f = 0 (beta = eta = 0: the linear route) and these sensors.
models::Model unit_state_model(const std::string& name, const std::string& sensors) {
  const std::string text = "[model]\nname = \"" + name + "\"\nkind = \"generic\"\ndt = 0.05\n[linear]\nA = [[1]]\n" +
                           "[sensors]\n" + sensors +
                           "\n[assumption3]\nrho = 0\nbeta = 0\neta = 0\n"
                           "[lmi]\nepsilon1 = \"search\"\nepsilon2 = \"search\"\nnu = \"search\"\n";
  return models::parse_model(text, name + ".toml");
}

// y1 = x + theta (attacked), y2 = x (trusted); A_ft = 0.05 * 10 I = 0.5 I. N = {0}: y2 sees x,
// then y1 sees theta.
models::Model scalar_model(const std::string& sample_period) {
  return unit_state_model("scalar_two_sources",
                          "C = [[1], [1]]\nPhi = [[1], [0]]\nA_f = [[10, 0], [0, 10]]\n" + sample_period);
}

// (S3) of docs/math.md 4.6 for this model, written out: xi = (x~, w~1, w~2, theta~),
// D_S = diag(1, trusted_sampled).
MatrixXd mode_matrix(const MatrixXd& M, const MatrixXd& gamma_w, bool trusted_sampled) {
  MatrixXd D = MatrixXd::Identity(2, 2);
  D(1, 1) = trusted_sampled ? 1.0 : 0.0;
  const MatrixXd C = (MatrixXd(2, 1) << 1, 1).finished(), Phi = (MatrixXd(2, 1) << 1, 0).finished();
  const MatrixXd A_ft = 0.5 * MatrixXd::Identity(2, 2);
  MatrixXd J = MatrixXd::Zero(4, 4);
  J(0, 0) = 1.0;
  J.block(0, 1, 1, 2) = -M.topRows(1) * D;
  J.block(1, 0, 2, 1) = A_ft * D * C;
  J.block(1, 1, 2, 2) = MatrixXd::Identity(2, 2) - A_ft - M.bottomRows(2) * D;
  J.block(1, 3, 2, 1) = A_ft * D * Phi;
  J.block(3, 0, 1, 1) = -gamma_w * A_ft * D * C;
  J(3, 3) = 1.0 - (gamma_w * A_ft * D * Phi)(0, 0);
  return J;
}

double spectral_radius(const MatrixXd& J) { return Eigen::EigenSolver<MatrixXd>(J, false).eigenvalues().cwiseAbs().maxCoeff(); }

struct Gains {
  MatrixXd M = MatrixXd(3, 2);        // correction_gain, rows x, w1, w2
  MatrixXd attack = MatrixXd::Zero(1, 3);  // attack_gain; its last m = 2 columns are Gamma_w
  MatrixXd gamma_w() const { return attack.rightCols(2); }
};

// Stable when every channel is sampled (spectral radius 0.674), unstable sampled every second step.
Gains unstable_under_pattern() {
  Gains g;
  g.M << -1.2, -0.3, 1.9, 2.0, -1.2, -0.4;
  g.attack.rightCols(2) << 1.8, -2.4;
  return g;
}

// Spectral radius 0.523 sampled every step and 0.581 per step over the periodic pattern.
Gains stable_under_pattern() {
  Gains g;
  g.M << 0.8, 0.9, 0.8, 0.8, 0.3, 1.0;
  g.attack.rightCols(2) << 1.6, -2.0;
  return g;
}

TEST(SamplingPattern, ModelFileDeclaresThePeriodsInSteps) {
  EXPECT_EQ(scalar_model("sample_period = [0.05, 0.1]").sample_period_steps, (std::vector<int>{1, 2}));
  EXPECT_EQ(scalar_model("").sample_period_steps, (std::vector<int>{1, 1}));
  EXPECT_THROW(scalar_model("sample_period = [0.05, 0.07]"), common::InputError);
  EXPECT_THROW(scalar_model("sample_period = [0.05]"), common::InputError);
  EXPECT_THROW(scalar_model("sample_period = [0.05, -0.1]"), common::InputError);
  try {
    scalar_model("sample_period = [0.05, 0.12]");
  } catch (const common::InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("scalar_two_sources.toml: sensors.sample_period: expected every period a positive "
                                    "integer multiple of model.dt"));
  }
}

// One source of period p: modes 0 .. p-1, transitions g -> g+1 unsampled (g < p-1) and g -> 0 sampled.
TEST(SamplingPattern, OneSlowSourceHasACounterPerStepSinceItsSample) {
  const models::Model model = scalar_model("sample_period = [0.05, 0.15]");
  const SamplingPattern pattern = sampling_pattern(model);
  ASSERT_EQ(pattern.mode_count, 3);
  EXPECT_EQ(pattern.transitions.size(), 5u);  // 0->1, 1->2 unsampled; 0->0, 1->0, 2->0 sampled
  for (const SamplingTransition& t : pattern.transitions) {
    EXPECT_TRUE(t.sampled[0]);
    if (t.sampled[1]) {
      EXPECT_EQ(t.to, 0);
    } else {
      EXPECT_EQ(t.to, t.from + 1);
      EXPECT_LT(t.to, 3);
    }
  }
  ASSERT_EQ(pattern.periodic_schedule.size(), 3u);
  EXPECT_FALSE(pattern.periodic_schedule[0][1]);
  EXPECT_FALSE(pattern.periodic_schedule[1][1]);
  EXPECT_TRUE(pattern.periodic_schedule[2][1]);
}

// Two slow sources (periods 2 and 3): the modes are the pairs of counters, 2 x 3 = 6; from (g1, g2)
// each source is sampled or, below its period minus one, not: (2 + 1)(2 + 2 + 1) = 15 transitions;
// the periodic pattern is 6 steps long (the lcm).
TEST(SamplingPattern, SeveralSlowSourcesTakeTheProductOfTheirCounters) {
  const models::Model model = unit_state_model(
      "three_channels",
      "C = [[1], [1], [1]]\nPhi = [[1], [0], [0]]\nA_f = [[10, 0, 0], [0, 10, 0], [0, 0, 10]]\n"
      "sample_period = [0.05, 0.1, 0.15]");
  const SamplingPattern pattern = sampling_pattern(model);
  EXPECT_EQ(pattern.mode_count, 6);
  EXPECT_EQ(pattern.transitions.size(), 15u);
  ASSERT_EQ(pattern.periodic_schedule.size(), 6u);
  int samples_2 = 0, samples_3 = 0;
  for (const std::vector<bool>& step : pattern.periodic_schedule) {
    EXPECT_TRUE(step[0]);
    samples_2 += step[1] ? 1 : 0;
    samples_3 += step[2] ? 1 : 0;
  }
  EXPECT_EQ(samples_2, 3);
  EXPECT_EQ(samples_3, 2);
  // no path leaves a source unsampled for its whole period: every path of 7 steps from mode 0, with
  // the runs without a sample counted here (at most 1 for period 2, 2 for period 3)
  int paths = 0;
  const std::function<void(int, int, int, int)> walk = [&](int mode, int run_2, int run_3, int depth) {
    EXPECT_LE(run_2, 1);
    EXPECT_LE(run_3, 2);
    if (depth == 7) {
      ++paths;
      return;
    }
    for (const SamplingTransition& t : pattern.transitions) {
      if (t.from != mode) continue;
      EXPECT_TRUE(t.sampled[0]);
      walk(t.to, t.sampled[1] ? 0 : run_2 + 1, t.sampled[2] ? 0 : run_3 + 1, depth + 1);
    }
  };
  walk(0, 0, 0, 0);
  // and no covered sequence is missing: every sequence of sampled/unsampled bits of the two slow
  // sources over 7 steps, from a step that sampled both (mode 0), in which neither is missing for its
  // period, counted here; each is one path (a dropped transition would over-claim the certificate)
  int covered = 0;
  for (unsigned bits = 0; bits < (1U << 14); ++bits) {
    int run_2 = 0, run_3 = 0;
    bool ok = true;
    for (int k = 0; k < 7 && ok; ++k) {
      run_2 = ((bits >> (2 * k)) & 1U) ? 0 : run_2 + 1;
      run_3 = ((bits >> (2 * k + 1)) & 1U) ? 0 : run_3 + 1;
      ok = run_2 <= 1 && run_3 <= 2;
    }
    covered += ok ? 1 : 0;
  }
  EXPECT_GT(covered, 0);
  EXPECT_EQ(paths, covered);
}

// Where the trusted source is not sampled the quotient (N = {0}) keeps the eigenvalue 1: no single
// P can decrease in that step (docs/math.md 10.9).
TEST(SamplingPattern, TheUnsampledStepHasTheEigenvalueOne) {
  const Gains g = stable_under_pattern();
  EXPECT_NEAR(spectral_radius(mode_matrix(g.M, g.gamma_w(), false)), 1.0, 1e-9);
  const models::Model model = scalar_model("sample_period = [0.05, 0.1]");
  EXPECT_TRUE(sampled_joint_error_matrix(model, g.M, g.attack, MatrixXd::Zero(1, 1), {true, false})
                  .isApprox(mode_matrix(g.M, g.gamma_w(), false)));
}

TEST(SamplingPattern, AnUnstablePeriodicProductIsRefused) {
  const Gains g = unstable_under_pattern();
  const MatrixXd sampled = mode_matrix(g.M, g.gamma_w(), true), unsampled = mode_matrix(g.M, g.gamma_w(), false);
  ASSERT_LT(spectral_radius(sampled), 0.7);              // stable sampled every step
  ASSERT_GT(spectral_radius(sampled * unsampled), 1.7);  // the period's product: > 1.3 per step
  const models::Model every_step = scalar_model("");
  EXPECT_EQ(check_realizable(every_step, g.M, g.attack, LmiConstants{}).verdict, Verdict::kPass);
  const RealizableCheck c = check_realizable(scalar_model("sample_period = [0.05, 0.1]"), g.M, g.attack, LmiConstants{});
  EXPECT_EQ(c.verdict, Verdict::kFail) << c.reason;
  EXPECT_THAT(c.reason, HasSubstr("under the declared sampling pattern"));
  EXPECT_NEAR(c.quotient_spectral_radius, std::sqrt(spectral_radius(sampled * unsampled)), 1e-9);
}

TEST(SamplingPattern, AStablePatternPassesWithLyapunovMatricesCheckedHereAndCsdpAgrees) {
  const Gains g = stable_under_pattern();
  const models::Model model = scalar_model("sample_period = [0.05, 0.1]");
  const MatrixXd sampled = mode_matrix(g.M, g.gamma_w(), true), unsampled = mode_matrix(g.M, g.gamma_w(), false);
  ASSERT_LT(std::sqrt(spectral_radius(sampled * unsampled)), 0.6);
  const RealizableCheck c = check_realizable(model, g.M, g.attack, LmiConstants{});
  ASSERT_EQ(c.verdict, Verdict::kPass) << c.reason;
  EXPECT_EQ(c.mode_count, 2);
  EXPECT_THAT(c.reason, HasSubstr("not random dropouts"));
  // (D31) at the margin's P_0, P_1, with this file's mode matrices (U = I: N = {0}, up to the sign
  // of the basis vectors, so compare in the check's coordinates): 0 -> 0 and 1 -> 0 sampled, 0 -> 1 not.
  ASSERT_EQ(c.mode_lyapunov.size(), 2u);
  const MatrixXd U = neutral_subspace(model).complement;
  const MatrixXd Js = U.transpose() * sampled * U, Ju = U.transpose() * unsampled * U;
  const MatrixXd& P0 = c.mode_lyapunov[0];
  const MatrixXd& P1 = c.mode_lyapunov[1];
  const auto largest = [](const MatrixXd& T) {
    return Eigen::SelfAdjointEigenSolver<MatrixXd>(0.5 * (T + T.transpose())).eigenvalues().maxCoeff();
  };
  EXPECT_LT(largest(Js.transpose() * P0 * Js - P0), -0.5 * c.margin);
  EXPECT_LT(largest(Js.transpose() * P0 * Js - P1), -0.5 * c.margin);
  EXPECT_LT(largest(Ju.transpose() * P1 * Ju - P0), -0.5 * c.margin);
  EXPECT_GE(c.rate, std::sqrt(spectral_radius(sampled * unsampled)) - 1e-9);  // no certificate beats the cycle
  // the geometry a synthesis computes once per search gives the same cycle radius
  const QuotientGeometry geometry = quotient_geometry(model);
  EXPECT_TRUE(geometry.pattern_declared);
  EXPECT_NEAR(periodic_quotient_radius(geometry, g.M, g.attack), std::sqrt(spectral_radius(sampled * unsampled)), 1e-9);
  EXPECT_EQ(periodic_quotient_radius(geometry, g.M, g.attack),
            periodic_quotient_radius(model, g.M, g.attack, kHeadingPolygonVertices));
  // CSDP on the exported multi-P program: a positive margin (and none for the refused gains)
  const RealizableProblem problem = realizable_problem(model, g.M, g.attack, LmiConstants{});
  EXPECT_EQ(problem.variable_count(), 2 * 10 + 1);
  const test_support::CsdpResult csdp = test_support::run_csdp_on_text(sdpa_text(problem.sdp(), "pattern"));
  ASSERT_GT(csdp.y.size(), 0) << csdp.output;
  EXPECT_GT(csdp.margin(), 1e-3);
  const Gains bad = unstable_under_pattern();
  const test_support::CsdpResult refused = test_support::run_csdp_on_text(
      sdpa_text(realizable_problem(model, bad.M, bad.attack, LmiConstants{}).sdp(), "pattern_refused"));
  ASSERT_GT(refused.y.size(), 0) << refused.output;
  EXPECT_LT(refused.margin(), 1e-7);
}

// The observer of this file's model: x_{k+1} = x_k, so the nonlinear part of (7) is 0.
struct UnitStateDynamics {
  static constexpr int kStates = 1;
  static constexpr int kInputs = 1;
  using State = runtime::Vector<double, 1>;
  using Input = runtime::Vector<double, 1>;
  State f(const State&, const Input&) const noexcept { return State{0.0}; }
};

// The certificate is about the observer that runs: runtime::Observer, fed the trusted channel as NaN
// on the steps where it is not due, moves the joint error xi = (x - x^, w - w^, theta - theta^) by
// exactly the mode matrices built here from (S3): sampled, then unsampled, over each period.
TEST(SamplingPattern, TheRuntimeObserverMovesTheErrorByTheModeMatrices) {
  const Gains g = stable_under_pattern();
  runtime::Gains<double, 1, 2, 1> gains{};
  gains.dt = 0.05;
  gains.A[0][0] = 1.0;
  gains.C[0][0] = gains.C[1][0] = 1.0;
  gains.Phi[0][0] = 1.0;
  gains.A_ft[0][0] = gains.A_ft[1][1] = 0.5;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 2; ++j) gains.correction_gain[i][j] = g.M(i, j);
    gains.attack_gain[0][i] = g.attack(0, i);
  }
  gains.initial_state_map[0][1] = 1.0;
  runtime::Observer<double, 1, 2, 1, UnitStateDynamics> observer(gains, UnitStateDynamics{});
  const double x = 0.7, theta = -1.3;  // the plant at rest and a constant attack
  const double w0[2] = {0.4, 0.9};     // the on-board filter, not yet settled
  ASSERT_EQ(observer.set_state({0.2}, {w0[0], w0[1]}, {-0.1, 0.3}, {0.5}), runtime::StepStatus::kOk);
  const auto joint_error = [&] {
    Eigen::Vector4d xi;
    xi << x - observer.state_estimate()[0], observer.filter_state()[0] - observer.filter_estimate()[0],
        observer.filter_state()[1] - observer.filter_estimate()[1], theta - observer.attack_estimate()[0];
    return xi;
  };
  const MatrixXd sampled = mode_matrix(g.M, g.gamma_w(), true), unsampled = mode_matrix(g.M, g.gamma_w(), false);
  const MatrixXd period = unsampled * sampled;
  Eigen::Vector4d expected = joint_error();
  for (int k = 0; k < 6; ++k) {
    const Eigen::Vector4d start = joint_error();
    const bool due = k % 2 == 0;
    const runtime::Vector<double, 2> y = {x + theta, due ? x : std::nan("")};
    EXPECT_EQ(observer.step(y, {0.0}), due ? runtime::StepStatus::kOk : runtime::StepStatus::kMeasurementPartial);
    const Eigen::Vector4d step_expected = (due ? sampled : unsampled) * start;
    EXPECT_LT((joint_error() - step_expected).norm(), 1e-12) << "step " << k;
    if (!due) {
      expected = period * expected;  // one period from its first step
      EXPECT_LT((joint_error() - expected).norm(), 1e-12) << "period ending at step " << k;
    }
  }
  EXPECT_GT(expected.norm(), 1e-3);  // still far from 0: the comparison is not of two zeros
}

// Gains of the record form (K = I, L, Q = 0.3 I) for `model`, any values: the patterns below are
// refused before the gains matter.
models::GainsRecord plain_record(const models::Model& model) {
  models::GainsRecord g;
  g.model_name = model.name;
  g.K = MatrixXd::Identity(model.p(), model.p());
  g.L = MatrixXd::Zero(model.m(), model.p());
  g.L.rightCols(model.m()) = 0.2 * MatrixXd::Identity(model.m(), model.m());
  g.Q = 0.3 * MatrixXd::Identity(model.p(), model.p());
  return g;
}

// A pattern the program does not treat (a slow source on the S-procedure route; more than
// kMaxSamplingModes modes): the check says so with the declared pattern in its report, and the SDPA
// export refuses with the same sentence instead of writing the every-step program.
TEST(SamplingPattern, APatternNotTreatedIsReportedAndNotExported) {
  const std::string sproc =
      "[model]\nname = \"sproc_slow\"\nkind = \"generic\"\ndt = 0.05\n[linear]\nA = [[0.9, 0.0], [0.1, 0.5]]\n"
      "[sensors]\nC = [[1.0, 0.0], [0.0, 1.0]]\nPhi = [[1.0], [0.0]]\nA_f = [[10.0, 0.0], [0.0, 10.0]]\n"
      "sample_period = [0.05, 0.1]\n[assumption3]\nrho = 0.02\nbeta = 0.001\neta = 0\n"
      "[lmi]\nepsilon1 = \"search\"\nepsilon2 = \"search\"\nnu = \"search\"\n";
  const models::Model many = unit_state_model(
      "many_modes",
      "C = [[1], [1], [1]]\nPhi = [[1], [0], [0]]\nA_f = [[10, 0, 0], [0, 10, 0], [0, 0, 10]]\n"
      "sample_period = [0.05, 0.45, 0.5]");  // 9 x 10 = 90 modes
  struct Case {
    models::Model model;
    std::string trouble, description;
  };
  const std::vector<Case> cases = {
      {models::parse_model(sproc, "sproc_slow.toml"), "on the s_procedure route is not treated",
       "channel 2 every 2 steps or sooner; the rest every step"},
      {many, "more than 64 modes",
       "channel 2 every 9 steps or sooner; channel 3 every 10 steps or sooner; the rest every step"}};
  for (const Case& c : cases) {
    const models::GainsRecord g = plain_record(c.model);
    const models::ObserverMatrices om = models::derive_observer_matrices(c.model, g.K, g.L, g.Q);
    LmiConstants constants;
    constants.rho = 0.02, constants.beta = 0.001, constants.eta = 0.0;
    const RealizableCheck check = check_realizable(c.model, om.correction_gain, om.attack_gain, constants);
    EXPECT_NE(check.verdict, Verdict::kPass) << c.model.name;
    EXPECT_THAT(check.reason, HasSubstr(c.trouble)) << c.model.name;
    EXPECT_EQ(check.sampling_description, c.description) << c.model.name;
    try {
      (void)realizable_sdpa_text(c.model, g, ScalarType::kDouble);
      ADD_FAILURE() << c.model.name << ": the program was exported";
    } catch (const common::InputError& e) {
      EXPECT_EQ(e.key(), "sensors.sample_period") << c.model.name;
      EXPECT_THAT(e.what(), HasSubstr(c.trouble)) << c.model.name;
    }
  }
}

// Every channel declared at period 1 is the check without a pattern: one mode, the vertices of
// (D28) (U^T J U with the joint error matrix of identifiability.hpp), the same numbers.
TEST(SamplingPattern, PeriodOneEverywhereIsTheCheckWithoutAPattern) {
  const Gains g = stable_under_pattern();
  const models::Model declared = scalar_model("sample_period = [0.05, 0.05]");
  const models::Model plain = scalar_model("");
  const RealizableProblem problem = realizable_problem(declared, g.M, g.attack, LmiConstants{});
  EXPECT_EQ(problem.mode_count, 1);
  ASSERT_EQ(problem.vertices.size(), 1u);
  const MatrixXd U = neutral_subspace(declared).complement;
  EXPECT_EQ(problem.vertices[0], U.transpose() * joint_error_matrix(declared, g.M, g.attack, MatrixXd::Zero(1, 1)) * U);
  EXPECT_EQ(problem.variable_count(), 10 + 1);
  const RealizableCheck a = check_realizable(declared, g.M, g.attack, LmiConstants{});
  models::Model built_in_code = plain;
  built_in_code.sample_period_steps.clear();  // a Model built in code: every channel every step
  const RealizableCheck b = check_realizable(built_in_code, g.M, g.attack, LmiConstants{});
  EXPECT_EQ(a.verdict, Verdict::kPass) << a.reason;
  EXPECT_EQ(a.verdict, b.verdict);
  EXPECT_EQ(a.rate, b.rate);
  EXPECT_EQ(a.margin, b.margin);
  EXPECT_EQ(a.lyapunov, b.lyapunov);
  EXPECT_NEAR(a.vertex_spectral_radius, spectral_radius(mode_matrix(g.M, g.gamma_w(), true)), 1e-9);
}

}  // namespace
}  // namespace spoofguard::verify
