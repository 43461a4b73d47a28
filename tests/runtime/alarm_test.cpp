// AttackAlarm: consecutive-step raise, hysteresis clear, Euclidean norm, non-finite input.
#include "spoofguard/runtime/alarm.hpp"

#include <gtest/gtest.h>

#include <array>
#include <limits>
#include <type_traits>

namespace {

namespace rt = spoofguard::runtime;

template <typename T>
class AlarmTest : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(AlarmTest, Scalars);

TYPED_TEST(AlarmTest, RaisesAfterOnStepsConsecutiveSteps) {
  using T = TypeParam;
  const rt::AlarmParameters<T> alarm_parameters{T(1), T(0.5), 3, 2};
  rt::AttackAlarm<T> alarm(alarm_parameters);
  EXPECT_FALSE(alarm.update_norm(T(2)));
  EXPECT_FALSE(alarm.update_norm(T(2)));
  EXPECT_FALSE(alarm.update_norm(T(0.9)));  // interruption restarts the count
  EXPECT_FALSE(alarm.update_norm(T(2)));
  EXPECT_FALSE(alarm.update_norm(T(2)));
  EXPECT_TRUE(alarm.update_norm(T(2)));     // third consecutive
  EXPECT_TRUE(alarm.raised());
}

TYPED_TEST(AlarmTest, ThresholdIsStrict) {
  using T = TypeParam;
  const rt::AlarmParameters<T> alarm_parameters{T(1), T(0.5), 1, 1};
  rt::AttackAlarm<T> alarm(alarm_parameters);
  EXPECT_FALSE(alarm.update_norm(T(1)));
  EXPECT_TRUE(alarm.update_norm(T(1.0001)));
  EXPECT_TRUE(alarm.update_norm(T(0.5)));  // not below clear_threshold
  EXPECT_FALSE(alarm.update_norm(T(0.4999)));
}

TYPED_TEST(AlarmTest, ClearsWithHysteresis) {
  using T = TypeParam;
  const rt::AlarmParameters<T> alarm_parameters{T(1), T(0.5), 1, 3};
  rt::AttackAlarm<T> alarm(alarm_parameters);
  ASSERT_TRUE(alarm.update_norm(T(5)));
  // between the thresholds: stays raised however long
  for (int i = 0; i < 10; ++i) EXPECT_TRUE(alarm.update_norm(T(0.7)));
  EXPECT_TRUE(alarm.update_norm(T(0.1)));
  EXPECT_TRUE(alarm.update_norm(T(0.1)));
  EXPECT_TRUE(alarm.update_norm(T(0.7)));  // interruption restarts the clear count
  EXPECT_TRUE(alarm.update_norm(T(0.1)));
  EXPECT_TRUE(alarm.update_norm(T(0.1)));
  EXPECT_FALSE(alarm.update_norm(T(0.1)));  // third consecutive below 0.5
  // and once cleared, 0.7 does not raise it again
  for (int i = 0; i < 10; ++i) EXPECT_FALSE(alarm.update_norm(T(0.7)));
}

TYPED_TEST(AlarmTest, UsesEuclideanNorm) {
  using T = TypeParam;
  const rt::AlarmParameters<T> alarm_parameters{T(4.9), T(1), 1, 1};
  rt::AttackAlarm<T> alarm(alarm_parameters);
  EXPECT_TRUE(alarm.update(std::array<T, 2>{T(3), T(-4)}));  // |.| = 5 > 4.9 (max-norm 4 would not)
  const rt::AlarmParameters<T> a2_parameters{T(5.1), T(1), 1, 1};
  rt::AttackAlarm<T> a2(a2_parameters);
  EXPECT_FALSE(a2.update(std::array<T, 2>{T(3), T(4)}));  // 5 < 5.1 (1-norm 7 would)
  const T big = std::numeric_limits<T>::max() / T(2);
  EXPECT_TRUE(a2.update(std::array<T, 3>{big, big, T(0)}));  // overflowing sum of squares still counts
}

TYPED_TEST(AlarmTest, NonFiniteInputChangesNothing) {
  using T = TypeParam;
  const T nan = std::numeric_limits<T>::quiet_NaN();
  const T inf = std::numeric_limits<T>::infinity();
  const rt::AlarmParameters<T> alarm_parameters{T(1), T(0.5), 2, 2};
  rt::AttackAlarm<T> alarm(alarm_parameters);
  EXPECT_FALSE(alarm.update_norm(T(2)));
  EXPECT_EQ(alarm.pending_steps(), 1);
  EXPECT_FALSE(alarm.update_norm(nan));
  EXPECT_FALSE(alarm.update(std::array<T, 2>{inf, T(0)}));
  EXPECT_EQ(alarm.pending_steps(), 1);  // count kept, not restarted, not advanced
  EXPECT_TRUE(alarm.update_norm(T(2)));
  EXPECT_TRUE(alarm.update_norm(nan));
  EXPECT_TRUE(alarm.update(std::array<T, 2>{nan, nan}));
  EXPECT_TRUE(alarm.raised());
  alarm.reset();
  EXPECT_FALSE(alarm.raised());
  EXPECT_EQ(alarm.pending_steps(), 0);
}

// The alarm refers to its parameters (in flash in firmware): a temporary would dangle.
static_assert(!std::is_constructible_v<rt::AttackAlarm<double>, rt::AlarmParameters<double>&&>);
static_assert(std::is_constructible_v<rt::AttackAlarm<double>, const rt::AlarmParameters<double>&>);

TYPED_TEST(AlarmTest, ReadsItsParametersWhereTheyAre) {
  using T = TypeParam;
  rt::AlarmParameters<T> parameters{T(1), T(0.5), 1, 1};
  rt::AttackAlarm<T> alarm(parameters);
  EXPECT_EQ(&alarm.parameters(), &parameters);  // referred to, not copied
}

TYPED_TEST(AlarmTest, NonPositiveStepCountsMeanOne) {
  using T = TypeParam;
  const rt::AlarmParameters<T> alarm_parameters{T(1), T(0.5), 0, -3};
  rt::AttackAlarm<T> alarm(alarm_parameters);
  EXPECT_TRUE(alarm.update_norm(T(2)));
  EXPECT_FALSE(alarm.update_norm(T(0.1)));
}

}  // namespace
