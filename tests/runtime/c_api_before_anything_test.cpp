// The C API before any spoofguard_set_path or spoofguard_start: its own executable, so that no
// other test has constructed the loop behind it (the one static of SPOOFGUARD_DEFINE_C_API). Every
// call must answer from the never-constructed state: ticks are stops, nothing is initialized.
#include <gtest/gtest.h>

#include "car_like_paper_gains.hpp"
#include "spoofguard/runtime/c_api_loop.hpp"

namespace paper = spoofguard::gains::car_like_paper;
SPOOFGUARD_DEFINE_C_API(paper, 8)

namespace {

TEST(CApiBeforeAnything, TicksAreStopsAndNothingIsInitialized) {
  const float y[2] = {1, 2};
  const float odometry[2] = {1, 0};
  for (const float* odo : {static_cast<const float*>(nullptr), odometry}) {
    const spoofguard_tick_result tick = spoofguard_tick(y, 2, odo);
    EXPECT_EQ(tick.follower, SPOOFGUARD_NOT_INITIALIZED);
    EXPECT_EQ(tick.observer, SPOOFGUARD_NOT_INITIALIZED);
    EXPECT_EQ(tick.v, 0.0f);
    EXPECT_EQ(tick.delta, 0.0f);
    EXPECT_EQ(tick.alarm, 0);
  }
  float untouched[3] = {-7, -7, -7};
  EXPECT_EQ(spoofguard_estimate(untouched, 3), SPOOFGUARD_NOT_INITIALIZED);
  EXPECT_EQ(spoofguard_attack_estimate(untouched, 2), SPOOFGUARD_NOT_INITIALIZED);
  for (float v : untouched) EXPECT_EQ(v, -7.0f);
  EXPECT_EQ(spoofguard_alarm(), 0);
  // and start, with no path ever loaded, is refused
  const float prior[3] = {1, 2, 0};
  EXPECT_EQ(spoofguard_start(y, 2, prior), SPOOFGUARD_INVALID_PARAMETERS);
  EXPECT_EQ(spoofguard_tick(y, 2, nullptr).v, 0.0f);
}

}  // namespace
