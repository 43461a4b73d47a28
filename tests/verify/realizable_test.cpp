// Tests for check `realizable` (verify/src/realizable*.cpp; Theorem R, docs/math.md 10): the neutral
// subspace against its definition, the quotient iterated against the full joint error (with the car's own
// Delta f) and its spectrum against the full joint error's, and the
// verdict against independent routes: the quotient's spectrum computed from J's own eigenvalues, the
// deadbeat gains, the paper's gains, and CSDP on the exported problem.
#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <string>
#include <vector>

#include "csdp_runner.hpp"
#include "deadbeat_gains.hpp"
#include "random_generic_models.hpp"
#include "spoofguard/verify/identifiability.hpp"
#include "spoofguard/verify/realizable.hpp"
#include "spoofguard/verify/verification.hpp"

namespace spoofguard::verify {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using ::testing::HasSubstr;

models::Model paper_model() { return models::load_model(SPOOFGUARD_SOURCE_DIR "/models/car_like_paper.toml"); }
models::Model heading_model() { return models::load_model(SPOOFGUARD_SOURCE_DIR "/models/car_like_heading.toml"); }

models::ObserverMatrices matrices(const models::Model& model, const models::GainsRecord& g) {
  return models::derive_observer_matrices(model, g.K, g.L, g.Q);
}

// The heading design of docs/math.md 10.6: position dead-reckoned (rows x, y of M zero), the heading
// corrected from w_phi, M_w = 0.2 I, Q = 0.1 I; K = I, L = M^T.
models::GainsRecord dead_reckoning_heading_gains(double heading_gain = 0.245) {
  MatrixXd M = MatrixXd::Zero(6, 3);
  M(2, 2) = heading_gain;
  M.bottomRows(3) = 0.2 * MatrixXd::Identity(3, 3);
  models::GainsRecord g;
  g.K = MatrixXd::Identity(6, 6);
  g.L = M.transpose();
  g.Q = 0.1 * MatrixXd::Identity(6, 6);
  return g;
}

// check_realizable certifies 0.99 of the margin it finds (realizable.cpp, kShiftFraction).
constexpr double kShiftFractionForTests = 0.99;

LmiConstants tight_car_like(const models::Model& model) {
  LmiConstants c;
  c.rho = model.dt * model.vehicle.v_max / 2;                          // (D19)
  c.beta = std::pow(model.dt * model.vehicle.v_max, 2);                 // (D20), eta = 0
  return c;
}

// The spectral radius of the quotient by a second route: J's eigenvalues with the `neutral_dimension`
// ones nearest 1 removed (the caller passes a dimension known independently: planted, or analytic).
double radius_without_neutral(const MatrixXd& J, int neutral_dimension) {
  const Eigen::VectorXcd lambda = Eigen::EigenSolver<MatrixXd>(J, false).eigenvalues();
  std::vector<std::complex<double>> values(lambda.data(), lambda.data() + lambda.size());
  std::sort(values.begin(), values.end(), [](auto a, auto b) { return std::abs(a - 1.0) < std::abs(b - 1.0); });
  double radius = 0;
  for (std::size_t i = static_cast<std::size_t>(neutral_dimension); i < values.size(); ++i) {
    radius = std::max(radius, std::abs(values[i]));
  }
  return radius;
}

TEST(RealizableCheck, DeadReckoningHeadingDesignPasses) {
  const models::Model model = heading_model();
  const models::ObserverMatrices om = matrices(model, dead_reckoning_heading_gains());
  const RealizableCheck c = check_realizable(model, om.correction_gain, om.attack_gain, tight_car_like(model));
  EXPECT_EQ(c.verdict, Verdict::kPass) << c.reason;
  EXPECT_EQ(c.neutral_dimension, 2);
  EXPECT_EQ(c.quotient_dimension, 6);
  // docs/math.md 10.6: the double root of l^2 - 1.3 l + 0.3 + 0.5 m at m = 0.245, at every vertex.
  EXPECT_NEAR(c.vertex_spectral_radius, 0.65, 1e-6);
  EXPECT_NEAR(c.quotient_spectral_radius, 0.65, 1e-6);
  EXPECT_LT(c.rate, 1.0);
  EXPECT_GE(c.rate, 0.65 - 1e-6);  // no quadratic certificate beats the spectral radius
  // the leak of check 7 is 0: x^ is dead reckoning on the positions (docs/math.md 9.3)
  const IdentifiabilityCheck leak = check_identifiability(model, om.correction_gain, om.attack_gain);
  for (double l : leak.projector.leak) EXPECT_LT(l, 1e-9);
}

// The rate of a P's own certificate (J_q^T P J_q <= lambda^2 P) checked on that Lyapunov matrix, at
// every vertex of the polygon, with a dense eigensolver: V(eta+) <= rate^2 V(eta) along each vertex;
// and the numbers reported for that P (not the margin's) are its own.
TEST(RealizableCheck, TheCertifiedRateHoldsForItsLyapunovMatrixAtEveryVertex) {
  const models::Model model = heading_model();
  const models::ObserverMatrices om = matrices(model, dead_reckoning_heading_gains());
  const RealizableCheck c = check_realizable(model, om.correction_gain, om.attack_gain, tight_car_like(model));
  ASSERT_EQ(c.verdict, Verdict::kPass) << c.reason;
  ASSERT_LT(c.rate_lambda, 1.0) << "no P certified a rate below (D29) at the margin's P";
  const double margin_rate = std::sqrt(1.0 - c.margin / c.lyapunov_lambda_max);
  EXPECT_LT(c.rate, margin_rate);  // better than (D29) at the margin's P
  const MatrixXd& P = c.rate_lyapunov;
  const Eigen::VectorXd p_eigenvalues = Eigen::SelfAdjointEigenSolver<MatrixXd>(P).eigenvalues();
  EXPECT_NEAR(c.rate_lyapunov_lambda_min, p_eigenvalues(0), 1e-9 * p_eigenvalues.maxCoeff());
  EXPECT_GE(c.rate_lyapunov_lambda_max, p_eigenvalues.maxCoeff());
  EXPECT_LE(c.rate_lyapunov_lambda_max, p_eigenvalues.maxCoeff() * (1.0 + 1e-12));
  EXPECT_GT(c.rate_certificate_tau, 0.0);
  EXPECT_EQ(c.lyapunov_certificate.definiteness, Definiteness::kCertified);  // P > 0, the margin's
  const MatrixXd L = P.llt().matrixL();
  for (const MatrixXd& Jq : quotient_vertex_matrices(model, om.correction_gain, om.attack_gain)) {
    // the largest generalized eigenvalue of (J^T P J, P): that of L^-1 J^T P J L^-T
    const MatrixXd S = L.triangularView<Eigen::Lower>().solve(
        L.triangularView<Eigen::Lower>().solve(Jq.transpose() * P * Jq).transpose());
    const double worst = Eigen::SelfAdjointEigenSolver<MatrixXd>(0.5 * (S + S.transpose())).eigenvalues().maxCoeff();
    EXPECT_LE(std::sqrt(worst), c.rate);
  }
}

// The largest spectral radius of the joint error (D22) at the polygon's corners without the
// eigenvalues of N (dimension 2 on the heading model, math.md 10.6): no quadratic certificate beats
// it, computed without the quotient's basis.
double vertex_radius_without_neutral(const models::Model& model, const models::ObserverMatrices& om) {
  double radius = 0;
  for (const MatrixXd& D : heading_linearization_vertices(model, kHeadingPolygonVertices)) {
    radius = std::max(radius, radius_without_neutral(joint_error_matrix(model, om.correction_gain, om.attack_gain, D), 2));
  }
  return radius;
}

// The smallest lambda at which CSDP finds the SDP of Theorem R with the vertices divided by lambda
// (the exported problem at that lambda) feasible with a margin of at least `margin`, by a bisection
// in the test from `lo` down to `resolution`: the independent route to the best rate of a quadratic
// certificate. NaN when CSDP does not solve a step (exit status other than 0).
double csdp_best_rate(const RealizableProblem& problem, double lo, double margin, double resolution) {
  double hi = 1.0;
  RealizableProblem scaled = problem;
  while (hi - lo > resolution) {
    const double lambda = 0.5 * (lo + hi);
    for (std::size_t i = 0; i < problem.vertices.size(); ++i) scaled.vertices[i] = problem.vertices[i] / lambda;
    const test_support::CsdpResult csdp = test_support::run_csdp_on_text(sdpa_text(scaled.sdp(), "rate"));
    if (csdp.status != 0 || csdp.y.size() == 0) {
      ADD_FAILURE() << "CSDP at lambda " << lambda << " exited " << csdp.status << ":\n" << csdp.output;
      return std::nan("");
    }
    (csdp.margin() >= margin ? hi : lo) = lambda;
  }
  return hi;
}

// docs/verify.md "Rate": when every bisection step decided (rate_accuracy_reached), the rate is
// within 1e-3 of every lambda at which the SDP has a margin above 1e-9 (the normalization
// 0 <= P <= I); CSDP's bisection asks for 1e-8, which its own accuracy decides. The design of
// math.md 10.6 (a double root 0.65: the best P is ill-conditioned) and one random dead-reckoned
// heading design whose quotient radius is below 1 (two designs: under the asan preset each check
// takes about 10 s).
TEST(RealizableCheck, TheRateIsWithinItsAccuracyOfTheBestRateCsdpFinds) {
  const models::Model model = heading_model();
  std::vector<models::GainsRecord> designs{dead_reckoning_heading_gains()};
  test_support::Random random(29);
  while (designs.size() < 2) {
    models::GainsRecord g = dead_reckoning_heading_gains(random.uniform(0.1, 0.4));
    g.L.rightCols(3) = random.uniform(0.1, 0.5) * MatrixXd::Identity(3, 3) + 0.05 * random.normal(3, 3);
    g.Q = random.uniform(0.05, 0.5) * MatrixXd::Identity(6, 6);
    const models::ObserverMatrices om = matrices(model, g);
    const MatrixXd J = joint_error_matrix(model, om.correction_gain, om.attack_gain, MatrixXd::Zero(3, 3));
    if (radius_without_neutral(J, 2) < 0.9) designs.push_back(g);
  }
  for (std::size_t k = 0; k < designs.size(); ++k) {
    const models::ObserverMatrices om = matrices(model, designs[k]);
    const RealizableCheck c = check_realizable(model, om.correction_gain, om.attack_gain, tight_car_like(model));
    ASSERT_EQ(c.verdict, Verdict::kPass) << k << ": " << c.reason;
    ASSERT_TRUE(c.rate_accuracy_reached) << k << ": " << c.reason;  // else the accuracy is not claimed
    const double radius = vertex_radius_without_neutral(model, om);
    const RealizableProblem problem = realizable_problem(model, om.correction_gain, om.attack_gain, tight_car_like(model));
    const double best = csdp_best_rate(problem, radius - 1e-6, 1e-8, 1e-5);
    EXPECT_LE(c.rate, best + 1e-3) << k;
    EXPECT_GE(c.rate, radius - 1e-9) << k;  // no quadratic certificate beats it
  }
}

TEST(RealizableCheck, WithoutTheHeadingCorrectionTheDesignIsRefused) {
  const models::Model model = heading_model();
  const models::ObserverMatrices om = matrices(model, dead_reckoning_heading_gains(0.0));
  const RealizableCheck c = check_realizable(model, om.correction_gain, om.attack_gain, tight_car_like(model));
  EXPECT_EQ(c.verdict, Verdict::kFail);
  EXPECT_THAT(c.reason, HasSubstr("phi~"));
}

TEST(RealizableCheck, PaperGainsOnThePaperModelAreRefusedWithTheReason) {
  const models::Model model = paper_model();
  const models::ObserverMatrices om =
      matrices(model, models::load_gains_record(SPOOFGUARD_SOURCE_DIR "/models/gains/paper_gains.json", model));
  const RealizableCheck c = check_realizable(model, om.correction_gain, om.attack_gain, tight_car_like(model));
  EXPECT_EQ(c.verdict, Verdict::kFail);
  EXPECT_EQ(c.neutral_dimension, 2);  // the heading is not in N: f depends on it
  ASSERT_FALSE(c.witnesses.empty());
  EXPECT_NEAR(std::abs(c.witnesses.front().eigenvalue - 1.0), 0.0, 1e-9);
  EXPECT_THAT(c.reason, HasSubstr("eigenvalue 1"));
  EXPECT_THAT(c.reason, HasSubstr("phi~"));
  EXPECT_THAT(c.reason, HasSubstr("not observable"));
}

TEST(RealizableCheck, DeadbeatGainsAreRefused) {
  const models::Model model = heading_model();
  const models::ObserverMatrices om = matrices(model, test_support::deadbeat_gains());
  const RealizableCheck c = check_realizable(model, om.correction_gain, om.attack_gain, tight_car_like(model));
  EXPECT_EQ(c.verdict, Verdict::kFail);
  EXPECT_NEAR(c.quotient_spectral_radius, std::sqrt(10.0 / 7.0), 1e-6);  // |l|^2 = 10/7
}

TEST(RealizableCheck, AgreesWithTheQuotientSpectralRadiusOnRandomLinearModels) {
  int below = 0, above = 0, with_neutral = 0;
  test_support::GeneratorOptions options;
  options.n_max = 5;
  options.neutral_every = 2;
  options.zero_constants = true;
  for (int index = 0; index < 36; ++index) {
    const test_support::GenericInstance instance = test_support::random_generic_model(20261217, index, options);
    const models::Model model = models::parse_model(instance.toml, instance.label);
    test_support::Random random(1000 + static_cast<std::uint64_t>(index));
    // Small corrections around dead reckoning: the quotient's radius stays near that of A's
    // non-neutral part, so all three radius classes occur.
    models::GainsRecord g;
    g.K = MatrixXd::Identity(model.p(), model.p());
    g.L = (0.05 * random.normal(model.p(), model.m())).transpose();
    g.Q = random.uniform(0.05, 1.0) * MatrixXd::Identity(model.p(), model.p());
    const models::ObserverMatrices om = matrices(model, g);
    const RealizableCheck c = check_realizable(model, om.correction_gain, om.attack_gain, LmiConstants{});
    const MatrixXd J = joint_error_matrix(model, om.correction_gain, om.attack_gain, MatrixXd::Zero(model.n(), model.n()));
    // The generator's planted dimension, not the code's: a wrong N must not hide an eigenvalue.
    const int planted = instance.neutral ? 1 : 0;
    const double radius = radius_without_neutral(J, planted);
    with_neutral += planted;
    EXPECT_EQ(c.neutral_dimension, planted) << instance.label;
    const NeutralSubspace N = neutral_subspace(model);
    EXPECT_LE((J * N.basis - N.basis).norm(), 1e-13 * (1.0 + J.norm())) << instance.label;
    EXPECT_EQ(c.route, RealizableRoute::kLinear);
    if (radius < 0.97) {
      ++below;
      EXPECT_EQ(c.verdict, Verdict::kPass) << instance.label << " radius " << radius << ": " << c.reason;
    } else if (radius > 1.03) {
      ++above;
      EXPECT_EQ(c.verdict, Verdict::kFail) << instance.label << " radius " << radius << ": " << c.reason;
    }
    if (c.verdict == Verdict::kPass) {
      // never pass a diverging observer: J's spectrum without exactly the planted eigenvalue 1
      EXPECT_LT(radius, 1.0) << instance.label;
    }
  }
  EXPECT_GE(below, 5);
  EXPECT_GE(above, 5);
  EXPECT_GE(with_neutral, 3);
}

// n = m = q = 1, C = Phi = 1e6: unscaled, the equations of N have singular values ~1e6 and a - 1,
// and a relative rank test counts (x~, theta~) = (1, -1) as neutral although the state x~ = a x~
// (M_x = 0) diverges. (A - I) x~ = 0 forces x~ = 0 and then Phi theta~ = 0 forces theta~ = 0: N = {0}.
models::Model large_sensor_model(const std::string& a) {
  const std::string toml = "[model]\nname = \"large_sensor\"\nkind = \"generic\"\ndt = 0.05\n"
                           "[linear]\nA = [[" + a + "]]\n"
                           "[sensors]\nC = [[1e6]]\nPhi = [[1e6]]\nA_f = [[2e-5]]\n"
                           "[assumption3]\nrho = 0\nbeta = 0\neta = 0\n"
                           "[lmi]\nepsilon1 = \"search\"\nepsilon2 = \"search\"\nnu = \"search\"\n";
  return models::parse_model(toml, "large_sensor");
}

TEST(RealizableCheck, LargeSensorEntriesDoNotHideADivergingState) {
  for (const std::string a : {"1.00001", "1.0000000005"}) {
    const models::Model model = large_sensor_model(a);
    models::GainsRecord g;
    g.K = MatrixXd::Identity(2, 2);
    g.L = MatrixXd(1, 2);
    g.L << 0.0, 0.2;
    g.Q = MatrixXd::Identity(2, 2);
    const models::ObserverMatrices om = matrices(model, g);
    const RealizableCheck c = check_realizable(model, om.correction_gain, om.attack_gain, LmiConstants{});
    EXPECT_NE(c.verdict, Verdict::kPass) << a << ": " << c.reason;
    EXPECT_EQ(c.neutral_dimension, 0) << a;
    // x~_{k+1} = a x~_k exactly (the state rows of (D24) with M_x = 0): the radius is at least a.
    EXPECT_GE(c.quotient_spectral_radius, std::stod(a) - 1e-12) << a;
  }
}

TEST(NeutralSubspace, ANearlySingularEquationIsInconclusiveNotNeutral) {
  // A - I = 1e-9 relative to the unit blocks (scaled, it is 1) cannot be the gray zone; a 2-state A
  // whose A - I has singular values 1 and 1e-9 is: the scaled block keeps 1e-9 relative.
  const std::string toml = "[model]\nname = \"gray\"\nkind = \"generic\"\ndt = 0.05\n"
                           "[linear]\nA = [[2.0, 0.0], [0.0, 1.000000001]]\n"
                           "[sensors]\nC = [[1.0, 0.0]]\nPhi = [[1.0]]\nA_f = [[10.0]]\n"
                           "[assumption3]\nrho = 0\nbeta = 0\neta = 0\n"
                           "[lmi]\nepsilon1 = \"search\"\nepsilon2 = \"search\"\nnu = \"search\"\n";
  const models::Model model = models::parse_model(toml, "gray");
  const NeutralSubspace N = neutral_subspace(model);
  EXPECT_FALSE(N.trouble.empty());
  const models::ObserverMatrices om = models::derive_observer_matrices(
      model, MatrixXd::Identity(3, 3), 0.1 * MatrixXd::Ones(1, 3), MatrixXd::Identity(3, 3));
  const RealizableCheck c = check_realizable(model, om.correction_gain, om.attack_gain, LmiConstants{});
  EXPECT_EQ(c.verdict, Verdict::kInconclusive);
  EXPECT_THAT(c.reason, HasSubstr("not decided"));
}

// (D26) iterated: the full joint error (D24) with the car's own Delta f = dt v (cos phi - cos phi^,
// sin phi - sin phi^, 0) (docs/math.md (D16)), from xi_0 = N_b n_0 + U eta_0 with a large n_0, and the
// quotient iterated alone on eta: U^T xi_k must equal eta_k (nothing in eta depends on n), and the
// heading error is read from eta (N has no heading component).
TEST(NeutralSubspace, TheQuotientIteratedEqualsTheProjectedJointError) {
  const models::Model model = heading_model();
  const models::ObserverMatrices om = matrices(model, dead_reckoning_heading_gains());
  const NeutralSubspace N = neutral_subspace(model);
  const MatrixXd& U = N.complement;
  const MatrixXd J = joint_error_matrix(model, om.correction_gain, om.attack_gain, MatrixXd::Zero(3, 3));
  const MatrixXd Jq = U.transpose() * J * U;
  test_support::Random random(3);
  VectorXd eta = 0.1 * random.normal(U.cols(), 1);
  VectorXd xi = N.basis * (1e3 * random.normal(N.dimension(), 1)) + U * eta;
  const double v = model.vehicle.v_max;
  for (int k = 0; k < 200; ++k) {
    const double phi = 0.02 * k;  // the true heading of a turning drive
    auto delta_f = [&](double heading_error) {
      VectorXd d = VectorXd::Zero(model.n() + model.m() + model.q());
      d(0) = model.dt * v * (std::cos(phi) - std::cos(phi - heading_error));
      d(1) = model.dt * v * (std::sin(phi) - std::sin(phi - heading_error));
      return d;
    };
    xi = J * xi + delta_f(xi(2));
    eta = Jq * eta + U.transpose() * delta_f((U * eta)(2));
    ASSERT_LT((U.transpose() * xi - eta).norm(), 1e-9 * (1.0 + eta.norm())) << "step " << k;
  }
  EXPECT_LT(eta.norm(), 1e-6);  // and it converges (rate 0.65 and the heading error's decay)
}

TEST(NeutralSubspace, IsAFixedSetOfTheJointErrorForEveryGain) {
  for (const models::Model& model : {heading_model(), paper_model()}) {
    const NeutralSubspace N = neutral_subspace(model);
    EXPECT_EQ(N.dimension(), 2) << model.name;
    test_support::Random random(7);
    for (int trial = 0; trial < 20; ++trial) {
      const MatrixXd M = random.normal(model.p(), model.m());
      const MatrixXd Gamma = random.normal(model.q(), model.p());
      MatrixXd D = MatrixXd::Zero(model.n(), model.n());
      D(0, 2) = random.uniform(-0.1, 0.1), D(1, 2) = random.uniform(-0.1, 0.1);
      const MatrixXd J = joint_error_matrix(model, M, Gamma, D);
      EXPECT_LT((J * N.basis - N.basis).norm(), 1e-12) << model.name;
    }
    // Its vectors: no filter error, and no residual C x~ + Phi theta~ (D25).
    const int n = model.n(), m = model.m(), q = model.q();
    EXPECT_LT(N.basis.middleRows(n, m).norm(), 1e-12);
    EXPECT_LT((model.C * N.basis.topRows(n) + model.Phi * N.basis.bottomRows(q)).norm(), 1e-12);
    EXPECT_LT(N.basis.row(2).norm(), 1e-12) << "the heading is never in N: f depends on it";
  }
}

TEST(RealizableCheck, RandomHeadingGainsWithAQuotientRadiusAboveOneAreRefused) {
  const models::Model model = heading_model();
  test_support::Random random(11);
  int refused = 0;
  for (int trial = 0; trial < 40; ++trial) {
    models::GainsRecord g;
    g.K = MatrixXd::Identity(6, 6);
    g.L = random.uniform(0.1, 1.5) * random.normal(3, 6);
    g.Q = random.uniform(0.05, 1.0) * MatrixXd::Identity(6, 6);
    const models::ObserverMatrices om = matrices(model, g);
    const RealizableCheck c = check_realizable(model, om.correction_gain, om.attack_gain, tight_car_like(model));
    // Second route: J at D = 0 (a linearization the vehicle reaches as v -> 0) without N's eigenvalues.
    const MatrixXd J = joint_error_matrix(model, om.correction_gain, om.attack_gain, MatrixXd::Zero(3, 3));
    if (radius_without_neutral(J, 2) > 1.0) {
      ++refused;
      EXPECT_EQ(c.verdict, Verdict::kFail) << trial << ": " << c.reason;
    }
  }
  EXPECT_GE(refused, 10);
}

TEST(RealizableCheck, CsdpAgreesWithTheVerdictOnRandomLinearModels) {
  test_support::GeneratorOptions options;
  options.n_max = 4;
  options.neutral_every = 2;
  options.zero_constants = true;
  int agreed = 0;
  for (int index = 0; index < 12; ++index) {
    const test_support::GenericInstance instance = test_support::random_generic_model(4242, index, options);
    const models::Model model = models::parse_model(instance.toml, instance.label);
    test_support::Random random(500 + static_cast<std::uint64_t>(index));
    models::GainsRecord g;
    g.K = MatrixXd::Identity(model.p(), model.p());
    g.L = (0.05 * random.normal(model.p(), model.m())).transpose();
    g.Q = 0.3 * MatrixXd::Identity(model.p(), model.p());
    const models::ObserverMatrices om = matrices(model, g);
    const RealizableCheck c = check_realizable(model, om.correction_gain, om.attack_gain, LmiConstants{});
    if (c.verdict == Verdict::kInconclusive) continue;
    const RealizableProblem problem = realizable_problem(model, om.correction_gain, om.attack_gain, LmiConstants{});
    const test_support::CsdpResult csdp = test_support::run_csdp_on_text(sdpa_text(problem.sdp(), instance.label));
    ASSERT_GT(csdp.y.size(), 0) << csdp.output;
    if (c.verdict == Verdict::kPass) {
      EXPECT_GT(csdp.margin(), 0.0) << instance.label;
      EXPECT_NEAR(csdp.margin(), c.margin / kShiftFractionForTests, 0.05 * csdp.margin() + 1e-6) << instance.label;
    } else {
      EXPECT_LT(csdp.margin(), 1e-6) << instance.label;
    }
    ++agreed;
  }
  EXPECT_GE(agreed, 10);
}

TEST(RealizableCheck, TheSProcedureRouteNeverPassesADivergingLinearPartAndAgreesWithCsdp) {
  // Generic models with declared rho, beta, eta > 0 (f unknown): N = {0} and (D27) with the constants.
  test_support::GeneratorOptions options;
  options.n_max = 4;
  int passed = 0, checked = 0;
  for (int index = 0; index < 12; ++index) {
    const test_support::GenericInstance instance = test_support::random_generic_model(777, index, options);
    const models::Model model = models::parse_model(instance.toml, instance.label);
    if (*model.assumption3.beta == 0.0) continue;
    test_support::Random random(900 + static_cast<std::uint64_t>(index));
    models::GainsRecord g;
    g.K = MatrixXd::Identity(model.p(), model.p());
    g.L = (0.05 * random.normal(model.p(), model.m())).transpose();
    g.Q = 0.3 * MatrixXd::Identity(model.p(), model.p());
    const models::ObserverMatrices om = matrices(model, g);
    LmiConstants constants;
    constants.rho = *model.assumption3.rho, constants.beta = *model.assumption3.beta, constants.eta = *model.assumption3.eta;
    const RealizableCheck c = check_realizable(model, om.correction_gain, om.attack_gain, constants);
    EXPECT_EQ(c.route, RealizableRoute::kSProcedure);
    EXPECT_EQ(c.neutral_dimension, 0) << instance.label;
    const MatrixXd J = joint_error_matrix(model, om.correction_gain, om.attack_gain, MatrixXd::Zero(model.n(), model.n()));
    const double radius = radius_without_neutral(J, 0);
    ++checked;
    if (c.verdict == Verdict::kPass) {
      ++passed;
      EXPECT_LT(radius, 1.0) << instance.label;
    }
    if (radius > 1.0) {
      EXPECT_EQ(c.verdict, Verdict::kFail) << instance.label;
    }
    if (c.verdict == Verdict::kInconclusive) continue;
    const RealizableProblem problem = realizable_problem(model, om.correction_gain, om.attack_gain, constants);
    const test_support::CsdpResult csdp = test_support::run_csdp_on_text(sdpa_text(problem.sdp(), instance.label));
    ASSERT_GT(csdp.y.size(), 0) << csdp.output;
    if (c.verdict == Verdict::kPass) {
      EXPECT_GT(csdp.margin(), 0.0) << instance.label;
    } else {
      EXPECT_LT(csdp.margin(), 1e-6) << instance.label;
    }
  }
  EXPECT_GE(checked, 8);
  EXPECT_GE(passed, 2);
}

// The S-procedure route must fail: rho, beta > 0 declared (f unknown, N = {0}) and M_x = 0 (L's state
// columns zero), so the state rows of (D24) are x~' = A x~ + Delta f and J has A's eigenvalue 1.2
// (block triangular); no P exists for Delta f = 0, an admissible nonlinearity. CSDP agrees (t <= 0).
TEST(RealizableCheck, TheSProcedureRouteRefusesAnUnstableUncorrectedState) {
  const std::string toml = "[model]\nname = \"sproc_unstable\"\nkind = \"generic\"\ndt = 0.05\n"
                           "[linear]\nA = [[1.2, 0.0], [0.1, 0.5]]\n"
                           "[sensors]\nC = [[1.0, 0.0], [0.0, 1.0]]\nPhi = [[1.0], [0.0]]\nA_f = [[10.0, 0.0], [0.0, 10.0]]\n"
                           "[assumption3]\nrho = 0.02\nbeta = 0.001\neta = 0\n"
                           "[lmi]\nepsilon1 = \"search\"\nepsilon2 = \"search\"\nnu = \"search\"\n";
  const models::Model model = models::parse_model(toml, "sproc_unstable");
  MatrixXd L = MatrixXd::Zero(2, 4);
  L.rightCols(2) = 0.2 * MatrixXd::Identity(2, 2);
  const models::ObserverMatrices om =
      models::derive_observer_matrices(model, MatrixXd::Identity(4, 4), L, 0.3 * MatrixXd::Identity(4, 4));
  LmiConstants constants;
  constants.rho = 0.02, constants.beta = 0.001, constants.eta = 0.0;
  const RealizableCheck c = check_realizable(model, om.correction_gain, om.attack_gain, constants);
  EXPECT_EQ(c.route, RealizableRoute::kSProcedure);
  EXPECT_EQ(c.neutral_dimension, 0);
  EXPECT_EQ(c.verdict, Verdict::kFail) << c.reason;
  EXPECT_GE(c.quotient_spectral_radius, 1.2 - 1e-9);
  const RealizableProblem problem = realizable_problem(model, om.correction_gain, om.attack_gain, constants);
  const test_support::CsdpResult csdp = test_support::run_csdp_on_text(sdpa_text(problem.sdp(), "sproc_unstable"));
  ASSERT_GT(csdp.y.size(), 0) << csdp.output;
  // the optimum is <= 0 (v^T (J^T P J - P) v = 0.44 v^T P v >= 0 along A's eigenvector, Delta f = 0);
  // CSDP stops within ~1e-6 of it with multipliers up to 1e3 in the program
  EXPECT_LT(csdp.margin(), 1e-5);
}

TEST(RealizableCheck, CsdpOnTheExportedProblemAgreesWithTheVerdict) {
  const models::Model model = heading_model();
  for (const double heading_gain : {0.245, 0.0}) {
    const models::ObserverMatrices om = matrices(model, dead_reckoning_heading_gains(heading_gain));
    const RealizableProblem problem = realizable_problem(model, om.correction_gain, om.attack_gain, tight_car_like(model));
    const test_support::CsdpResult csdp = test_support::run_csdp_on_text(sdpa_text(problem.sdp(), "test"));
    const RealizableCheck c = check_realizable(model, om.correction_gain, om.attack_gain, tight_car_like(model));
    ASSERT_FALSE(csdp.y.size() == 0) << csdp.output;
    if (c.verdict == Verdict::kPass) {
      EXPECT_GT(csdp.margin(), 1e-3) << heading_gain;
    } else {
      EXPECT_LT(csdp.margin(), 1e-7) << heading_gain;
    }
  }
}

}  // namespace
}  // namespace spoofguard::verify
