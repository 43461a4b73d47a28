// The paper's generated header instantiated for float (a separate translation unit: the header is
// included by several TUs of one program without ODR trouble, and compiles with -Werror for float).
#include <gtest/gtest.h>

#include <type_traits>

#include "car_like_paper_gains.hpp"

namespace paper = spoofguard::gains::car_like_paper;

static_assert(std::is_same_v<paper::GainsType<float>, spoofguard::runtime::Gains<float, 3, 2, 2>>);
static_assert(sizeof(paper::kGains<float>.A) == 9 * sizeof(float));
static_assert(sizeof(paper::kGains<float>.C) == 6 * sizeof(float));
static_assert(sizeof(paper::kGains<float>.Phi) == 4 * sizeof(float));
static_assert(sizeof(paper::kGains<float>.A_ft) == 4 * sizeof(float));
static_assert(sizeof(paper::kGains<float>.correction_gain) == 10 * sizeof(float));
static_assert(sizeof(paper::kGains<float>.attack_gain) == 10 * sizeof(float));
static_assert(paper::kGains<float>.dt > 0.0f && paper::kGains<float>.alarm.off_steps == 20);

namespace {

// Every float value is the double literal rounded once to float (C++ semantics of a double
// literal converted in list-initialization).
TEST(PaperHeaderFloat, ValuesAreTheDoublesRoundedToFloat) {
  const auto& f = paper::kGains<float>;
  const auto& d = paper::kGains<double>;
  EXPECT_EQ(f.dt, static_cast<float>(d.dt));
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) EXPECT_EQ(f.A[i][j], static_cast<float>(d.A[i][j]));
    for (int j = 0; j < 2; ++j) {
      EXPECT_EQ(f.initial_state_map[i][j], static_cast<float>(d.initial_state_map[i][j]));
    }
  }
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 2; ++j) {
      EXPECT_EQ(f.correction_gain[i][j], static_cast<float>(d.correction_gain[i][j]));
      EXPECT_EQ(f.attack_gain[j][i], static_cast<float>(d.attack_gain[j][i]));
    }
  }
  EXPECT_EQ(f.vehicle.delta_max, static_cast<float>(d.vehicle.delta_max));
  EXPECT_EQ(f.alarm.threshold, static_cast<float>(d.alarm.threshold));
  EXPECT_NEAR(f.attack_gain[0][3], 0.5f * 2.0f / 0.35f, 1e-6f);
}

}  // namespace
