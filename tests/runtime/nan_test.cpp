// NaN / Inf handling: statuses, the prediction kept on a bad measurement, state never non-finite,
// outputs always finite.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <random>

#include "paper_gains_by_hand.hpp"
#include "spoofguard/runtime/runtime.hpp"

namespace {

namespace rt = spoofguard::runtime;

using spoofguard::test_support::paper_gains_by_hand;

template <typename T>
class NanTest : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(NanTest, Scalars);

template <typename T, std::size_t K>
bool finite(const std::array<T, K>& a) {
  for (T v : a)
    if (!std::isfinite(v)) return false;
  return true;
}

template <typename T>
void warm_up(rt::Observer<T, 3, 2, 2>& obs) {
  ASSERT_EQ(obs.initialize({T(1), T(2)}, {T(0), T(0), T(0.3)}), rt::StepStatus::kOk);
  for (int k = 0; k < 5; ++k) {
    // measurement offset by an attack of (0.4, -0.2): theta^ and w - w^ become non-zero
    ASSERT_EQ(obs.step({T(1.4) + T(0.1) * T(k), T(1.8)}, {T(1), T(0.1)}), rt::StepStatus::kOk);
  }
}

TYPED_TEST(NanTest, BadMeasurementKeepsPrediction) {
  using T = TypeParam;
  const T nan = std::numeric_limits<T>::quiet_NaN();
  const T inf = std::numeric_limits<T>::infinity();
  // every channel missing (one channel missing is kMeasurementPartial: observer_test.cpp)
  for (const std::array<T, 2>& bad : {std::array<T, 2>{nan, inf}, {inf, -inf}, {-inf, nan}, {nan, nan}}) {
    const auto g = paper_gains_by_hand<T>();
    rt::Observer<T, 3, 2, 2> obs(g);
    warm_up(obs);
    const auto x = obs.state_estimate();
    const auto w = obs.filter_state();
    const auto wh = obs.filter_estimate();
    const auto th = obs.attack_estimate();
    ASSERT_NE(w[0] - wh[0], T(0));  // so a correction would have shown
    const T v = T(1.5), delta = T(0.2);
    ASSERT_EQ(obs.step(bad, {v, delta}), rt::StepStatus::kMeasurementNotFinite);
    // prediction: x^ + dt [v cos, v sin, v/l tan], no correction (x-block of the gain is 0 anyway)
    const T dt = T(0.05);
    EXPECT_NEAR(obs.state_estimate()[0], x[0] + dt * v * std::cos(x[2]), 1e-6);
    EXPECT_NEAR(obs.state_estimate()[1], x[1] + dt * v * std::sin(x[2]), 1e-6);
    EXPECT_NEAR(obs.state_estimate()[2], x[2] + dt * v / T(3) * std::tan(delta), 1e-6);
    // w^ advances by (9) with the prediction and WITHOUT the 0.1 (w - w^) correction
    for (int i = 0; i < 2; ++i) {
      const T yhat = x[static_cast<std::size_t>(i)] + th[static_cast<std::size_t>(i)];
      EXPECT_NEAR(obs.filter_estimate()[static_cast<std::size_t>(i)], wh[static_cast<std::size_t>(i)] + T(0.5) * (yhat - wh[static_cast<std::size_t>(i)]), 1e-6);
      // on-board w advances with the predicted measurement in place of y
      EXPECT_NEAR(obs.filter_state()[static_cast<std::size_t>(i)], w[static_cast<std::size_t>(i)] + T(0.5) * (yhat - w[static_cast<std::size_t>(i)]), 1e-6);
    }
    EXPECT_EQ(obs.attack_estimate(), th);  // theta^ unchanged
    EXPECT_TRUE(finite(obs.state_estimate()) && finite(obs.filter_state()) && finite(obs.filter_estimate()) &&
                finite(obs.attack_estimate()));
  }
}

TYPED_TEST(NanTest, BadInputLeavesStateUnchanged) {
  using T = TypeParam;
  const T nan = std::numeric_limits<T>::quiet_NaN();
  const auto g = paper_gains_by_hand<T>();
  rt::Observer<T, 3, 2, 2> obs(g);
  warm_up(obs);
  const auto x = obs.state_estimate();
  const auto w = obs.filter_state();
  const auto wh = obs.filter_estimate();
  const auto th = obs.attack_estimate();
  EXPECT_EQ(obs.step({T(1), T(2)}, {nan, T(0)}), rt::StepStatus::kInputNotFinite);
  EXPECT_EQ(obs.step({T(1), T(2)}, {T(1), std::numeric_limits<T>::infinity()}), rt::StepStatus::kInputNotFinite);
  EXPECT_EQ(obs.step({nan, T(2)}, {T(1), nan}), rt::StepStatus::kInputNotFinite);
  EXPECT_EQ(obs.state_estimate(), x);
  EXPECT_EQ(obs.filter_state(), w);
  EXPECT_EQ(obs.filter_estimate(), wh);
  EXPECT_EQ(obs.attack_estimate(), th);
}

TYPED_TEST(NanTest, OverflowIsNumericalFailureAndStateUnchanged) {
  using T = TypeParam;
  const auto g = paper_gains_by_hand<T>();
  rt::Observer<T, 3, 2, 2> obs(g);
  warm_up(obs);
  const auto x = obs.state_estimate();
  const auto th = obs.attack_estimate();
  const T big = std::numeric_limits<T>::max();
  // finite, but theta^ + (1/0.35) 0.5 (y - y^) overflows
  EXPECT_EQ(obs.step({big, T(0)}, {T(1), T(0)}), rt::StepStatus::kNumericalFailure);
  EXPECT_EQ(obs.state_estimate(), x);
  EXPECT_EQ(obs.attack_estimate(), th);
  EXPECT_EQ(obs.step({-big, big}, {T(1), T(0)}), rt::StepStatus::kNumericalFailure);
  EXPECT_EQ(obs.state_estimate(), x);
  EXPECT_EQ(obs.attack_estimate(), th);
  EXPECT_EQ(obs.step({T(1), T(2)}, {T(1), T(0)}), rt::StepStatus::kOk);  // and it goes on
}

TYPED_TEST(NanTest, RandomGarbageNeverReachesStateOrOutputs) {
  using T = TypeParam;
  const T nan = std::numeric_limits<T>::quiet_NaN();
  const T inf = std::numeric_limits<T>::infinity();
  const auto g = paper_gains_by_hand<T>();
  rt::Observer<T, 3, 2, 2> obs(g);
  rt::Path<T, 8> path;
  path.push_back(T(-10), T(0));
  path.push_back(T(1e4), T(0));
  rt::PathFollower<T, 8> follower(path, g.vehicle, g.controller);
  rt::AttackAlarm<T> alarm(g.alarm);
  const rt::CarLikeDynamics<T> car(g.dt, g.vehicle.wheelbase);
  std::array<T, 3> x{T(0), T(0.5), T(0)};
  ASSERT_EQ(obs.initialize({x[0], x[1]}, x), rt::StepStatus::kOk);
  std::mt19937 gen(17);
  std::uniform_int_distribution<int> pick(0, 9);
  std::normal_distribution<double> noise(0.0, 0.05);
  auto corrupt = [&](T v) {
    switch (pick(gen)) {
      case 0: return nan;
      case 1: return inf;
      case 2: return -inf;
      default: return v;
    }
  };
  int bad_y = 0, bad_u = 0;
  for (int k = 0; k < 5000; ++k) {
    rt::Command<T> cmd;
    std::array<T, 3> pose = obs.state_estimate();
    if (pick(gen) == 0) pose[1] = nan;
    const rt::StepStatus fs = follower.step(pose, cmd);
    ASSERT_TRUE(fs == rt::StepStatus::kOk || fs == rt::StepStatus::kInputNotFinite);
    ASSERT_TRUE(std::isfinite(cmd.v) && std::isfinite(cmd.delta));
    ASSERT_GT(cmd.v, T(0));
    ASSERT_LE(std::fabs(cmd.delta), g.vehicle.delta_max);
    std::array<T, 2> y{corrupt(x[0] + T(noise(gen))), corrupt(x[1] + T(noise(gen)))};
    std::array<T, 2> u{corrupt(cmd.v), corrupt(cmd.delta)};
    const rt::StepStatus os = obs.step(y, u);
    if (os == rt::StepStatus::kMeasurementNotFinite || os == rt::StepStatus::kMeasurementPartial) ++bad_y;
    if (os == rt::StepStatus::kInputNotFinite) ++bad_u;
    ASSERT_NE(os, rt::StepStatus::kNumericalFailure);
    ASSERT_TRUE(finite(obs.state_estimate()) && finite(obs.filter_state()) && finite(obs.filter_estimate()) &&
                finite(obs.attack_estimate()))
        << k;
    alarm.update(obs.attack_estimate());
    x = car.step(x, {cmd.v, cmd.delta});
  }
  EXPECT_GT(bad_y, 500);
  EXPECT_GT(bad_u, 500);
}

TYPED_TEST(NanTest, FollowerGivesSafeCommandOnNonFinitePose) {
  using T = TypeParam;
  rt::Path<T, 4> path;
  path.push_back(T(0), T(0));
  path.push_back(T(10), T(0));
  rt::PathFollower<T, 4> follower(path, {T(3), T(2), T(0.6)}, {T(2), T(2)});
  rt::Command<T> cmd;
  EXPECT_EQ(follower.step({T(1), std::numeric_limits<T>::quiet_NaN(), T(0)}, cmd), rt::StepStatus::kInputNotFinite);
  EXPECT_GT(cmd.v, T(0));
  EXPECT_EQ(cmd.delta, T(0));
  EXPECT_FALSE(follower.tracker().locked());
}

}  // namespace
