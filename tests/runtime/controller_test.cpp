// Controller (15)-(16): sinc, saturation, guards, and the Lyapunov decrease of Theorem 1 in
// discrete time (up to O(dt^2)).
#include "spoofguard/runtime/controller.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <type_traits>

#include "spoofguard/runtime/car_like.hpp"
#include "spoofguard/runtime/follower.hpp"
#include "spoofguard/runtime/path.hpp"

namespace {

namespace rt = spoofguard::runtime;

template <typename T>
class ControllerTest : public ::testing::Test {
 protected:
  // paper values (38): l = 3, v_max = 2, k_d = k_psi = 2, delta_max = pi/5
  rt::VehicleParameters<T> vehicle{T(3), T(2), T(3.14159265358979323846 / 5)};
  rt::ControllerParameters<T> gains{T(2), T(2)};
};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(ControllerTest, Scalars);

template <typename T>
constexpr T eps() {
  return std::numeric_limits<T>::epsilon();
}

TYPED_TEST(ControllerTest, SincIsOneAtZero) {
  using T = TypeParam;
  EXPECT_EQ(rt::sinc(T(0)), T(1));
  EXPECT_EQ(rt::sinc(-T(0)), T(1));
  EXPECT_EQ(rt::sinc(std::numeric_limits<T>::denorm_min()), T(1));
}

TYPED_TEST(ControllerTest, SincMatchesLongDoubleSinOverX) {
  using T = TypeParam;
  // reference: sin(x)/x in long double (64-bit mantissa), an independent evaluation, both
  // inside the Taylor range (|x| < 0.1) and outside it
  for (long double x : {1e-30L, 1e-9L, 1e-5L, 1e-3L, 0.01L, 0.05L, 0.0999L, 0.1L, 0.1001L, 0.3L,
                        1.0L, 2.0L, 3.0L, 3.14159L, 10.0L, -0.07L, -2.5L}) {
    const T xs = static_cast<T>(x);
    const long double ref = std::sin(static_cast<long double>(xs)) / static_cast<long double>(xs);
    const long double got = rt::sinc(xs);
    EXPECT_NEAR(static_cast<double>(got), static_cast<double>(ref),
                4.0 * static_cast<double>(eps<T>()) * std::fabs(static_cast<double>(ref)) + 1e-300)
        << "x = " << static_cast<double>(xs);
  }
}

TYPED_TEST(ControllerTest, SincIsContinuousAcrossTheTaylorLimit) {
  using T = TypeParam;
  const T limit = T(0.1);
  const T below = std::nextafter(limit, T(0));
  const T above = std::nextafter(limit, T(1));
  // |sinc'(0.1)| ~ 0.033: neighbours differ by far less than one ulp of the value beyond rounding
  EXPECT_NEAR(rt::sinc(below), rt::sinc(limit), 3 * eps<T>());
  EXPECT_NEAR(rt::sinc(above), rt::sinc(limit), 3 * eps<T>());
  EXPECT_EQ(rt::sinc(-below), rt::sinc(below));  // even
}

TYPED_TEST(ControllerTest, MatchesPrintedLawWhenUnsaturated) {
  using T = TypeParam;
  const rt::PathFollowingController<T> ctl(this->vehicle, this->gains);
  ASSERT_TRUE(ctl.parameters_valid());
  for (const auto& dp : {std::pair<double, double>{0.1, 0.05}, {-0.2, 0.1}, {0.05, -0.1}, {0.0, 0.15},
                         {0.1, -0.1}}) {
    const double d = dp.first, psi = dp.second;
    // (15), (16) evaluated as printed: (l / v)(k_psi psi + v d sin(psi)/psi)
    const double v = 2.0 / (1.0 + 2.0 * std::fabs(d) + 2.0 * std::fabs(psi));
    const double s = psi == 0.0 ? 1.0 : std::sin(psi) / psi;
    const double delta = -std::atan((3.0 / v) * (2.0 * psi + v * d * s));
    rt::Command<T> cmd;
    ASSERT_EQ(ctl.compute(T(d), T(psi), cmd), rt::StepStatus::kOk);
    ASSERT_LT(std::fabs(delta), 3.14159265358979323846 / 5) << "test point must be unsaturated";
    const double tol = std::is_same_v<T, float> ? 1e-5 : 1e-13;
    EXPECT_NEAR(cmd.v, v, tol);
    EXPECT_NEAR(cmd.delta, delta, tol);
    EXPECT_FALSE(cmd.saturated);
  }
}

TYPED_TEST(ControllerTest, SteersTowardsThePath) {
  using T = TypeParam;
  const rt::PathFollowingController<T> ctl(this->vehicle, this->gains);
  rt::Command<T> cmd;
  ctl.compute(T(0.1), T(0), cmd);  // left of the path, parallel: turn right
  EXPECT_LT(cmd.delta, T(0));
  ctl.compute(T(-0.1), T(0), cmd);  // right of the path: turn left
  EXPECT_GT(cmd.delta, T(0));
  ctl.compute(T(0), T(0.1), cmd);  // heading left of the path: turn right
  EXPECT_LT(cmd.delta, T(0));
  ctl.compute(T(0), T(0), cmd);
  EXPECT_EQ(cmd.delta, T(0));
  EXPECT_EQ(cmd.v, this->vehicle.v_max);
}

TYPED_TEST(ControllerTest, SaturatesSteering) {
  using T = TypeParam;
  const rt::PathFollowingController<T> ctl(this->vehicle, this->gains);
  const T dmax = this->vehicle.delta_max;
  rt::Command<T> cmd;
  ASSERT_EQ(ctl.compute(T(5), T(0), cmd), rt::StepStatus::kOk);  // atan(15) = 1.50 > pi/5
  EXPECT_EQ(cmd.delta, -dmax);
  EXPECT_TRUE(cmd.saturated);
  ASSERT_EQ(ctl.compute(T(-5), T(0), cmd), rt::StepStatus::kOk);
  EXPECT_EQ(cmd.delta, dmax);
  EXPECT_TRUE(cmd.saturated);
}

TYPED_TEST(ControllerTest, SpeedPositiveAndOutputsFiniteForHugeInputs) {
  using T = TypeParam;
  const rt::PathFollowingController<T> ctl(this->vehicle, this->gains);
  const T big = std::numeric_limits<T>::max();
  for (T d : {big, -big, big / T(3), T(1e30), T(-1e20), std::numeric_limits<T>::denorm_min(), T(0)}) {
    for (T psi : {T(0), T(1e-30), T(3.1415926), T(-3.1415926), big, -big, T(1e10)}) {
      rt::Command<T> cmd;
      EXPECT_EQ(ctl.compute(d, psi, cmd), rt::StepStatus::kOk);
      EXPECT_TRUE(std::isfinite(cmd.v) && std::isfinite(cmd.delta)) << d << " " << psi;
      EXPECT_GT(cmd.v, T(0)) << d << " " << psi;
      EXPECT_GE(cmd.v, ctl.min_speed());
      EXPECT_LE(cmd.v, this->vehicle.v_max);
      EXPECT_LE(std::fabs(cmd.delta), this->vehicle.delta_max);
    }
  }
}

TYPED_TEST(ControllerTest, RandomInputsGiveValidCommands) {
  using T = TypeParam;
  const rt::PathFollowingController<T> ctl(this->vehicle, this->gains);
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> expo(-40.0, 40.0), sgn(-1.0, 1.0);
  for (int i = 0; i < 20000; ++i) {
    const T d = static_cast<T>(sgn(gen) * std::pow(10.0, expo(gen) / 1.2));
    const T psi = static_cast<T>(sgn(gen) * std::pow(10.0, expo(gen) / 10.0));
    rt::Command<T> cmd;
    ASSERT_EQ(ctl.compute(d, psi, cmd), rt::StepStatus::kOk);
    ASSERT_TRUE(std::isfinite(cmd.v) && std::isfinite(cmd.delta));
    ASSERT_GT(cmd.v, T(0));
    ASSERT_LE(std::fabs(cmd.delta), this->vehicle.delta_max);
  }
}

TYPED_TEST(ControllerTest, NonFiniteInputGivesSafeCommand) {
  using T = TypeParam;
  const rt::PathFollowingController<T> ctl(this->vehicle, this->gains);
  const T nan = std::numeric_limits<T>::quiet_NaN();
  const T inf = std::numeric_limits<T>::infinity();
  for (const auto& dp : {std::pair<T, T>{nan, T(0)}, {T(0), nan}, {inf, T(0)}, {T(0), -inf}, {nan, nan}}) {
    rt::Command<T> cmd{T(7), T(7), true};
    EXPECT_EQ(ctl.compute(dp.first, dp.second, cmd), rt::StepStatus::kInputNotFinite);
    EXPECT_GT(cmd.v, T(0));
    EXPECT_LT(cmd.v, T(1e-6));  // creeping: the minimum speed
    EXPECT_EQ(cmd.delta, T(0));
    EXPECT_FALSE(cmd.saturated);
  }
}

TYPED_TEST(ControllerTest, PsiIsWrappedBeforeTheLaw) {
  using T = TypeParam;
  const rt::PathFollowingController<T> ctl(this->vehicle, this->gains);
  rt::Command<T> a, b;
  ctl.compute(T(0.1), T(0.2), a);
  ctl.compute(T(0.1), T(0.2) + T(4 * 3.14159265358979323846), b);
  EXPECT_NEAR(a.v, b.v, 1e-5);
  EXPECT_NEAR(a.delta, b.delta, 1e-5);
}

TYPED_TEST(ControllerTest, InvalidParametersAreReported) {
  using T = TypeParam;
  for (const auto& veh : {rt::VehicleParameters<T>{T(0), T(2), T(0.6)}, rt::VehicleParameters<T>{T(3), T(-1), T(0.6)},
                          rt::VehicleParameters<T>{T(3), T(2), T(2)},
                          rt::VehicleParameters<T>{std::numeric_limits<T>::quiet_NaN(), T(2), T(0.6)}}) {
    const rt::PathFollowingController<T> ctl(veh, this->gains);
    EXPECT_FALSE(ctl.parameters_valid());
    rt::Command<T> cmd;
    EXPECT_EQ(ctl.compute(T(0), T(0), cmd), rt::StepStatus::kInvalidParameters);
    EXPECT_GT(cmd.v, T(0));
    EXPECT_TRUE(std::isfinite(cmd.v));
    EXPECT_EQ(cmd.delta, T(0));
  }
}

// Theorem 1 in discrete time. On a straight path along the x axis, d = y and psi = phi, and the
// plant (4)-(6) gives exactly
//   d_{k+1} - d_k = dt v sin psi,  psi_{k+1} - psi_k = dt (v / l) tan delta.
// Unsaturated, (16) makes (v / l) tan delta = -(k_psi psi + v d sinc psi), so with V = (d^2+psi^2)/2
//   V_{k+1} - V_k = -dt k_psi psi^2 + (dd^2 + dpsi^2) / 2
//                <= -dt k_psi psi^2 + c_k dt^2,   c_k = (v_max^2 psi^2 + (k_psi |psi| + v_max |d|)^2) / 2
// (|sin psi| <= |psi|, |sinc| <= 1, v <= v_max). The continuous-time V' = -k_psi psi^2 of (19) is the
// dt-term; the rest is the O(dt^2) remainder. Checked on every unsaturated step, plus the weaker
// V_{k+1} - V_k <= c dt^2 with one constant c for the whole run.
template <typename T>
void check_lyapunov(T dt, T d0, T psi0, int steps, int& unsaturated_steps) {
  const T l = T(3), vmax = T(2), kd = T(2), kpsi = T(2), dmax = T(3.14159265358979323846 / 5);
  rt::Path<T, 4> path;
  ASSERT_TRUE(path.push_back(T(-50), T(0)));
  ASSERT_TRUE(path.push_back(T(5000), T(0)));
  rt::PathFollower<T, 4> follower(path, {l, vmax, dmax}, {kd, kpsi});
  const rt::CarLikeDynamics<T> car(dt, l);
  typename rt::CarLikeDynamics<T>::State x{T(0), d0, psi0};
  const T pi = T(3.14159265358979323846);
  const T D = T(5);  // |d| stays below D on these runs (asserted below)
  const T c_run = (vmax * vmax * pi * pi + (kpsi * pi + vmax * D) * (kpsi * pi + vmax * D)) / 2;
  const T round = std::is_same_v<T, float> ? T(2e-6) : T(1e-13);
  for (int k = 0; k < steps; ++k) {
    rt::Command<T> cmd;
    rt::PathProjection<T> proj;
    ASSERT_EQ(follower.step(x, cmd, proj), rt::StepStatus::kOk);
    // the projection must agree with the straight-path geometry
    ASSERT_NEAR(proj.d, x[1], 1e-5);
    ASSERT_NEAR(proj.psi, x[2], 1e-5);
    const T d = x[1], psi = x[2];
    const T V0 = (d * d + psi * psi) / 2;
    x = car.step(x, {cmd.v, cmd.delta});
    const T V1 = (x[1] * x[1] + x[2] * x[2]) / 2;
    ASSERT_LE(std::fabs(x[1]), D) << "left the region of c_run";
    ASSERT_LT(std::fabs(x[2]), T(3)) << "psi must not wrap in this check";
    if (cmd.saturated) continue;
    ++unsaturated_steps;
    const T ck = (vmax * vmax * psi * psi + (kpsi * std::fabs(psi) + vmax * std::fabs(d)) * (kpsi * std::fabs(psi) + vmax * std::fabs(d))) / 2;
    EXPECT_LE(V1 - V0, -dt * kpsi * psi * psi + ck * dt * dt + round) << "k = " << k;
    EXPECT_LE(V1 - V0, c_run * dt * dt + round) << "k = " << k;
  }
  // and it converges (LaSalle)
  EXPECT_LT((x[1] * x[1] + x[2] * x[2]) / 2, T(1e-3) * (d0 * d0 + psi0 * psi0) / 2 + T(1e-6));
}

TYPED_TEST(ControllerTest, LyapunovDoesNotIncreaseAlongUnsaturatedSteps) {
  using T = TypeParam;
  int unsaturated = 0;
  for (T dt : {T(0.05), T(0.01)}) {
    const int steps = static_cast<int>(T(60) / dt);
    check_lyapunov<T>(dt, T(1.5), T(0.4), steps, unsaturated);
    check_lyapunov<T>(dt, T(-0.8), T(-1.0), steps, unsaturated);
    check_lyapunov<T>(dt, T(0.1), T(0.05), steps, unsaturated);
  }
  EXPECT_GT(unsaturated, 10000);  // the bound was actually exercised
}

}  // namespace
