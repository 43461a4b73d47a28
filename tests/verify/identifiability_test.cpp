// Tests for verify/src/identifiability.cpp (check 7, docs/identifiability.md): the leak of a step
// attack into the state estimate, from the spectral projector of J, against two independent routes
// (the runtime observer itself on a step attack, and powers of J), on the paper's gains, the
// hand-made heading gains (LMI (27) certified) and random gain sets.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>

#include "deadbeat_gains.hpp"
#include "spoofguard/common/error.hpp"
#include "spoofguard/runtime/observer.hpp"
#include "spoofguard/verify/verification.hpp"

namespace spoofguard::verify {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

models::Model paper_model() { return models::load_model(SPOOFGUARD_SOURCE_DIR "/models/car_like_paper.toml"); }
models::Model heading_model() { return models::load_model(SPOOFGUARD_SOURCE_DIR "/models/car_like_heading.toml"); }

models::ObserverMatrices matrices_of(const models::Model& model, const char* record) {
  const models::GainsRecord g = models::load_gains_record(std::string(SPOOFGUARD_SOURCE_DIR "/models/gains/") + record, model);
  return models::derive_observer_matrices(model, g.K, g.L, g.Q);
}

// Route 3: iterate the linear joint error from the step, xi_{k+1} = J xi_k, until it stops moving.
VectorXd iterated_final_error(const MatrixXd& J, const VectorXd& xi0) {
  VectorXd xi = xi0;
  for (int k = 0; k < 200000; ++k) {
    const VectorXd next = J * xi;
    if ((next - xi).norm() < 1e-15) return next;
    xi = next;
  }
  return xi;
}

TEST(Identifiability, PaperGainsLeakNothingBecauseTheStateEstimateIsDeadReckoning) {
  const models::Model model = paper_model();
  const models::ObserverMatrices om = matrices_of(model, "paper_gains.json");
  // The paper's structure: K = 10 I, L touches only the filter rows, so K^-1 L^T has zero state rows.
  ASSERT_EQ(om.correction_gain.topRows(model.n()).cwiseAbs().maxCoeff(), 0.0);
  const IdentifiabilityCheck c = check_identifiability(model, om.correction_gain, om.attack_gain);
  ASSERT_EQ(c.projector.leak.size(), 2u);
  ASSERT_TRUE(c.simulated.has_value());
  for (std::size_t j = 0; j < 2; ++j) {
    EXPECT_LE(c.projector.leak[j], 1e-14) << j;
    EXPECT_LE(c.simulated->leak[j], 1e-14) << j;
  }
  EXPECT_EQ(c.verdict, Verdict::kPass);
  EXPECT_NEAR(c.rho_joint, 1.0, 1e-9);  // the neutral direction exists for every gain
}

TEST(Identifiability, NeutralDirectionIsAFixedPointOfTheRuntimeObserver) {
  // The report says "a 1 m attack on theta2 can end as a 1 m error in y^". Put the runtime observer
  // on the reported direction (its state, filter and attack parts, as reported) while the car drives
  // at the check's operating point u = (v_max/2, 0), and check that the joint error never leaves it.
  const models::Model model = heading_model();
  const models::ObserverMatrices om = matrices_of(model, "heading_hand_gains.json");
  const IdentifiabilityCheck c = check_identifiability(model, om.correction_gain, om.attack_gain);
  ASSERT_GE(c.neutral_directions.size(), 2u);
  const NeutralDirection& d = c.neutral_directions[1];
  EXPECT_NE(d.description.find("1 m attack on theta2 can end as a 1 m error in y^"), std::string::npos)
      << d.description;
  EXPECT_NEAR(d.state_part(1), 1.0, 1e-12);
  EXPECT_NEAR(d.attack_part(1), -1.0, 1e-12);
  const Eigen::Vector2d u(model.vehicle.v_max / 2, 0.0);
  ASSERT_EQ(c.point.u, u);

  runtime::Gains<double, 3, 3, 2> g{};
  g.dt = model.dt;
  const MatrixXd A_ft = models::augment(model).A_ft;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      g.A[i][j] = model.A(i, j);
      g.C[i][j] = model.C(i, j);
      g.A_ft[i][j] = A_ft(i, j);
      g.correction_gain[i][j] = om.correction_gain(i, j);
      g.correction_gain[i + 3][j] = om.correction_gain(i + 3, j);
    }
    for (int j = 0; j < 2; ++j) g.Phi[i][j] = model.Phi(i, j);
  }
  for (int q = 0; q < 2; ++q) {
    for (int j = 0; j < 6; ++j) g.attack_gain[q][j] = om.attack_gain(q, j);
  }
  g.vehicle = {model.vehicle.wheelbase, model.vehicle.v_max, model.vehicle.delta_max};
  runtime::Observer<double, 3, 3, 2> observer(g);
  // Joint error xi = (x - x^, w - w^, theta - theta^) = the reported direction.
  VectorXd x = c.point.x;
  const VectorXd theta = (VectorXd(2) << 0.0, 0.7).finished();  // some attack on y
  const VectorXd w = model.C * x + model.Phi * theta;
  VectorXd direction(8);
  direction << d.state_part, d.filter_part, d.attack_part;
  const VectorXd x_hat = x - d.state_part, w_hat = w - d.filter_part, theta_hat = theta - d.attack_part;
  ASSERT_EQ(observer.set_state({x_hat(0), x_hat(1), x_hat(2)}, {w(0), w(1), w(2)}, {w_hat(0), w_hat(1), w_hat(2)},
                               {theta_hat(0), theta_hat(1)}),
            runtime::StepStatus::kOk);
  double largest_gap = 0;
  for (int k = 0; k < 500; ++k) {
    const VectorXd y = model.C * x + model.Phi * theta;
    ASSERT_EQ(observer.step({y(0), y(1), y(2)}, {u(0), u(1)}), runtime::StepStatus::kOk);
    x = model.A * x + models::nonlinearity(model, x, u);
    VectorXd error(8);
    for (int i = 0; i < 3; ++i) {
      error(i) = x(i) - observer.state_estimate()[static_cast<std::size_t>(i)];
      error(3 + i) = observer.filter_state()[static_cast<std::size_t>(i)] -
                     observer.filter_estimate()[static_cast<std::size_t>(i)];
    }
    for (int i = 0; i < 2; ++i) error(6 + i) = theta(i) - observer.attack_estimate()[static_cast<std::size_t>(i)];
    largest_gap = std::max(largest_gap, (error - direction).norm());
  }
  EXPECT_GT(x(0), c.point.x(0) + 1.0);  // the car really drove
  EXPECT_LT(largest_gap, 1e-9);          // rounding of positions that grow along the drive
}

TEST(Identifiability, CertifiedHeadingGainsLeakPartOfEveryAttack) {
  // heading_hand_gains.json passes LMI (27) (verification_report_test); they must correct x^ from
  // the measurement and so part of a step attack stays in x^.
  const models::Model model = heading_model();
  const models::ObserverMatrices om = matrices_of(model, "heading_hand_gains.json");
  const IdentifiabilityCheck c = check_identifiability(model, om.correction_gain, om.attack_gain);
  const MatrixXd J = joint_error_matrix(model, om.correction_gain, om.attack_gain,
                                        nonlinearity_jacobian(model, c.point));
  // By hand (docs/verify.md, "Hand-built gains"): each attacked channel i is (x~_i, w~_i, theta~_i)
  // with A_ft = 0.5, M_i = [0.5; 0.5] and g = Gamma_w(i, i); J_i has right eigenvector (1, 0, -1) and
  // left eigenvector (2g, -g, -1) at 1, so P1 (0, 0, 1) has state part -1 / (1 + 2g): leak 1 / (1 + 2g).
  // (The heading column of Df does not enter: phi~ is not excited, its channel is decoupled.)
  for (int j = 0; j < 2; ++j) {
    const double g = om.attack_gain(j, 3 + j);
    ASSERT_NEAR(om.attack_gain(j, 3 + (1 - j)), 0.0, 1e-15);
    EXPECT_NEAR(c.projector.leak[static_cast<std::size_t>(j)], 1.0 / (1.0 + 2.0 * g), 1e-12) << j;
  }
  for (int j = 0; j < 2; ++j) {
    VectorXd xi0 = VectorXd::Zero(8);
    xi0(6 + j) = 1.0;
    const double iterated = iterated_final_error(J, xi0).head(3).norm();
    EXPECT_GT(iterated, 0.05) << j;
    EXPECT_NEAR(c.projector.leak[static_cast<std::size_t>(j)], iterated, 1e-12) << j;
    EXPECT_NEAR(c.simulated->leak[static_cast<std::size_t>(j)], iterated, kLeakAgreementTolerance) << j;
  }
}

// A stable mode at 0.99995 beside the eigenvalue 1 is not part of the eigenvalue-1 cluster. J on
// (x~, w~, theta~), n = m = q = 1: x~' = x~ + c theta~, theta~' = lambda theta~, so a unit step ends
// with x~ = sum_k c lambda^k = c / (1 - lambda) (geometric series, independent of the projector).
TEST(Identifiability, ASlowStableModeIsNotLumpedIntoTheEigenvalueOneCluster) {
  const double lambda = 0.99995, c = 2.5e-5;
  MatrixXd J(3, 3);
  J << 1, 0, c, 0, 0.5, 0, 0, 0, lambda;
  const ProjectorLeak p = projector_leak(J, 1, 1, 1);
  EXPECT_EQ(p.eigenvalue_one_multiplicity, 1);
  EXPECT_TRUE(p.settles);
  EXPECT_NEAR(p.leak[0], c / (1 - lambda), 1e-9);  // 0.5
  // A Jordan block of size 2 at 1 is still one cluster of size 2 (split by rounding only), and the
  // step it excites drifts: an infinite leak.
  MatrixXd jordan(3, 3);
  jordan << 1, 0, 1, 0, 0.5, 0, 0, 0, 1;
  const ProjectorLeak q = projector_leak(jordan, 1, 1, 1);
  EXPECT_EQ(q.eigenvalue_one_multiplicity, 2);
  EXPECT_TRUE(std::isinf(q.leak[0]));
}

// Random gains: K = B B^T + I/2, L random, Q diagonal; kept when the joint error settles.
struct RandomGains {
  MatrixXd K, L, Q;
};
RandomGains random_gains(std::mt19937_64& rng, const models::Model& model, double l_scale) {
  const auto uniform = [&rng](double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(rng() >> 11) * 0x1.0p-53;
  };
  const int p = model.p(), m = model.m();
  MatrixXd B(p, p);
  for (int i = 0; i < p; ++i) {
    for (int j = 0; j < p; ++j) B(i, j) = uniform(-1, 1);
  }
  RandomGains g;
  g.K = B * B.transpose() + 0.5 * MatrixXd::Identity(p, p);
  g.L = MatrixXd(m, p);
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < p; ++j) g.L(i, j) = l_scale * uniform(-1, 1);
  }
  g.Q = MatrixXd::Zero(p, p);
  for (int i = 0; i < p; ++i) g.Q(i, i) = uniform(0.5, 3.0);
  return g;
}

TEST(Identifiability, ProjectorLeakEqualsTheSimulatedLeakOnRandomGains) {
  std::mt19937_64 rng(6);
  int accepted = 0, tried = 0, leaking = 0;
  for (const models::Model& model : {heading_model(), paper_model()}) {
    int accepted_here = 0;
    while (accepted_here < 12 && tried < 5000) {
      ++tried;
      const RandomGains g = random_gains(rng, model, 1.5);
      const models::ObserverMatrices om = models::derive_observer_matrices(model, g.K, g.L, g.Q);
      const IdentifiabilityOperatingPoint point = identifiability_operating_point(model);
      const MatrixXd J = joint_error_matrix(model, om.correction_gain, om.attack_gain,
                                            nonlinearity_jacobian(model, point));
      const ProjectorLeak projector = projector_leak(J, model.n(), model.m(), model.q());
      bool finite = projector.settles;
      for (double l : projector.leak) finite = finite && std::isfinite(l);
      if (!finite) continue;
      // Slowest mode: keep the runs short enough to settle within the simulation's budget.
      const Eigen::VectorXcd lambda = Eigen::EigenSolver<MatrixXd>(J, false).eigenvalues();
      double slowest = 0;
      for (Eigen::Index i = 0; i < lambda.size(); ++i) {
        if (std::abs(lambda(i) - 1.0) > 1e-4) slowest = std::max(slowest, std::abs(lambda(i)));
      }
      if (slowest > 0.995) continue;
      const SimulatedLeak simulated = simulated_leak(model, om.correction_gain, om.attack_gain, point, kLeakStepAmplitude);
      for (std::size_t j = 0; j < projector.leak.size(); ++j) {
        ASSERT_TRUE(simulated.settled[j]) << model.name << " channel " << j;
        EXPECT_NEAR(projector.leak[j], simulated.leak[j], kLeakAgreementTolerance * std::max(1.0, projector.leak[j]))
            << model.name << " gain set " << accepted << " channel " << j;
        if (projector.leak[j] > 0.05) ++leaking;
      }
      ++accepted_here;
      ++accepted;
    }
  }
  EXPECT_GE(accepted, 20);
  EXPECT_GE(leaking, 10);  // the comparison is not between zeros
}

TEST(Identifiability, ATrustedSecondYSensorRemovesTheNeutralDirectionOfY) {
  // docs/identifiability.md, "Choosing sensors": a fixed point needs C x~ + Phi theta~ = 0; an
  // unattacked row seeing y forces y~ = 0 there, so only the x direction stays, for every gain.
  std::ifstream in(SPOOFGUARD_SOURCE_DIR "/models/car_like_heading.toml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto replace_line = [&text](const std::string& key, const std::string& line) {
    const std::size_t at = text.find("\n" + key + " = ");
    text.replace(at + 1, text.find('\n', at + 1) - at - 1, line);
  };
  replace_line("C", "C = [[1, 0, 0], [0, 1, 0], [0, 0, 1], [0, 1, 0]]");
  replace_line("Phi", "Phi = [[1, 0], [0, 1], [0, 0], [0, 0]]");
  replace_line("A_f", "A_f = [[10, 0, 0, 0], [0, 10, 0, 0], [0, 0, 10, 0], [0, 0, 0, 10]]");
  const models::Model model = models::parse_model(text, "second_y.toml");
  ASSERT_EQ(model.m(), 4);
  std::mt19937_64 rng(66);
  int checked = 0;
  for (int tries = 0; tries < 2000 && checked < 5; ++tries) {
    const RandomGains g = random_gains(rng, model, 0.4);
    const models::ObserverMatrices om = models::derive_observer_matrices(model, g.K, g.L, g.Q);
    const IdentifiabilityCheck c = check_identifiability(model, om.correction_gain, om.attack_gain);
    if (!c.projector.settles) continue;
    ++checked;
    EXPECT_EQ(c.projector.eigenvalue_one_multiplicity, 1);
    ASSERT_EQ(c.neutral_directions.size(), 1u);
    EXPECT_NEAR(c.neutral_directions[0].state_part(1), 0.0, 1e-9);  // no y~ in it
    EXPECT_GT(std::abs(c.neutral_directions[0].state_part(0)), 0.1);  // the x direction stays
    EXPECT_FALSE(c.simulated.has_value());  // m = 4: the runtime is not instantiated for it
  }
  EXPECT_EQ(checked, 5);
}

TEST(Identifiability, VerdictFailsWhenTheLeakExceedsTheModelsBound) {
  const models::Model base = heading_model();
  const std::string text = std::string("[verify]\nleak_bound = 0.1\n");
  // The heading model file with a [verify] table appended (same file otherwise).
  std::ifstream in(SPOOFGUARD_SOURCE_DIR "/models/car_like_heading.toml");
  const std::string original((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const models::Model strict = models::parse_model(original + "\n" + text, "strict.toml");
  EXPECT_EQ(base.verify.leak_bound, 1.0);  // documented default
  EXPECT_EQ(strict.verify.leak_bound, 0.1);
  const models::ObserverMatrices om = matrices_of(base, "heading_hand_gains.json");
  const IdentifiabilityCheck c = check_identifiability(strict, om.correction_gain, om.attack_gain);
  EXPECT_EQ(c.verdict, Verdict::kFail);
  EXPECT_NE(c.reason.find("against the bound 0.1"), std::string::npos) << c.reason;

  try {
    models::parse_model(original + "\n[verify]\nleak_bound = -1\n", "bad.toml");
    FAIL() << "a negative leak_bound was accepted";
  } catch (const common::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("verify.leak_bound"), std::string::npos) << e.what();
  }
  EXPECT_THROW(models::parse_model(original + "\n[verify]\nleak = 1\n", "bad.toml"), common::InputError);
}

// The identifiability entry of the report's JSON (null when absent).
nlohmann::json identifiability_json(const VerificationReport& r) {
  const nlohmann::json doc = nlohmann::json::parse(report_json(r));
  for (const auto& c : doc.at("checks")) {
    if (c.at("name") == "identifiability") return c;
  }
  return nullptr;
}

TEST(Identifiability, ReportCarriesTheCheckAsJson) {
  const models::Model model = heading_model();
  const models::GainsRecord g = models::load_gains_record(SPOOFGUARD_SOURCE_DIR "/models/gains/heading_hand_gains.json", model);
  const VerificationReport r = verify_gains(model, g);
  const nlohmann::json json = identifiability_json(r);
  ASSERT_FALSE(json.is_null());
  const nlohmann::json* check = &json;
  EXPECT_EQ(check->at("verdict"), "pass");
  EXPECT_NEAR(check->at("rho_joint").get<double>(), 1.0, 1e-9);
  EXPECT_EQ(check->at("leak").size(), 2u);
  EXPECT_EQ(check->at("leak_simulated").size(), 2u);
  EXPECT_EQ(check->at("neutral_directions").size(), 2u);
  EXPECT_EQ(check->at("leak_bound").get<double>(), 1.0);
  // Against the closed form of CertifiedHeadingGainsLeakPartOfEveryAttack, 1 / (1 + 2g).
  const models::ObserverMatrices om = models::derive_observer_matrices(model, g.K, g.L, g.Q);
  for (int j = 0; j < 2; ++j) {
    const double gain = om.attack_gain(j, 3 + j);
    EXPECT_NEAR(check->at("leak").at(j).get<double>(), 1.0 / (1.0 + 2.0 * gain), 1e-12) << j;
    EXPECT_NEAR(check->at("leak_simulated").at(j).get<double>(), 1.0 / (1.0 + 2.0 * gain), kLeakAgreementTolerance) << j;
  }
}

// The LMI-feasible "deadbeat" gains (tests/support/deadbeat_gains.hpp): the joint matrix of each
// attacked channel has the eigenvalue 1 and a pair with |l|^2 = 10/7.
using spoofguard::test_support::deadbeat_gains;

TEST(Identifiability, AnInfiniteLeakFailsAndIsNullInTheJson) {
  const models::Model model = heading_model();
  const models::GainsRecord g = deadbeat_gains();
  const models::ObserverMatrices om = models::derive_observer_matrices(model, g.K, g.L, g.Q);
  const IdentifiabilityCheck c = check_identifiability(model, om.correction_gain, om.attack_gain);
  EXPECT_NEAR(c.rho_joint, std::sqrt(10.0 / 7.0), 1e-6);  // ~1.195
  EXPECT_EQ(c.verdict, Verdict::kFail);
  EXPECT_NE(c.reason.find("does not settle"), std::string::npos) << c.reason;
  for (double l : c.projector.leak) EXPECT_TRUE(std::isinf(l)) << l;

  const nlohmann::json json = identifiability_json(verify_gains(model, g));
  ASSERT_FALSE(json.is_null());
  const nlohmann::json* check = &json;
  EXPECT_EQ(check->at("verdict"), "fail");
  ASSERT_EQ(check->at("leak").size(), 2u);
  for (const auto& l : check->at("leak")) EXPECT_TRUE(l.is_null()) << l;
  for (const auto& l : check->at("leak_simulated")) EXPECT_TRUE(l.is_null()) << l;
}

TEST(Identifiability, AStepRunWhoseBudgetExceedsTheCapIsInconclusive) {
  // Paper gains: x^ is dead reckoning, so the state error is 0 at every step and the projector and
  // the simulated leak agree after any number of steps; but theta~ needs more than two steps to
  // settle, and a cap of 2 is below the budget (V9) of J's slowest stable mode.
  const models::Model model = paper_model();
  const models::ObserverMatrices om = matrices_of(model, "paper_gains.json");
  const IdentifiabilityCheck c = check_identifiability(model, om.correction_gain, om.attack_gain, 2);
  ASSERT_TRUE(c.simulated.has_value());
  EXPECT_FALSE(c.simulated->settled[0]);
  EXPECT_FALSE(c.budget.within_cap());
  EXPECT_FALSE(ran_budget(c, 0)) << "two steps are not the budget (V9) asks for";
  EXPECT_LE(c.max_disagreement, c.agreement_tolerance);
  EXPECT_EQ(c.verdict, Verdict::kInconclusive);
  EXPECT_NE(c.reason.find("did not settle within 2 steps"), std::string::npos) << c.reason;
  EXPECT_NE(c.reason.find("more than the cap of 2"), std::string::npos) << c.reason;
  // With the default cap the same gains settle and pass.
  EXPECT_EQ(check_identifiability(model, om.correction_gain, om.attack_gain).verdict, Verdict::kPass);
}

TEST(Identifiability, TheStepBudgetFollowsTheSlowestStableMode) {
  // Hand-built heading gains: every eigenvalue of J other than the neutral 1s has modulus 1/2
  // (G_i's double eigenvalue 0.5 and the roots of l^2 + (3/7) l + 1/4, identifiability.md), so
  // (V9) asks for max(2 ln(1e-9) / ln(1/2), 10 (n + m + q)) steps.
  const models::Model model = heading_model();
  const models::ObserverMatrices om = matrices_of(model, "heading_hand_gains.json");
  const IdentifiabilityCheck c = check_identifiability(model, om.correction_gain, om.attack_gain);
  EXPECT_NEAR(c.budget.slowest_modulus, 0.5, 1e-6);
  EXPECT_EQ(c.budget.needed, static_cast<long long>(std::max(std::ceil(2 * std::log(1e-9) / std::log(0.5)), 80.0)));
  EXPECT_TRUE(c.budget.within_cap());
  ASSERT_TRUE(c.simulated.has_value());
  for (int steps : c.simulated->steps) EXPECT_LE(steps, c.budget.needed);
  EXPECT_EQ(c.verdict, Verdict::kPass);
  // The rounding term (V10) is the vehicle's: 16 eps sqrt(k) (k dt v + 1) / amplitude.
  const double k = 1000, eps = std::numeric_limits<double>::epsilon();
  EXPECT_NEAR(leak_rounding_tolerance(model, c.point, 1000, kLeakStepAmplitude),
              16 * eps * std::sqrt(k) * (k * model.dt * model.vehicle.v_max / 2 + 1) / kLeakStepAmplitude, 1e-20);
}

TEST(Identifiability, ASimulationThatDisagreesWithJIsInconclusive) {
  // Gains whose heading row reads the attacked x channel: a step on theta1 turns the heading
  // estimate for a while, and dead reckoning carries that into y^ by dt v, so the leak depends on
  // the speed J is linearized at. Evidence from a drive at four times that speed is not evidence
  // about J: the two disagree, and the verdict says so instead of passing.
  const models::Model model = heading_model();
  models::ObserverMatrices om = matrices_of(model, "heading_hand_gains.json");
  om.correction_gain(2, 0) = 0.5;  // phi^ corrected from w1 - w1^ (x is triangular: J stays stable)
  IdentifiabilityCheck c = check_identifiability(model, om.correction_gain, om.attack_gain);
  ASSERT_EQ(c.verdict, Verdict::kPass) << c.reason;
  IdentifiabilityOperatingPoint faster = c.point;
  faster.u(0) *= 4;
  c.simulated = simulated_leak(model, om.correction_gain, om.attack_gain, faster, kLeakStepAmplitude,
                               c.budget.steps(), c.budget.slowest_modulus);
  compare_simulated_leak(model, c);
  decide_identifiability(c);
  EXPECT_GT(c.max_disagreement, c.agreement_tolerance);
  EXPECT_EQ(c.verdict, Verdict::kInconclusive);
  EXPECT_NE(c.reason.find("J does not describe this observer"), std::string::npos) << c.reason;
}

TEST(Identifiability, ARoundingEstimateBeyondItsMaximumIsInconclusive) {
  // The same check as if the drive started 1e9 m down the road: 16 eps sqrt(k) (1e9 + k dt v + 1) / a
  // is far above kMaxLeakRoundingTolerance, so the tolerance is capped and the run confirms nothing.
  const models::Model model = heading_model();
  const models::ObserverMatrices om = matrices_of(model, "heading_hand_gains.json");
  IdentifiabilityCheck c = check_identifiability(model, om.correction_gain, om.attack_gain);
  ASSERT_EQ(c.verdict, Verdict::kPass) << c.reason;
  c.point.x(0) = 1e9;
  compare_simulated_leak(model, c);
  decide_identifiability(c);
  int longest = 0;
  for (int steps : c.simulated->steps) longest = std::max(longest, steps);
  const double k = longest, eps = std::numeric_limits<double>::epsilon();
  EXPECT_GT(16 * eps * std::sqrt(k) * 1e9 / kLeakStepAmplitude, kMaxLeakRoundingTolerance);
  EXPECT_GT(c.rounding_tolerance, kMaxLeakRoundingTolerance);
  EXPECT_EQ(c.agreement_tolerance, kLeakAgreementTolerance + kMaxLeakRoundingTolerance);
  EXPECT_EQ(c.verdict, Verdict::kInconclusive);
  EXPECT_NE(c.reason.find("more than its maximum"), std::string::npos) << c.reason;
}

}  // namespace
}  // namespace spoofguard::verify
