// ControlLoop: one tick is the follower on x^_k, the alarm on theta^_k, then the observer step
// with y_k and the command, the same as composing the three units by hand (the simulator's order).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <type_traits>

#include "paper_gains_by_hand.hpp"
#include "spoofguard/runtime/control_loop.hpp"

namespace {

namespace rt = spoofguard::runtime;
using spoofguard::test_support::paper_gains_by_hand;

constexpr std::size_t kCapacity = 64;

rt::Path<double, kCapacity> square_path() {
  rt::Path<double, kCapacity> path(/*closed=*/true);
  for (const auto& p : {std::array<double, 2>{0, 0}, {40, 0}, {40, 40}, {0, 40}}) path.push_back(p[0], p[1]);
  return path;
}

// The spoofed measurement of the paper's car: y = (x, y) + theta, theta a ramp on x from step 200.
std::array<double, 2> measure(const std::array<double, 3>& x, int k) {
  return {x[0] + (k > 200 ? 0.01 * (k - 200) : 0.0), x[1]};
}

TEST(ControlLoop, TickEqualsTheUnitsComposedByHand) {
  const auto gains = paper_gains_by_hand<double>();
  const auto path = square_path();
  rt::ControlLoop<double, 3, 2, 2, kCapacity> loop(gains, path);
  rt::Observer<double, 3, 2, 2> observer(gains);
  rt::PathFollower<double, kCapacity> follower(path, gains.vehicle, gains.controller);
  rt::AttackAlarm<double> alarm(gains.alarm);
  const rt::CarLikeDynamics<double> car(gains.dt, gains.vehicle.wheelbase);

  std::array<double, 3> x{1.0, -2.0, 0.2};
  ASSERT_EQ(loop.start(measure(x, 0), x), rt::StepStatus::kOk);
  ASSERT_EQ(observer.initialize(measure(x, 0), x), rt::StepStatus::kOk);
  int alarms = 0;
  for (int k = 0; k < 1500; ++k) {
    const auto y = measure(x, k);
    rt::Command<double> command;
    rt::PathProjection<double> projection;
    const rt::StepStatus follower_status = follower.step(observer.state_estimate(), command, projection);
    const bool raised = alarm.update(observer.attack_estimate());
    const rt::StepStatus observer_status = observer.step(y, {command.v, command.delta});

    const rt::TickResult<double> tick = loop.tick(y);
    ASSERT_EQ(tick.command.v, command.v) << "step " << k;
    ASSERT_EQ(tick.command.delta, command.delta) << "step " << k;
    ASSERT_EQ(tick.projection.d, projection.d) << "step " << k;
    ASSERT_EQ(tick.follower, follower_status);
    ASSERT_EQ(tick.observer, observer_status);
    ASSERT_EQ(tick.alarm, raised);
    ASSERT_EQ(loop.observer().state_estimate(), observer.state_estimate());
    ASSERT_EQ(loop.observer().attack_estimate(), observer.attack_estimate());
    alarms += raised ? 1 : 0;
    x = car.step(x, {command.v, command.delta});
  }
  EXPECT_GT(alarms, 0) << "the ramp attack must raise the alarm, or the comparison saw no alarm";
  EXPECT_LT(std::fabs(loop.follower().tracker().path().length() - 160.0), 1e-12);
}

TEST(ControlLoop, DroppedSampleStillCommandsAndPredicts) {
  const auto gains = paper_gains_by_hand<double>();
  const auto path = square_path();
  rt::ControlLoop<double, 3, 2, 2, kCapacity> loop(gains, path);
  const std::array<double, 3> x{1.0, -2.0, 0.2};
  ASSERT_EQ(loop.start(measure(x, 0), x), rt::StepStatus::kOk);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const rt::TickResult<double> tick = loop.tick({nan, 0.0});
  EXPECT_EQ(tick.follower, rt::StepStatus::kOk);
  EXPECT_EQ(tick.observer, rt::StepStatus::kMeasurementNotFinite);
  EXPECT_GT(tick.command.v, 0.0);
  // Predicted by dead reckoning with the command: x^ moved by dt v cos(phi^).
  EXPECT_NEAR(loop.observer().state_estimate()[0], x[0] + gains.dt * tick.command.v * std::cos(x[2]), 1e-12);
}

TEST(ControlLoop, OdometryOverloadFeedsTheMeasuredInputToTheObserver) {
  const auto gains = paper_gains_by_hand<double>();
  const auto path = square_path();
  rt::ControlLoop<double, 3, 2, 2, kCapacity> loop(gains, path);
  const std::array<double, 3> x{1.0, -2.0, 0.0};
  ASSERT_EQ(loop.start(measure(x, 0), x), rt::StepStatus::kOk);
  // Wheels report 1.5 m/s straight ahead, whatever was commanded: x^ advances by dt * 1.5.
  const rt::TickResult<double> tick = loop.tick(measure(x, 0), {1.5, 0.0});
  EXPECT_EQ(tick.observer, rt::StepStatus::kOk);
  EXPECT_NE(tick.command.v, 1.5);
  EXPECT_NEAR(loop.observer().state_estimate()[0], x[0] + gains.dt * 1.5, 1e-12);
}

TEST(ControlLoop, BeforeStartItStopsAndSaysWhy) {
  const auto gains = paper_gains_by_hand<double>();
  const auto path = square_path();
  rt::ControlLoop<double, 3, 2, 2, kCapacity> loop(gains, path);
  for (const rt::TickResult<double>& tick : {loop.tick({0.0, 0.0}), loop.tick({0.0, 0.0}, {1.0, 0.1})}) {
    EXPECT_EQ(tick.observer, rt::StepStatus::kNotInitialized);
    EXPECT_EQ(tick.follower, rt::StepStatus::kNotInitialized);
    EXPECT_EQ(tick.command.v, 0.0);
    EXPECT_EQ(tick.command.delta, 0.0);
  }
  EXPECT_FALSE(loop.observer().initialized());
}

TEST(ControlLoop, FailedStartChangesNothing) {
  const auto gains = paper_gains_by_hand<double>();
  const auto path = square_path();
  rt::ControlLoop<double, 3, 2, 2, kCapacity> loop(gains, path);
  std::array<double, 3> x{1.0, -2.0, 0.2};
  ASSERT_EQ(loop.start(measure(x, 0), x), rt::StepStatus::kOk);
  // Drive under a growing attack until the alarm is up.
  const rt::CarLikeDynamics<double> car(gains.dt, gains.vehicle.wheelbase);
  int k = 0;
  for (; k < 2000 && !loop.alarm().raised(); ++k) {
    const rt::TickResult<double> tick = loop.tick(measure(x, k));
    x = car.step(x, {tick.command.v, tick.command.delta});
  }
  ASSERT_TRUE(loop.alarm().raised());
  const auto estimate = loop.observer().state_estimate();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(loop.start({nan, 0.0}, x), rt::StepStatus::kMeasurementNotFinite);
  EXPECT_TRUE(loop.alarm().raised()) << "a refused start must not clear the alarm";
  EXPECT_EQ(loop.observer().state_estimate(), estimate);
  EXPECT_EQ(loop.start(measure(x, 0), x), rt::StepStatus::kOk);
  EXPECT_FALSE(loop.alarm().raised());
}

// A loop built on a temporary path would dangle: that does not compile.
static_assert(!std::is_constructible_v<rt::ControlLoop<double, 3, 2, 2, kCapacity>,
                                       const rt::Gains<double, 3, 2, 2>&, rt::Path<double, kCapacity>&&>);
static_assert(std::is_constructible_v<rt::ControlLoop<double, 3, 2, 2, kCapacity>,
                                      const rt::Gains<double, 3, 2, 2>&, const rt::Path<double, kCapacity>&>);

}  // namespace
