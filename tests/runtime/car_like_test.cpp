// CarLikeDynamics against hand-computed values of (4)-(6) (errata: v / l).
#include "spoofguard/runtime/car_like.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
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

// The Jacobian of step() against central differences of step() itself (an independent route: the
// Jacobian's closed form is not used to build the reference).
TEST(CarLikeJacobian, MatchesCentralDifferencesOfStep) {
  const CarLikeDynamics<double> car(0.05, 3.0);
  const CarLikeDynamics<double>::Input u{1.7, -0.4};
  for (const double phi : {-2.9, -0.3, 0.0, 0.8, 1.5707963267948966, 3.0}) {
    const CarLikeDynamics<double>::State x{2.0, -1.0, phi};
    const auto J = car.jacobian(x, u);
    const double h = 1e-6;
    for (std::size_t j = 0; j < 3; ++j) {
      auto plus = x, minus = x;
      plus[j] += h;
      minus[j] -= h;
      const auto a = car.step(plus, u), b = car.step(minus, u);
      for (std::size_t i = 0; i < 3; ++i) {
        // central differences of smooth terms of size dt v = 0.085: error O(h^2) plus rounding 1e-16 / h
        EXPECT_NEAR(J[i][j], (a[i] - b[i]) / (2 * h), 1e-9) << "phi " << phi << " d" << i << "/d" << j;
      }
    }
  }
}

TEST(CarLikeJacobian, OnlyTheHeadingColumnMovesAndSteeringDoesNotEnter) {
  const CarLikeDynamics<double> car(0.1, 2.5);
  const auto J = car.jacobian({5.0, 7.0, 0.6}, {2.0, 0.5});
  const auto J_other_steering = car.jacobian({-3.0, 1.0, 0.6}, {2.0, -0.2});
  for (std::size_t i = 0; i < 3; ++i) {
    for (std::size_t j = 0; j < 2; ++j) EXPECT_EQ(J[i][j], i == j ? 1.0 : 0.0);
    EXPECT_EQ(J[i][2], J_other_steering[i][2]);  // the heading column depends on phi and v only
  }
  EXPECT_EQ(J[2][2], 1.0);
}

}  // namespace
