// The C API (c_api.h) against runtime::ControlLoop: a C99 translation unit (c_api_client.c) drives
// the loop SPOOFGUARD_DEFINE_C_API instantiates for the paper's gains in float, over a closed-loop
// run recorded with a C++ ControlLoop<float> on the same gains; every command, projection, status,
// estimate and alarm must be the same bits. Misuse (wrong counts, no path, no start) from C++.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "c_api_client.h"
#include "car_like_paper_gains.hpp"
#include "spoofguard/runtime/c_api_loop.hpp"

namespace paper = spoofguard::gains::car_like_paper;
constexpr std::size_t kPathCapacity = 8;
SPOOFGUARD_DEFINE_C_API(paper, kPathCapacity)

namespace {

namespace rt = spoofguard::runtime;
using Loop = rt::ControlLoop<float, 3, 2, 2, kPathCapacity>;

constexpr int kSteps = 2400;  // 120 s at dt = 0.05: several laps of the 160 m square
const std::vector<float> kSquare = {0, 0, 40, 0, 40, 40, 0, 40};

// One closed-loop run with the C++ loop: what it saw (measurements, odometry) and what it did.
struct Recording {
  std::vector<float> measurements;  // kSteps x 2
  std::vector<float> odometry;      // kSteps x 2
  std::vector<rt::TickResult<float>> ticks;
  std::vector<rt::Vector<float, 3>> estimates;
  std::vector<rt::Vector<float, 2>> attack_estimates;
  std::array<float, 2> y0{};
  std::array<float, 3> prior{};
};

bool same_bits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// The plant (4)-(6) in double; y = (x, y) + theta + a deterministic wobble, theta a ramp on x from
// step 600; a dropped sample every 97 steps; the wheels read the command with a 2 % speed bias and
// one encoder glitch (NaN) at step 1000.
Recording record_cpp_run(bool with_odometry) {
  rt::Path<float, kPathCapacity> path(/*closed=*/true);
  for (std::size_t i = 0; i < kSquare.size(); i += 2) path.push_back(kSquare[i], kSquare[i + 1]);
  Loop loop(paper::kGains<float>, path);
  const rt::CarLikeDynamics<double> car(paper::kGains<double>.dt, paper::kGains<double>.vehicle.wheelbase);
  const float nan = std::numeric_limits<float>::quiet_NaN();

  Recording r;
  std::array<double, 3> x{2.0, -1.5, 0.1};
  auto measure = [&](int k) {
    const double theta = k > 600 ? 0.002 * (k - 600) : 0.0;
    return std::array<float, 2>{static_cast<float>(x[0] + theta + 0.01 * std::sin(0.37 * k)),
                                static_cast<float>(x[1] + 0.01 * std::cos(0.23 * k))};
  };
  r.y0 = measure(0);
  r.prior = {0.0f, 0.0f, 0.0f};
  EXPECT_EQ(loop.start(r.y0, r.prior), rt::StepStatus::kOk);
  std::array<float, 2> odometry{nan, nan};  // before the first interval: not read
  for (int k = 0; k < kSteps; ++k) {
    std::array<float, 2> y = measure(k);
    if (k % 97 == 96) y[0] = nan;          // one channel not sampled: kMeasurementPartial
    if (k % 151 == 150) y = {nan, nan};   // none: kMeasurementNotFinite
    const rt::TickResult<float> tick = with_odometry ? loop.tick(y, odometry) : loop.tick(y);
    r.measurements.insert(r.measurements.end(), y.begin(), y.end());
    r.odometry.insert(r.odometry.end(), odometry.begin(), odometry.end());
    r.ticks.push_back(tick);
    r.estimates.push_back(loop.observer().state_estimate());
    r.attack_estimates.push_back(loop.observer().attack_estimate());
    x = car.step(x, {tick.command.v, tick.command.delta});
    odometry = {static_cast<float>(1.02 * tick.command.v), tick.command.delta};
    if (k == 999) odometry[0] = nan;
  }
  return r;
}

void expect_c_client_equals(const Recording& r, bool with_odometry) {
  std::vector<c_api_client_step> steps(kSteps);
  ASSERT_EQ(c_api_client_run(kSquare.data(), kSquare.size() / 2, 1, r.y0.data(), r.prior.data(),
                             r.measurements.data(), with_odometry ? r.odometry.data() : nullptr, kSteps,
                             steps.data()),
            0);
  int alarms = 0, dropped = 0, partial = 0, rejected = 0, saturated = 0;
  for (int k = 0; k < kSteps; ++k) {
    const rt::TickResult<float>& want = r.ticks[static_cast<std::size_t>(k)];
    const c_api_client_step& got = steps[static_cast<std::size_t>(k)];
    ASSERT_TRUE(same_bits(got.tick.v, want.command.v)) << "step " << k;
    ASSERT_TRUE(same_bits(got.tick.delta, want.command.delta)) << "step " << k;
    ASSERT_TRUE(same_bits(got.tick.d, want.projection.d)) << "step " << k;
    ASSERT_TRUE(same_bits(got.tick.psi, want.projection.psi)) << "step " << k;
    ASSERT_EQ(got.tick.follower, static_cast<spoofguard_status>(want.follower)) << "step " << k;
    ASSERT_EQ(got.tick.observer, static_cast<spoofguard_status>(want.observer)) << "step " << k;
    ASSERT_EQ(got.tick.alarm, want.alarm ? 1 : 0) << "step " << k;
    ASSERT_EQ(got.tick.saturated, want.command.saturated ? 1 : 0) << "step " << k;
    ASSERT_EQ(got.tick.odometry_rejected, want.odometry_rejected ? 1 : 0) << "step " << k;
    ASSERT_EQ(got.alarm, got.tick.alarm) << "step " << k;
    ASSERT_EQ(got.estimate_status, SPOOFGUARD_OK);
    ASSERT_EQ(got.attack_status, SPOOFGUARD_OK);
    for (std::size_t i = 0; i < 3; ++i) ASSERT_TRUE(same_bits(got.estimate[i], r.estimates[static_cast<std::size_t>(k)][i])) << k;
    for (std::size_t i = 0; i < 2; ++i) {
      ASSERT_TRUE(same_bits(got.attack_estimate[i], r.attack_estimates[static_cast<std::size_t>(k)][i])) << k;
    }
    alarms += want.alarm ? 1 : 0;
    dropped += want.observer == rt::StepStatus::kMeasurementNotFinite ? 1 : 0;
    partial += got.tick.observer == SPOOFGUARD_MEASUREMENT_PARTIAL ? 1 : 0;
    rejected += want.odometry_rejected ? 1 : 0;
    saturated += want.command.saturated ? 1 : 0;
  }
  // The run went through what the comparison is meant to cover.
  EXPECT_GT(alarms, 0) << "the ramp attack must raise the alarm";
  EXPECT_GT(dropped, 0) << "the dropped samples must show";
  // the C API reports a tick with one channel missing as SPOOFGUARD_MEASUREMENT_PARTIAL: one per
  // k % 97 == 96 (none of which is also a k % 151 == 150)
  EXPECT_EQ(partial, kSteps / 97) << "the partial samples must show as SPOOFGUARD_MEASUREMENT_PARTIAL";
  EXPECT_GT(saturated, 0) << "the corners must saturate the steering";
  EXPECT_EQ(rejected, with_odometry ? 1 : 0);
}

TEST(CApi, OdometryTicksFromCEqualTheControlLoopBitForBit) {
  const Recording r = record_cpp_run(/*with_odometry=*/true);
  expect_c_client_equals(r, true);
}

TEST(CApi, CommandedTicksFromCEqualTheControlLoopBitForBit) {
  const Recording r = record_cpp_run(/*with_odometry=*/false);
  expect_c_client_equals(r, false);
}

TEST(CApi, SizesAreTheGains) {
  const spoofguard_sizes sizes = spoofguard_get_sizes();
  EXPECT_EQ(sizes.states, 3u);
  EXPECT_EQ(sizes.outputs, static_cast<std::size_t>(paper::kOutputs));
  EXPECT_EQ(sizes.attacks, static_cast<std::size_t>(paper::kAttacks));
  EXPECT_EQ(sizes.path_capacity, kPathCapacity);
  EXPECT_EQ(spoofguard_dt(), static_cast<float>(paper::kGains<double>.dt));
}

TEST(CApi, WrongCountsAndMissingArraysAreRefusedAndWriteNothing) {
  ASSERT_EQ(spoofguard_set_path(kSquare.data(), 4, 1), SPOOFGUARD_OK);
  const float y0[3] = {1, 2, 0};
  const float prior[3] = {1, 2, 0};
  EXPECT_EQ(spoofguard_start(y0, 3, prior), SPOOFGUARD_INVALID_PARAMETERS);
  EXPECT_EQ(spoofguard_start(nullptr, 2, prior), SPOOFGUARD_INVALID_PARAMETERS);
  EXPECT_EQ(spoofguard_start(y0, 2, nullptr), SPOOFGUARD_INVALID_PARAMETERS);
  ASSERT_EQ(spoofguard_start(y0, 2, prior), SPOOFGUARD_OK);
  const spoofguard_tick_result refused = spoofguard_tick(y0, 1, nullptr);
  EXPECT_EQ(refused.follower, SPOOFGUARD_INVALID_PARAMETERS);
  EXPECT_EQ(refused.observer, SPOOFGUARD_INVALID_PARAMETERS);
  EXPECT_EQ(refused.v, 0.0f);
  float untouched[4] = {-7, -7, -7, -7};
  EXPECT_EQ(spoofguard_estimate(untouched, 2), SPOOFGUARD_INVALID_PARAMETERS);
  EXPECT_EQ(spoofguard_attack_estimate(untouched, 3), SPOOFGUARD_INVALID_PARAMETERS);
  EXPECT_EQ(spoofguard_estimate(nullptr, 3), SPOOFGUARD_INVALID_PARAMETERS);
  for (float v : untouched) EXPECT_EQ(v, -7.0f);
  float estimate[3];
  ASSERT_EQ(spoofguard_estimate(estimate, 3), SPOOFGUARD_OK);
  EXPECT_EQ(estimate[0], 1.0f);  // x^_0 = prior + C^+ (y_0 - C prior) = the measured position
  EXPECT_EQ(estimate[1], 2.0f);
}

TEST(CApi, ANewPathNeedsANewStartAndABadPathIsRefused) {
  const float y0[2] = {1, 2};
  const float prior[3] = {1, 2, 0};
  ASSERT_EQ(spoofguard_set_path(kSquare.data(), 4, 1), SPOOFGUARD_OK);
  ASSERT_EQ(spoofguard_start(y0, 2, prior), SPOOFGUARD_OK);
  ASSERT_EQ(spoofguard_tick(y0, 2, nullptr).follower, SPOOFGUARD_OK);
  ASSERT_EQ(spoofguard_set_path(kSquare.data(), 4, 0), SPOOFGUARD_OK);
  const spoofguard_tick_result unstarted = spoofguard_tick(y0, 2, nullptr);
  EXPECT_EQ(unstarted.follower, SPOOFGUARD_NOT_INITIALIZED);
  EXPECT_EQ(unstarted.v, 0.0f);
  float estimate[3];
  EXPECT_EQ(spoofguard_estimate(estimate, 3), SPOOFGUARD_NOT_INITIALIZED);

  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float with_nan[4] = {0, 0, nan, 1};
  const float one_point_twice[4] = {3, 3, 3, 3};
  const std::vector<float> too_many(2 * (kPathCapacity + 1), 1.0f);
  EXPECT_EQ(spoofguard_set_path(with_nan, 2, 0), SPOOFGUARD_INVALID_PARAMETERS);
  EXPECT_EQ(spoofguard_set_path(one_point_twice, 2, 0), SPOOFGUARD_INVALID_PARAMETERS);  // zero length
  EXPECT_EQ(spoofguard_set_path(kSquare.data(), 1, 0), SPOOFGUARD_INVALID_PARAMETERS);
  EXPECT_EQ(spoofguard_set_path(too_many.data(), kPathCapacity + 1, 0), SPOOFGUARD_INVALID_PARAMETERS);
  EXPECT_EQ(spoofguard_set_path(nullptr, 4, 0), SPOOFGUARD_INVALID_PARAMETERS);
  // no path (the refused ones emptied it): start is refused and the ticks stay stops, never the
  // follower's minimum-speed crawl on an unusable path
  EXPECT_EQ(spoofguard_start(y0, 2, prior), SPOOFGUARD_INVALID_PARAMETERS);
  const spoofguard_tick_result pathless = spoofguard_tick(y0, 2, nullptr);
  EXPECT_EQ(pathless.follower, SPOOFGUARD_NOT_INITIALIZED);
  EXPECT_EQ(pathless.v, 0.0f);
  EXPECT_EQ(pathless.delta, 0.0f);
}

TEST(CApi, ANonFiniteStartIsRefusedAndANullMeasurementIsAStop) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float y0[2] = {1, 2};
  const float prior[3] = {1, 2, 0};
  const float y0_nan[2] = {1, nan};
  const float prior_nan[3] = {1, 2, nan};
  ASSERT_EQ(spoofguard_set_path(kSquare.data(), 4, 1), SPOOFGUARD_OK);
  EXPECT_EQ(spoofguard_start(y0_nan, 2, prior), SPOOFGUARD_MEASUREMENT_NOT_FINITE);
  EXPECT_EQ(spoofguard_start(y0, 2, prior_nan), SPOOFGUARD_INPUT_NOT_FINITE);
  float estimate[3];
  EXPECT_EQ(spoofguard_estimate(estimate, 3), SPOOFGUARD_NOT_INITIALIZED) << "refused starts start nothing";
  EXPECT_EQ(spoofguard_tick(y0, 2, nullptr).follower, SPOOFGUARD_NOT_INITIALIZED);
  ASSERT_EQ(spoofguard_start(y0, 2, prior), SPOOFGUARD_OK);
  const spoofguard_tick_result no_measurement = spoofguard_tick(nullptr, 2, nullptr);
  EXPECT_EQ(no_measurement.follower, SPOOFGUARD_INVALID_PARAMETERS);
  EXPECT_EQ(no_measurement.observer, SPOOFGUARD_INVALID_PARAMETERS);
  EXPECT_EQ(no_measurement.v, 0.0f);
  EXPECT_EQ(no_measurement.delta, 0.0f);
}

TEST(CApi, StatusNamesAreTheRuntimes) {
  for (int s = 0; s <= SPOOFGUARD_MEASUREMENT_PARTIAL; ++s) {
    EXPECT_STREQ(spoofguard_status_name(static_cast<spoofguard_status>(s)),
                 rt::to_string(static_cast<rt::StepStatus>(s)));
  }
  EXPECT_STREQ(spoofguard_status_name(SPOOFGUARD_MEASUREMENT_NOT_FINITE), "measurement_not_finite");
  EXPECT_STREQ(spoofguard_status_name(SPOOFGUARD_MEASUREMENT_PARTIAL), "measurement_partial");
  EXPECT_STREQ(spoofguard_status_name(SPOOFGUARD_MEASUREMENT_PARTIAL + 1), "unknown");
  EXPECT_STREQ(spoofguard_status_name(200), "unknown");
}

}  // namespace
