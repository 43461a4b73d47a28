// CarLikeDynamics against hand-computed values of (4)-(6) (errata: v / l).
#include "spoofguard/runtime/car_like.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <type_traits>

namespace {

using spoofguard::runtime::CarLikeDynamics;

template <typename T>
class CarLikeTest : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(CarLikeTest, Scalars);

template <typename T>
T tol() {
  return std::is_same_v<T, float> ? T(1e-6) : T(1e-14);
}

TYPED_TEST(CarLikeTest, StraightLineAlongX) {
  using T = TypeParam;
  const CarLikeDynamics<T> car(T(0.05), T(3));
  const auto x1 = car.step({T(1), T(2), T(0)}, {T(2), T(0)});
  // dt v = 0.1 along x, no turn
  EXPECT_NEAR(x1[0], T(1.1), tol<T>());
  EXPECT_NEAR(x1[1], T(2), tol<T>());
  EXPECT_EQ(x1[2], T(0));
}

TYPED_TEST(CarLikeTest, StraightLineAlongDiagonalHeading) {
  using T = TypeParam;
  const CarLikeDynamics<T> car(T(0.5), T(2));
  // heading 60 degrees: cos = 1/2, sin = sqrt(3)/2; dt v = 0.5 * 4 = 2
  const T phi = T(3.14159265358979323846 / 3);
  const auto f = car.f({T(0), T(0), phi}, {T(4), T(0)});
  EXPECT_NEAR(f[0], T(1), tol<T>());
  EXPECT_NEAR(f[1], std::sqrt(T(3)), 4 * tol<T>());
  EXPECT_EQ(f[2], T(0));
}

TYPED_TEST(CarLikeTest, TurningUsesVOverWheelbase) {
  using T = TypeParam;
  const CarLikeDynamics<T> car(T(0.1), T(3));
  // delta = pi/4: tan = 1; phi rate = v / l = 6 / 3 = 2 rad/s -> dphi = 0.2 (v / t of the print
  // would give a different number)
  const T pi = T(3.14159265358979323846);
  const auto x1 = car.step({T(0), T(0), pi / 2}, {T(6), pi / 4});
  EXPECT_NEAR(x1[0], T(0), tol<T>());  // cos(pi/2) = 0
  EXPECT_NEAR(x1[1], T(0.6), tol<T>());
  EXPECT_NEAR(x1[2], pi / 2 + T(0.2), 4 * tol<T>());
}

TYPED_TEST(CarLikeTest, RightTurnAndReverseSign) {
  using T = TypeParam;
  const CarLikeDynamics<T> car(T(0.05), T(3));
  // delta = -atan(0.5): tan = -0.5; dphi = 0.05 * 2 / 3 * (-0.5) = -1/60; heading pi: x decreases
  const T pi = T(3.14159265358979323846);
  const auto x1 = car.step({T(10), T(-1), pi}, {T(2), -std::atan(T(0.5))});
  EXPECT_NEAR(x1[0], T(9.9), 10 * tol<T>());
  EXPECT_NEAR(x1[1], T(-1), tol<T>());
  EXPECT_NEAR(x1[2], pi - T(1) / T(60), 4 * tol<T>());
}

TYPED_TEST(CarLikeTest, ConstantSteeringTracesCircleOfRadiusLOverTanDelta) {
  using T = TypeParam;
  // Many small steps of (4)-(6) approach the circle of radius R = l / tan(delta) (from (1)).
  const T l = T(3);
  const T delta = T(0.3);
  const T R = l / std::tan(delta);
  const T dt = T(1e-4);
  const CarLikeDynamics<T> car(dt, l);
  typename CarLikeDynamics<T>::State x{T(0), T(0), T(0)};
  for (int k = 0; k < 20000; ++k) x = car.step(x, {T(1), delta});  // 2 m of arc
  // centre of the circle is (0, R)
  const T r = std::hypot(x[0], x[1] - R);
  EXPECT_NEAR(r, R, (std::is_same_v<T, float> ? T(2e-2) : T(1e-3)));
  EXPECT_NEAR(x[2], T(2) / R, (std::is_same_v<T, float> ? T(1e-3) : T(1e-6)));
}

}  // namespace
