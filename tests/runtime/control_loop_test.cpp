// ControlLoop: one tick is the follower on x^_k, the alarm on theta^_k, then the observer step
// with y_k and the command, the same as composing the three units by hand; decide() and observe()
// are its halves; the odometry tick defers the observer step until the interval's odometry is
// measured, and with perfect odometry gives the commanded tick's estimates one tick later.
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
  const rt::TickResult<double> tick = loop.tick({nan, nan});
  EXPECT_EQ(tick.follower, rt::StepStatus::kOk);
  EXPECT_EQ(tick.observer, rt::StepStatus::kMeasurementNotFinite);
  EXPECT_GT(tick.command.v, 0.0);
  // Predicted by dead reckoning with the command: x^ moved by dt v cos(phi^).
  EXPECT_NEAR(loop.observer().state_estimate()[0], x[0] + gains.dt * tick.command.v * std::cos(x[2]), 1e-12);
}

// A slower channel (y sampled every 4th tick, phase 1): start() refuses an incomplete y_0 and
// changes nothing, the loop waits (stops) until the first tick with every channel, then the ticks
// with the slow channel missing correct with the rest (kMeasurementPartial), as a bare observer
// started on that same tick does.
TEST(ControlLoop, ASlowChannelStartsOnTheFirstCompleteSample) {
  const auto gains = paper_gains_by_hand<double>();
  const auto path = square_path();
  rt::ControlLoop<double, 3, 2, 2, kCapacity> loop(gains, path);
  rt::Observer<double, 3, 2, 2> observer(gains);
  const rt::CarLikeDynamics<double> car(gains.dt, gains.vehicle.wheelbase);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::array<double, 3> x{1.0, -2.0, 0.2};
  int started_at = -1, partial = 0;
  for (int k = 0; k < 40; ++k) {
    std::array<double, 2> y = measure(x, k);
    if (k % 4 != 1) y[1] = nan;  // the slow channel is due at k = 1, 5, 9, ...
    if (started_at < 0) {
      const rt::StepStatus started = loop.start(y, x);
      if (started != rt::StepStatus::kOk) {
        ASSERT_EQ(started, rt::StepStatus::kMeasurementNotFinite) << k;
        const rt::TickResult<double> waiting = loop.tick(y);
        ASSERT_EQ(waiting.follower, rt::StepStatus::kNotInitialized);
        ASSERT_EQ(waiting.command.v, 0.0);
        continue;  // a stop: the vehicle has not moved
      }
      started_at = k;
      ASSERT_EQ(observer.initialize(y, x), rt::StepStatus::kOk);
    }
    const rt::TickResult<double> tick = loop.tick(y);
    ASSERT_EQ(tick.observer, k % 4 == 1 ? rt::StepStatus::kOk : rt::StepStatus::kMeasurementPartial) << k;
    partial += tick.observer == rt::StepStatus::kMeasurementPartial ? 1 : 0;
    ASSERT_EQ(observer.step(y, {tick.command.v, tick.command.delta}), tick.observer);
    ASSERT_EQ(loop.observer().state_estimate(), observer.state_estimate()) << k;
    ASSERT_EQ(loop.observer().attack_estimate(), observer.attack_estimate()) << k;
    x = car.step(x, {tick.command.v, tick.command.delta});
  }
  EXPECT_EQ(started_at, 1);
  EXPECT_EQ(partial, 29);  // ticks 1..39 without the slow channel: 39 - 10 (k = 1, 5, ..., 37)
}

TEST(ControlLoop, DecideThenObserveIsATick) {
  const auto gains = paper_gains_by_hand<double>();
  const auto path = square_path();
  rt::ControlLoop<double, 3, 2, 2, kCapacity> whole(gains, path), halves(gains, path);
  const rt::CarLikeDynamics<double> car(gains.dt, gains.vehicle.wheelbase);
  std::array<double, 3> x{1.0, -2.0, 0.2};
  ASSERT_EQ(whole.start(measure(x, 0), x), rt::StepStatus::kOk);
  ASSERT_EQ(halves.start(measure(x, 0), x), rt::StepStatus::kOk);
  int alarms = 0;
  for (int k = 0; k < 1500; ++k) {
    const auto y = measure(x, k);
    const rt::TickResult<double> tick = whole.tick(y);
    rt::TickResult<double> decided = halves.decide();
    decided.observer = halves.observe(y, {decided.command.v, decided.command.delta});
    ASSERT_EQ(decided.command.v, tick.command.v) << "step " << k;
    ASSERT_EQ(decided.command.delta, tick.command.delta) << "step " << k;
    ASSERT_EQ(decided.projection.d, tick.projection.d) << "step " << k;
    ASSERT_EQ(decided.follower, tick.follower);
    ASSERT_EQ(decided.observer, tick.observer);
    ASSERT_EQ(decided.alarm, tick.alarm);
    ASSERT_EQ(halves.observer().state_estimate(), whole.observer().state_estimate());
    ASSERT_EQ(halves.observer().attack_estimate(), whole.observer().attack_estimate());
    alarms += tick.alarm ? 1 : 0;
    x = car.step(x, {tick.command.v, tick.command.delta});
  }
  EXPECT_GT(alarms, 0);
}

// Perfect odometry (the measured input of [k-1, k] is the command u_{k-1}): the deferred step of
// tick(y_k, u_{k-1}) is the commanded tick's observer.step(y_{k-1}, u_{k-1}), one tick later. Same
// commands, same alarms, and after tick k the odometry loop holds what the commanded one held
// after tick k - 1 (x^_k), bit for bit.
TEST(ControlLoop, PerfectOdometryTickEqualsTheCommandedTickOneTickLater) {
  const auto gains = paper_gains_by_hand<double>();
  const auto path = square_path();
  rt::ControlLoop<double, 3, 2, 2, kCapacity> commanded(gains, path), odometry(gains, path);
  const rt::CarLikeDynamics<double> car(gains.dt, gains.vehicle.wheelbase);
  std::array<double, 3> x{1.0, -2.0, 0.2};
  ASSERT_EQ(commanded.start(measure(x, 0), x), rt::StepStatus::kOk);
  ASSERT_EQ(odometry.start(measure(x, 0), x), rt::StepStatus::kOk);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::array<double, 2> previous_command{nan, nan};  // the first tick has no elapsed interval
  int alarms = 0;
  for (int k = 0; k < 1500; ++k) {
    const auto y = measure(x, k);
    const auto x_hat_k = commanded.observer().state_estimate();
    const auto theta_hat_k = commanded.observer().attack_estimate();
    const rt::TickResult<double> a = commanded.tick(y);
    const rt::TickResult<double> b = odometry.tick(y, previous_command);
    ASSERT_EQ(b.command.v, a.command.v) << "step " << k;
    ASSERT_EQ(b.command.delta, a.command.delta) << "step " << k;
    ASSERT_EQ(b.projection.d, a.projection.d) << "step " << k;
    ASSERT_EQ(b.alarm, a.alarm) << "step " << k;
    ASSERT_EQ(odometry.observer().state_estimate(), x_hat_k) << "step " << k;
    ASSERT_EQ(odometry.observer().attack_estimate(), theta_hat_k) << "step " << k;
    ASSERT_EQ(b.observer, rt::StepStatus::kOk);
    alarms += b.alarm ? 1 : 0;
    previous_command = {a.command.v, a.command.delta};
    x = car.step(x, {a.command.v, a.command.delta});
  }
  EXPECT_GT(alarms, 0) << "the ramp attack must raise the alarm, or the comparison saw no alarm";
}

TEST(ControlLoop, FirstOdometryTickAfterStartOnlyDecides) {
  const auto gains = paper_gains_by_hand<double>();
  const auto path = square_path();
  rt::ControlLoop<double, 3, 2, 2, kCapacity> loop(gains, path);
  const std::array<double, 3> x{1.0, -2.0, 0.0};
  ASSERT_EQ(loop.start(measure(x, 0), x), rt::StepStatus::kOk);
  const auto estimate = loop.observer().state_estimate();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // No interval has elapsed: the odometry argument is not read (a NaN would be kInputNotFinite).
  const rt::TickResult<double> tick = loop.tick(measure(x, 0), {nan, nan});
  EXPECT_EQ(tick.observer, rt::StepStatus::kOk);
  EXPECT_EQ(tick.follower, rt::StepStatus::kOk);
  EXPECT_GT(tick.command.v, 0.0);
  EXPECT_EQ(loop.observer().state_estimate(), estimate);
}

TEST(ControlLoop, OdometryTickStepsWithTheKeptMeasurementAndTheMeasuredInput) {
  const auto gains = paper_gains_by_hand<double>();
  const auto path = square_path();
  rt::ControlLoop<double, 3, 2, 2, kCapacity> loop(gains, path);
  rt::Observer<double, 3, 2, 2> observer(gains);
  const std::array<double, 3> x{1.0, -2.0, 0.0};
  ASSERT_EQ(loop.start(measure(x, 0), x), rt::StepStatus::kOk);
  ASSERT_EQ(observer.initialize(measure(x, 0), x), rt::StepStatus::kOk);
  const std::array<double, 2> y0{1.25, -2.5}, y1{1.5, -2.0};
  loop.tick(y0, {0.0, 0.0});
  // Wheels report 1.5 m/s straight ahead over [0, 1], whatever was commanded: the step is
  // observer.step(y_0, (1.5, 0)), and x^ advances by dt * 1.5 (the paper's gains do not correct x^).
  const rt::TickResult<double> tick = loop.tick(y1, {1.5, 0.0});
  EXPECT_EQ(tick.observer, rt::StepStatus::kOk);
  EXPECT_NE(tick.command.v, 1.5);
  ASSERT_EQ(observer.step(y0, {1.5, 0.0}), rt::StepStatus::kOk);
  EXPECT_EQ(loop.observer().state_estimate(), observer.state_estimate());
  EXPECT_EQ(loop.observer().attack_estimate(), observer.attack_estimate());
  EXPECT_NEAR(loop.observer().state_estimate()[0], x[0] + gains.dt * 1.5, 1e-12);
}

TEST(ControlLoop, DroppedKeptSamplePredictsOnly) {
  const auto gains = paper_gains_by_hand<double>();
  const auto path = square_path();
  rt::ControlLoop<double, 3, 2, 2, kCapacity> loop(gains, path);
  const std::array<double, 3> x{1.0, -2.0, 0.3};
  ASSERT_EQ(loop.start(measure(x, 0), x), rt::StepStatus::kOk);
  rt::Observer<double, 3, 2, 2> observer(gains);
  ASSERT_EQ(observer.initialize(measure(x, 0), x), rt::StepStatus::kOk);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const rt::TickResult<double> dropped = loop.tick({nan, nan}, {0.0, 0.0});
  EXPECT_EQ(dropped.observer, rt::StepStatus::kOk) << "the dropped sample is only kept at this tick";
  const auto theta_hat = loop.observer().attack_estimate();
  const rt::TickResult<double> next = loop.tick(measure(x, 1), {2.0, 0.0});
  EXPECT_EQ(next.observer, rt::StepStatus::kMeasurementNotFinite);
  EXPECT_EQ(next.follower, rt::StepStatus::kOk);
  EXPECT_EQ(loop.observer().attack_estimate(), theta_hat);
  ASSERT_EQ(observer.step({nan, nan}, {2.0, 0.0}), rt::StepStatus::kMeasurementNotFinite);
  EXPECT_EQ(loop.observer().state_estimate(), observer.state_estimate());
  EXPECT_EQ(loop.observer().filter_state(), observer.filter_state());
  // Dead reckoning (4)-(6) with the odometry: x^ moved by dt v cos(phi^), y^ by dt v sin(phi^).
  EXPECT_NEAR(loop.observer().state_estimate()[0], x[0] + gains.dt * 2.0 * std::cos(x[2]), 1e-12);
  EXPECT_NEAR(loop.observer().state_estimate()[1], x[1] + gains.dt * 2.0 * std::sin(x[2]), 1e-12);
}

TEST(ControlLoop, StartForgetsTheKeptMeasurement) {
  const auto gains = paper_gains_by_hand<double>();
  const auto path = square_path();
  rt::ControlLoop<double, 3, 2, 2, kCapacity> loop(gains, path);
  const std::array<double, 3> x{1.0, -2.0, 0.0};
  ASSERT_EQ(loop.start(measure(x, 0), x), rt::StepStatus::kOk);
  loop.tick(measure(x, 0), {0.0, 0.0});
  loop.tick(measure(x, 1), {1.0, 0.0});
  ASSERT_EQ(loop.start(measure(x, 0), x), rt::StepStatus::kOk);
  const auto estimate = loop.observer().state_estimate();
  loop.tick(measure(x, 0), {3.0, 0.0});
  EXPECT_EQ(loop.observer().state_estimate(), estimate) << "a restart has no elapsed interval to step over";
}

TEST(ControlLoop, DecideOnAPoseSteersByItAndAlarmsOnTheEstimate) {
  const auto gains = paper_gains_by_hand<double>();
  const auto path = square_path();
  rt::ControlLoop<double, 3, 2, 2, kCapacity> loop(gains, path);
  rt::PathFollower<double, kCapacity> follower(path, gains.vehicle, gains.controller);
  rt::AttackAlarm<double> alarm(gains.alarm);
  const std::array<double, 3> x{1.0, -2.0, 0.2};
  ASSERT_EQ(loop.start(measure(x, 0), x), rt::StepStatus::kOk);
  // theta^ far above the threshold: the alarm reads the estimate, not the steered pose.
  const auto& observer = loop.observer();
  ASSERT_EQ(loop.observer().set_state(observer.state_estimate(), observer.filter_state(), observer.filter_estimate(),
                                      {5.0, 0.0}),
            rt::StepStatus::kOk);
  const std::array<double, 3> pose{20.0, 3.0, -0.4};  // far from x^
  for (int k = 0; k < 2 * gains.alarm.on_steps + 2; ++k) {
    const rt::TickResult<double> tick = loop.decide(pose);
    rt::Command<double> command;
    rt::PathProjection<double> projection;
    ASSERT_EQ(tick.follower, follower.step(pose, command, projection));
    ASSERT_EQ(tick.command.v, command.v);
    ASSERT_EQ(tick.command.delta, command.delta);
    ASSERT_EQ(tick.projection.d, projection.d);
    ASSERT_EQ(tick.alarm, alarm.update(loop.observer().attack_estimate()));
    ASSERT_EQ(tick.observer, rt::StepStatus::kOk);
  }
  EXPECT_TRUE(loop.alarm().raised());
  EXPECT_NEAR(loop.decide(pose).projection.d, 3.0, 1e-9) << "the pose is 3 m left of the first side";
}

TEST(ControlLoop, NonFiniteOdometryStepsOnTheCommandAndLosesNoInterval) {
  // A wheel-encoder glitch at tick 40: the deferred step must still happen (with the command
  // applied over that interval), or the estimate would fall one interval of motion behind for good.
  const auto gains = paper_gains_by_hand<double>();
  const auto path = square_path();
  rt::ControlLoop<double, 3, 2, 2, kCapacity> glitch(gains, path), commanded(gains, path);
  const rt::CarLikeDynamics<double> car(gains.dt, gains.vehicle.wheelbase);
  std::array<double, 3> x{1.0, -2.0, 0.2};
  ASSERT_EQ(glitch.start(measure(x, 0), x), rt::StepStatus::kOk);
  ASSERT_EQ(commanded.start(measure(x, 0), x), rt::StepStatus::kOk);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::array<double, 2> previous_command{0.0, 0.0};
  for (int k = 0; k < 80; ++k) {
    const auto y = measure(x, k);
    const std::array<double, 2> odometry = k == 40 ? std::array<double, 2>{nan, 0.0} : previous_command;
    const rt::TickResult<double> a = glitch.tick(y, odometry);
    const rt::TickResult<double> b = commanded.tick(y, previous_command);
    EXPECT_EQ(a.odometry_rejected, k == 40) << "step " << k;
    EXPECT_FALSE(b.odometry_rejected);
    ASSERT_EQ(a.observer, rt::StepStatus::kOk) << "step " << k;
    ASSERT_EQ(glitch.observer().state_estimate(), commanded.observer().state_estimate()) << "step " << k;
    ASSERT_EQ(a.command.v, b.command.v) << "step " << k;
    previous_command = {a.command.v, a.command.delta};
    x = car.step(x, previous_command);
  }
}

TEST(ControlLoop, ObserveAndTheCommandedTickForgetTheKeptMeasurement) {
  const auto gains = paper_gains_by_hand<double>();
  const auto path = square_path();
  const std::array<double, 3> x{1.0, -2.0, 0.0};
  for (const bool by_commanded_tick : {false, true}) {
    rt::ControlLoop<double, 3, 2, 2, kCapacity> loop(gains, path);
    ASSERT_EQ(loop.start(measure(x, 0), x), rt::StepStatus::kOk);
    const rt::TickResult<double> first = loop.tick(measure(x, 0), {0.0, 0.0});  // keeps y_0
    if (by_commanded_tick) {
      (void)loop.tick(measure(x, 1));
    } else {
      ASSERT_EQ(loop.observe(measure(x, 1), {first.command.v, first.command.delta}), rt::StepStatus::kOk);
    }
    const auto estimate = loop.observer().state_estimate();
    // The kept y_0 is stale now: the next odometry tick has no elapsed interval of its own and only
    // decides (a step with y_0 would move the estimate).
    const rt::TickResult<double> next = loop.tick(measure(x, 2), {first.command.v, first.command.delta});
    EXPECT_EQ(next.observer, rt::StepStatus::kOk);
    EXPECT_EQ(loop.observer().state_estimate(), estimate) << (by_commanded_tick ? "tick(y)" : "observe");
  }
}

TEST(ControlLoop, OdometryTickOnAPoseIsTheDeferredStepThenDecideOnThePose) {
  const auto gains = paper_gains_by_hand<double>();
  const auto path = square_path();
  rt::ControlLoop<double, 3, 2, 2, kCapacity> loop(gains, path), by_hand(gains, path);
  const rt::CarLikeDynamics<double> car(gains.dt, gains.vehicle.wheelbase);
  std::array<double, 3> x{1.0, -2.0, 0.2};
  ASSERT_EQ(loop.start(measure(x, 0), x), rt::StepStatus::kOk);
  ASSERT_EQ(by_hand.start(measure(x, 0), x), rt::StepStatus::kOk);
  std::array<double, 2> odometry{0.0, 0.0}, kept{};
  for (int k = 0; k < 60; ++k) {
    const auto y = measure(x, k);
    const std::array<double, 3> pose{x[0] + 0.01, x[1] - 0.02, x[2]};  // a measured pose, not x^
    const rt::TickResult<double> a = loop.tick(y, odometry, pose);
    if (k > 0) {
      ASSERT_EQ(by_hand.observe(kept, odometry), rt::StepStatus::kOk);
    }
    const rt::TickResult<double> b = by_hand.decide(pose);
    kept = y;
    ASSERT_EQ(a.command.v, b.command.v) << "step " << k;
    ASSERT_EQ(a.command.delta, b.command.delta) << "step " << k;
    ASSERT_EQ(a.projection.d, b.projection.d) << "step " << k;
    ASSERT_EQ(loop.observer().state_estimate(), by_hand.observer().state_estimate()) << "step " << k;
    odometry = {a.command.v * 1.01, a.command.delta + 0.001};  // measured, not commanded
    x = car.step(x, {a.command.v, a.command.delta});
  }
}

TEST(ControlLoop, BeforeStartItStopsAndSaysWhy) {
  const auto gains = paper_gains_by_hand<double>();
  const auto path = square_path();
  rt::ControlLoop<double, 3, 2, 2, kCapacity> loop(gains, path);
  for (const rt::TickResult<double>& tick : {loop.tick({0.0, 0.0}), loop.tick({0.0, 0.0}, {1.0, 0.1}),
                                             loop.tick({0.0, 0.0}, {1.0, 0.1}), loop.decide(),
                                             loop.decide({1.0, 2.0, 0.0})}) {
    EXPECT_EQ(tick.observer, rt::StepStatus::kNotInitialized);
    EXPECT_EQ(tick.follower, rt::StepStatus::kNotInitialized);
    EXPECT_EQ(tick.command.v, 0.0);
    EXPECT_EQ(tick.command.delta, 0.0);
    EXPECT_FALSE(tick.alarm);
  }
  EXPECT_EQ(loop.observe({0.0, 0.0}, {1.0, 0.1}), rt::StepStatus::kNotInitialized);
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

TEST(ControlLoop, RefersToTheGainsItWasGivenAndCopiesNone) {
  const auto gains = paper_gains_by_hand<double>();
  const auto path = square_path();
  const rt::ControlLoop<double, 3, 2, 2, kCapacity> loop(gains, path);
  EXPECT_EQ(&loop.observer().gains(), &gains);
  EXPECT_EQ(&loop.alarm().parameters(), &gains.alarm);
  EXPECT_EQ(&loop.follower().tracker().path(), &path);
  // What is left of the loop is its state: far less than one copy of the gains.
  EXPECT_LT(sizeof(loop), sizeof(gains));
}

// A loop built on a temporary path would dangle: that does not compile.
static_assert(!std::is_constructible_v<rt::ControlLoop<double, 3, 2, 2, kCapacity>,
                                       const rt::Gains<double, 3, 2, 2>&, rt::Path<double, kCapacity>&&>);
static_assert(std::is_constructible_v<rt::ControlLoop<double, 3, 2, 2, kCapacity>,
                                      const rt::Gains<double, 3, 2, 2>&, const rt::Path<double, kCapacity>&>);
// The loop refers to the gains (the constexpr kGains in flash, in firmware): temporary gains would
// dangle, so they do not compile either, alone or with a temporary path.
static_assert(!std::is_constructible_v<rt::ControlLoop<double, 3, 2, 2, kCapacity>,
                                       rt::Gains<double, 3, 2, 2>&&, const rt::Path<double, kCapacity>&>);
static_assert(!std::is_constructible_v<rt::ControlLoop<double, 3, 2, 2, kCapacity>,
                                       rt::Gains<double, 3, 2, 2>&&, rt::Path<double, kCapacity>&&>);
static_assert(!std::is_constructible_v<rt::Observer<double, 3, 2, 2>, rt::Gains<double, 3, 2, 2>&&>);
static_assert(!std::is_constructible_v<rt::Observer<double, 3, 2, 2>, rt::Gains<double, 3, 2, 2>&&,
                                       const rt::CarLikeDynamics<double>&>);
static_assert(std::is_constructible_v<rt::Observer<double, 3, 2, 2>, const rt::Gains<double, 3, 2, 2>&>);
// The tracker and the follower keep a pointer to the path as well: no temporary path for them.
static_assert(!std::is_constructible_v<rt::PathTracker<double, kCapacity>, rt::Path<double, kCapacity>&&>);
static_assert(std::is_constructible_v<rt::PathTracker<double, kCapacity>, const rt::Path<double, kCapacity>&>);
static_assert(!std::is_constructible_v<rt::PathFollower<double, kCapacity>, rt::Path<double, kCapacity>&&,
                                       const rt::VehicleParameters<double>&,
                                       const rt::ControllerParameters<double>&>);
static_assert(std::is_constructible_v<rt::PathFollower<double, kCapacity>, const rt::Path<double, kCapacity>&,
                                      const rt::VehicleParameters<double>&,
                                      const rt::ControllerParameters<double>&>);

}  // namespace
