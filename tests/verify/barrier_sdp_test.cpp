// Tests for verify/src/barrier_sdp.cpp, the log-det barrier solved by Newton's method, on small SDPs
// whose optimum is known in closed form: every way a solve can end, and the bound it reports.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <string>

#include "../../verify/src/barrier_sdp.hpp"  // private solver, tested directly

namespace spoofguard::verify::detail {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// minimize y1 + 2 y2 over the unit disc, written [1 + y1, y2; y2, 1 - y1] >= 0 (determinant
// 1 - |y|^2), with the diagonal block diag(2 + y1, 2 - y2) >= 0, inactive at the optimum: the
// minimizer is -c / |c|, the optimum -|c| = -sqrt(5).
SdpaProblem disc_problem() {
  SdpaProblem p;
  p.c = VectorXd(2);
  p.c << 1.0, 2.0;
  p.block_sizes = {2, -2};
  MatrixXd F1(2, 2), F2(2, 2);
  F1 << 1, 0, 0, -1;
  F2 << 0, 1, 1, 0;
  p.F = {{-MatrixXd::Identity(2, 2), -2.0 * MatrixXd::Identity(2, 2)},
         {F1, MatrixXd(Eigen::Vector2d(1, 0).asDiagonal())},
         {F2, MatrixXd(Eigen::Vector2d(0, -1).asDiagonal())}};
  return p;
}
const double kDiscOptimum = -std::sqrt(5.0);

bool strictly_inside_disc_problem(const VectorXd& y) { return y.squaredNorm() < 1.0 && 2.0 + y(0) > 0 && 2.0 - y(1) > 0; }

// maximize t subject to A - t I >= 0 (minimize -t): the optimum is -lambda_min(A) = -1 for this A,
// whose eigenvalues are 1, 3, 3.
SdpaProblem eigenvalue_problem() {
  SdpaProblem p;
  p.c = VectorXd::Constant(1, -1.0);
  p.block_sizes = {3};
  MatrixXd A(3, 3);
  A << 2, 1, 0, 1, 2, 0, 0, 0, 3;
  p.F = {{-A}, {-MatrixXd::Identity(3, 3)}};
  return p;
}

TEST(BarrierSdp, EndsWithinItsReportedGapOfTheClosedFormOptimum) {
  struct Case {
    SdpaProblem problem;
    VectorXd start;
    double optimum;
  };
  for (const Case& k : {Case{disc_problem(), VectorXd::Zero(2), kDiscOptimum},
                        Case{eigenvalue_problem(), VectorXd::Zero(1), -1.0}}) {
    const BarrierSolution s = solve_barrier_sdp(k.problem, k.start);
    EXPECT_EQ(s.status, "centred");
    EXPECT_FALSE(s.target_reached || s.target_unreachable);
    const double above = k.problem.c.dot(s.y) - k.optimum;
    EXPECT_GE(above, -1e-12) << "below the optimum: the point is not feasible";
    EXPECT_LE(above, s.gap) << "the reported bound on c^T y - optimum does not hold";
    EXPECT_LE(s.gap, 1e-4 * std::abs(k.optimum) + 1e-12);  // the default stopping rule
    EXPECT_GT(s.gap, 0.0);
  }
}

TEST(BarrierSdp, AReachableTargetEndsAtAStrictlyFeasiblePointThatReachesIt) {
  // 1e-7 above the optimum: an optimization solve's gap rule (1e-4 |c^T y|) would stop long before
  BarrierOptions options;
  for (const double target : {-2.0, kDiscOptimum + 1e-7}) {
    options.objective_target = target;
    const BarrierSolution s = solve_barrier_sdp(disc_problem(), VectorXd::Zero(2), options);
    EXPECT_TRUE(s.target_reached) << target << ": " << s.status;
    EXPECT_FALSE(s.target_unreachable);
    EXPECT_EQ(s.status, "target reached");
    EXPECT_LE(disc_problem().c.dot(s.y), target);
    EXPECT_TRUE(strictly_inside_disc_problem(s.y)) << s.y.transpose();
  }
}

TEST(BarrierSdp, ATargetBelowTheOptimumIsProvedUnreachable) {
  BarrierOptions options;
  for (const double target : {-2.5, kDiscOptimum - 1e-7}) {
    options.objective_target = target;
    const BarrierSolution s = solve_barrier_sdp(disc_problem(), VectorXd::Zero(2), options);
    EXPECT_TRUE(s.target_unreachable) << target << ": " << s.status;
    EXPECT_FALSE(s.target_reached);
    // the proof: a (near-)centred point whose bound puts the optimum above the target
    EXPECT_GT(disc_problem().c.dot(s.y) - s.gap, target);
    EXPECT_TRUE(strictly_inside_disc_problem(s.y));
  }
}

TEST(BarrierSdp, TheIterationLimitEndsTheSolveUndecided) {
  BarrierOptions options;
  options.max_iterations = 1;
  options.objective_target = kDiscOptimum + 1e-7;
  const BarrierSolution s = solve_barrier_sdp(disc_problem(), VectorXd::Zero(2), options);
  EXPECT_EQ(s.status, "iteration limit");
  EXPECT_EQ(s.iterations, 1);
  EXPECT_FALSE(s.target_reached || s.target_unreachable);
  EXPECT_TRUE(strictly_inside_disc_problem(s.y));
}

TEST(BarrierSdp, AStartOutsideTheDomainIsReportedAndDecidesNothing) {
  BarrierOptions options;
  options.objective_target = -2.0;
  const VectorXd outside = Eigen::Vector2d(2.0, 0.0);  // 1 - y1 < 0
  const BarrierSolution s = solve_barrier_sdp(disc_problem(), outside, options);
  EXPECT_EQ(s.status, "start outside the domain");
  EXPECT_EQ(s.iterations, 0);
  EXPECT_FALSE(s.target_reached || s.target_unreachable);
  EXPECT_EQ(s.y, outside);
}

}  // namespace
}  // namespace spoofguard::verify::detail
