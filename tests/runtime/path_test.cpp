// Path and PathTracker: signed d (left positive), psi wrap, incremental window search against a
// brute-force projection written here, path end (open / closed), degenerate segments, size, and
// the bounded re-acquisition of a vehicle pushed far from the segment it tracks.
#include "spoofguard/runtime/path.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <type_traits>
#include <vector>

#include "spoofguard/runtime/car_like.hpp"
#include "spoofguard/runtime/follower.hpp"
#include "spoofguard/runtime/controller.hpp"

namespace {

namespace rt = spoofguard::runtime;
constexpr double kPi = 3.14159265358979323846;

template <typename T>
class PathTest : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(PathTest, Scalars);

template <typename T>
double tol() {
  return std::is_same_v<T, float> ? 2e-4 : 1e-9;
}

TYPED_TEST(PathTest, WrapAngleRange) {
  using T = TypeParam;
  const T pi = static_cast<T>(kPi);
  EXPECT_EQ(rt::wrap_angle(T(0.5)), T(0.5));
  EXPECT_EQ(rt::wrap_angle(pi), pi);
  EXPECT_EQ(rt::wrap_angle(-pi), pi);  // (-pi, pi]: -pi maps to +pi
  EXPECT_NEAR(rt::wrap_angle(T(2 * kPi + 0.5)), T(0.5), 1e-5);
  EXPECT_NEAR(rt::wrap_angle(T(-2 * kPi - 0.5)), T(-0.5), 1e-5);
  EXPECT_NEAR(rt::wrap_angle(T(3 * kPi)), pi, 1e-5);
  EXPECT_NEAR(std::fabs(rt::wrap_angle(T(-3 * kPi))), kPi, 1e-5);
  std::mt19937 gen(3);
  std::uniform_real_distribution<double> u(-1e4, 1e4);
  for (int i = 0; i < 10000; ++i) {
    const T a = static_cast<T>(u(gen));
    const T w = rt::wrap_angle(a);
    ASSERT_GT(w, -pi);
    ASSERT_LE(w, pi);
    // same direction: independent check through sin and cos in long double
    const long double la = a, lw = w;
    ASSERT_NEAR(static_cast<double>(std::cos(la) - std::cos(lw)), 0.0, (std::is_same_v<T, float> ? 1e-3 : 1e-9));
    ASSERT_NEAR(static_cast<double>(std::sin(la) - std::sin(lw)), 0.0, (std::is_same_v<T, float> ? 1e-3 : 1e-9));
  }
  EXPECT_TRUE(std::isnan(rt::wrap_angle(std::numeric_limits<T>::quiet_NaN())));
}

TYPED_TEST(PathTest, SignedDistanceIsPositiveLeft) {
  using T = TypeParam;
  rt::Path<T, 8> east;
  east.push_back(T(0), T(0));
  east.push_back(T(10), T(0));
  rt::PathTracker<T, 8> te(east);
  rt::PathProjection<T> p;
  ASSERT_EQ(te.project(T(5), T(1.5), T(0), p), rt::StepStatus::kOk);
  EXPECT_NEAR(p.d, 1.5, tol<T>());  // north of an eastward path is its left
  EXPECT_NEAR(p.phi_p, 0.0, tol<T>());
  EXPECT_NEAR(p.s, 5.0, tol<T>());
  EXPECT_NEAR(p.x_p, 5.0, tol<T>());
  EXPECT_NEAR(p.y_p, 0.0, tol<T>());
  ASSERT_EQ(te.project(T(5), T(-2), T(0), p), rt::StepStatus::kOk);
  EXPECT_NEAR(p.d, -2.0, tol<T>());

  rt::Path<T, 8> west;
  west.push_back(T(10), T(0));
  west.push_back(T(0), T(0));
  rt::PathTracker<T, 8> tw(west);
  ASSERT_EQ(tw.project(T(5), T(1.5), T(kPi), p), rt::StepStatus::kOk);
  EXPECT_NEAR(p.d, -1.5, tol<T>());  // north of a westward path is its right
  EXPECT_NEAR(p.phi_p, kPi, tol<T>());  // +pi, not -pi
  EXPECT_NEAR(p.psi, 0.0, tol<T>());

  rt::Path<T, 8> north;
  north.push_back(T(0), T(0));
  north.push_back(T(0), T(10));
  rt::PathTracker<T, 8> tn(north);
  ASSERT_EQ(tn.project(T(-1), T(3), T(kPi / 2), p), rt::StepStatus::kOk);
  EXPECT_NEAR(p.d, 1.0, tol<T>());  // west of a northward path is its left
  EXPECT_NEAR(p.phi_p, kPi / 2, tol<T>());
}

TYPED_TEST(PathTest, SignedDistanceBeyondAVertexKeepsSide) {
  using T = TypeParam;
  // a left turn at (10, 0) towards north; the outside of the corner is south-east, i.e. right
  rt::Path<T, 8> path;
  path.push_back(T(0), T(0));
  path.push_back(T(10), T(0));
  path.push_back(T(10), T(10));
  rt::PathTracker<T, 8> t(path);
  rt::PathProjection<T> p;
  ASSERT_EQ(t.project(T(11), T(-1), T(0), p), rt::StepStatus::kOk);
  EXPECT_NEAR(p.d, -std::sqrt(2.0), tol<T>());
  EXPECT_NEAR(p.x_p, 10.0, tol<T>());
  EXPECT_NEAR(p.y_p, 0.0, tol<T>());
  ASSERT_EQ(t.project(T(9), T(5), T(kPi / 2), p), rt::StepStatus::kOk);
  EXPECT_NEAR(p.d, 1.0, tol<T>());
  EXPECT_EQ(p.segment, 1u);
}

TYPED_TEST(PathTest, PsiWrapsAtPlusMinusPi) {
  using T = TypeParam;
  rt::Path<T, 8> west;
  west.push_back(T(10), T(0));
  west.push_back(T(0), T(0));  // phi_p = pi
  rt::PathTracker<T, 8> t(west);
  rt::PathProjection<T> p;
  t.project(T(5), T(0), T(-kPi + 0.1), p);
  EXPECT_NEAR(p.psi, 0.1, 1e-5);  // -pi + 0.1 - pi = -2 pi + 0.1 -> 0.1
  t.project(T(5), T(0), T(kPi - 0.1), p);
  EXPECT_NEAR(p.psi, -0.1, 1e-5);
  t.project(T(5), T(0), T(0), p);  // opposite direction: psi = -pi -> +pi
  EXPECT_NEAR(p.psi, kPi, 1e-5);
  EXPECT_GT(p.psi, T(0));
  t.project(T(5), T(0), T(7 * kPi + 0.2), p);  // unwrapped vehicle heading
  EXPECT_NEAR(p.psi, 0.2, 1e-4);
}

// ---------- brute force, independent of the runtime ----------

struct Brute {
  double dist = 0;
  double heading = 0;
  double second = std::numeric_limits<double>::infinity();  // best distance with a different heading
  std::size_t index = 0;
};

// over all proper (non-zero-length) segments of the raw waypoint list
Brute brute_force(const std::vector<double>& xs, const std::vector<double>& ys, bool closed, double px, double py) {
  const std::size_t n = xs.size();
  const std::size_t segs = closed ? n : n - 1;
  Brute b;
  b.dist = std::numeric_limits<double>::infinity();
  std::vector<std::pair<double, double>> all;  // (dist, heading)
  for (std::size_t i = 0; i < segs; ++i) {
    const std::size_t j = (i + 1) % n;
    const double ax = xs[i], ay = ys[i], dx = xs[j] - ax, dy = ys[j] - ay;
    const double len2 = dx * dx + dy * dy;
    if (len2 == 0) continue;
    double t = ((px - ax) * dx + (py - ay) * dy) / len2;
    t = std::max(0.0, std::min(1.0, t));
    const double ex = px - (ax + t * dx), ey = py - (ay + t * dy);
    const double dist = std::sqrt(ex * ex + ey * ey);
    all.emplace_back(dist, std::atan2(dy, dx));
    if (dist < b.dist) {
      b.dist = dist;
      b.heading = all.back().second;
      b.index = i;
    }
  }
  for (const auto& [dist, h] : all) {
    if (std::fabs(std::remainder(h - b.heading, 2 * kPi)) > 1e-9) b.second = std::min(b.second, dist);
  }
  return b;
}

double angle_diff(double a, double b) { return std::fabs(std::remainder(a - b, 2 * kPi)); }

// Random smooth-ish open polyline (x monotone: heading in [-1, 1], turn per segment <= 0.15 rad,
// segment length in [0.3, 2], 5 % repeated waypoints) and a point moving along it with a slowly
// varying lateral offset (|offset| <= 0.5 m, less than the smallest turn radius, 2 m).
template <typename T, std::size_t Cap>
void random_open_path_run(std::mt19937& gen, rt::Path<T, Cap>& path, std::vector<double>& xs, std::vector<double>& ys,
                          std::size_t n_points) {
  std::uniform_real_distribution<double> u01(0, 1), turn(-0.15, 0.15), len(0.3, 2.0);
  double x = 0, y = 0, h = 0;
  path.clear();
  xs.clear();
  ys.clear();
  while (xs.size() < n_points) {
    // store the waypoint as the Scalar sees it, so the brute force projects onto the same polyline
    const T xt = static_cast<T>(x), yt = static_cast<T>(y);
    ASSERT_TRUE(path.push_back(xt, yt));
    xs.push_back(xt);
    ys.push_back(yt);
    if (u01(gen) < 0.05 && xs.size() < n_points) {  // repeated waypoint: degenerate segment
      ASSERT_TRUE(path.push_back(xt, yt));
      xs.push_back(xt);
      ys.push_back(yt);
    }
    h = std::max(-1.0, std::min(1.0, h + turn(gen)));
    const double l = len(gen);
    x += l * std::cos(h);
    y += l * std::sin(h);
  }
}

TYPED_TEST(PathTest, WindowSearchEqualsBruteForceOnRandomOpenPaths) {
  using T = TypeParam;
  std::mt19937 gen(12345);
  auto path = std::make_unique<rt::Path<T, 3000>>();
  std::vector<double> xs, ys;
  std::uniform_real_distribution<double> u01(0, 1), adv(0.0, 1.5), doff(-0.05, 0.05);
  int checked = 0, unique_checked = 0;
  for (int run = 0; run < 12; ++run) {
    random_open_path_run<T>(gen, *path, xs, ys, 200 + static_cast<std::size_t>(run) * 200);
    rt::PathTracker<T, 3000> tracker(*path);
    // walk along the waypoint chain: a point at parameter (segment i, fraction f) plus an offset
    double along = 0, offset = 0;
    const double total = static_cast<double>(xs.size() - 1);
    while (along < total - 1e-9) {
      along = std::min(total, along + adv(gen));
      offset = std::max(-0.5, std::min(0.5, offset + doff(gen) * 4));
      const std::size_t i = std::min(static_cast<std::size_t>(along), xs.size() - 2);
      const double f = along - static_cast<double>(i);
      double dx = xs[i + 1] - xs[i], dy = ys[i + 1] - ys[i];
      double l = std::hypot(dx, dy);
      if (l == 0) {  // on a repeated waypoint: use the next segment's normal
        const std::size_t k = std::min(i + 2, xs.size() - 1);
        dx = xs[k] - xs[i];
        dy = ys[k] - ys[i];
        l = std::hypot(dx, dy);
      }
      const double px = xs[i] + f * (xs[i + 1] - xs[i]) - offset * dy / l;
      const double py = ys[i] + f * (ys[i + 1] - ys[i]) + offset * dx / l;
      const double phi = std::atan2(dy, dx) + 0.3 * (u01(gen) - 0.5);
      rt::PathProjection<T> p;
      ASSERT_EQ(tracker.project(static_cast<T>(px), static_cast<T>(py), static_cast<T>(phi), p), rt::StepStatus::kOk);
      const Brute b = brute_force(xs, ys, false, static_cast<T>(px), static_cast<T>(py));
      ASSERT_NEAR(std::fabs(static_cast<double>(p.d)), b.dist, tol<T>() * 10) << "run " << run << " along " << along;
      // the tracker's segment is a minimizer: its own distance (brute-force formula) is the minimum
      const Brute own = brute_force({xs[p.segment], xs[p.segment + 1]}, {ys[p.segment], ys[p.segment + 1]}, false,
                                    static_cast<T>(px), static_cast<T>(py));
      ASSERT_NEAR(own.dist, b.dist, tol<T>() * 10);
      if (b.second - b.dist > 1e-6) {  // unique minimizer (by heading): phi_p must match it
        ASSERT_LT(angle_diff(p.phi_p, b.heading), tol<T>() * 10) << "run " << run << " along " << along;
        ++unique_checked;
      }
      ASSERT_LT(angle_diff(p.psi, phi - p.phi_p), tol<T>() * 10);
      ++checked;
    }
  }
  EXPECT_GT(checked, 5000);
  EXPECT_GT(unique_checked, checked / 2);
}

TYPED_TEST(PathTest, WindowSearchEqualsBruteForceOnRandomClosedPath) {
  using T = TypeParam;
  std::mt19937 gen(99);
  std::uniform_real_distribution<double> u01(0, 1), noise(-0.3, 0.3), doff(-0.2, 0.2);
  rt::Path<T, 600> path(true);
  std::vector<double> xs, ys;
  const int n = 500;
  for (int i = 0; i < n; ++i) {  // noisy ellipse, 2 laps are walked below
    const double a = 2 * kPi * i / n;
    const double r = 40 + noise(gen);
    const T x = static_cast<T>(r * std::cos(a) * 1.5), y = static_cast<T>(r * std::sin(a));
    ASSERT_TRUE(path.push_back(x, y));
    xs.push_back(x);
    ys.push_back(y);
  }
  ASSERT_EQ(path.segment_count(), static_cast<std::size_t>(n));
  rt::PathTracker<T, 600> tracker(path);
  double prev_s = -1;
  int wraps = 0;
  for (int k = 0; k < 4 * n; ++k) {
    const double a = 2 * kPi * (k * 0.5 + u01(gen) * 0.3) / n;
    const double r = 40 + doff(gen);
    const double px = r * std::cos(a) * 1.5, py = r * std::sin(a);
    rt::PathProjection<T> p;
    ASSERT_EQ(tracker.project(static_cast<T>(px), static_cast<T>(py), T(0), p), rt::StepStatus::kOk);
    EXPECT_FALSE(p.at_end);
    const Brute b = brute_force(xs, ys, true, static_cast<T>(px), static_cast<T>(py));
    ASSERT_NEAR(std::fabs(static_cast<double>(p.d)), b.dist, tol<T>() * 100) << k;
    if (b.second - b.dist > 1e-6) {
      ASSERT_LT(angle_diff(p.phi_p, b.heading), tol<T>() * 10) << k;
    }
    if (p.s < prev_s - 100) ++wraps;
    prev_s = p.s;
    ASSERT_GE(p.s, T(0));
    ASSERT_LE(p.s, path.length());
  }
  EXPECT_EQ(wraps, 1);  // two laps: s went back to ~0 once
}

TYPED_TEST(PathTest, OpenPathReportsEnd) {
  using T = TypeParam;
  rt::Path<T, 8> path;
  path.push_back(T(0), T(0));
  path.push_back(T(10), T(0));
  path.push_back(T(20), T(0));
  rt::PathTracker<T, 8> t(path);
  rt::PathProjection<T> p;
  t.project(T(19.9), T(0.5), T(0), p);
  EXPECT_FALSE(p.at_end);
  EXPECT_NEAR(p.s, 19.9, 1e-4);
  t.project(T(20.0), T(0.5), T(0), p);
  EXPECT_TRUE(p.at_end);
  EXPECT_NEAR(p.s, 20.0, 1e-5);
  t.project(T(23), T(0), T(0), p);
  EXPECT_TRUE(p.at_end);
  EXPECT_NEAR(p.s, 20.0, 1e-5);
  EXPECT_NEAR(p.d, 3.0, 1e-5);  // beyond the end, on the line: copysign(3, +0)
  // before the start is not the end
  t.reset();
  t.project(T(-3), T(0), T(0), p);
  EXPECT_FALSE(p.at_end);
  EXPECT_EQ(p.s, T(0));
}

TYPED_TEST(PathTest, OpenPathEndWithTrailingRepeatedWaypoint) {
  using T = TypeParam;
  rt::Path<T, 8> path;
  path.push_back(T(0), T(0));
  path.push_back(T(10), T(0));
  path.push_back(T(10), T(0));
  rt::PathTracker<T, 8> t(path);
  rt::PathProjection<T> p;
  t.project(T(9), T(1), T(0), p);
  EXPECT_FALSE(p.at_end);
  t.project(T(10.5), T(1), T(0), p);
  EXPECT_TRUE(p.at_end);
  EXPECT_NEAR(p.phi_p, 0.0, 1e-6);
}

TYPED_TEST(PathTest, ClosedPathWrapsAround) {
  using T = TypeParam;
  rt::Path<T, 8> square(true);
  square.push_back(T(0), T(0));
  square.push_back(T(10), T(0));
  square.push_back(T(10), T(10));
  square.push_back(T(0), T(10));
  EXPECT_EQ(square.segment_count(), 4u);
  EXPECT_NEAR(square.length(), 40.0, 1e-5);
  rt::PathTracker<T, 8> t(square);
  rt::PathProjection<T> p;
  t.project(T(0.5), T(9), T(-kPi / 2), p);  // on the closing segment, heading south
  EXPECT_EQ(p.segment, 3u);
  EXPECT_NEAR(p.phi_p, -kPi / 2, 1e-6);
  EXPECT_NEAR(p.d, 0.5, 1e-5);  // facing south, east is on the left
  EXPECT_FALSE(p.at_end);
  t.project(T(0.5), T(0.5), T(-kPi / 2), p);
  t.project(T(1), T(0.2), T(0), p);  // past the corner: back to segment 0
  EXPECT_EQ(p.segment, 0u);
  EXPECT_NEAR(p.s, 1.0, 1e-5);
  EXPECT_FALSE(p.at_end);
}

TYPED_TEST(PathTest, DegenerateSegmentsAreHandled) {
  using T = TypeParam;
  rt::Path<T, 16> path;
  for (auto [x, y] : {std::pair<T, T>{0, 0}, {0, 0}, {0, 0}, {5, 0}, {5, 0}, {5, 5}, {5, 5}}) path.push_back(x, y);
  ASSERT_TRUE(path.valid());
  for (std::size_t i = 0; i < path.segment_count(); ++i) {
    EXPECT_TRUE(std::isfinite(path.segment(i).ux) && std::isfinite(path.segment(i).heading)) << i;
  }
  EXPECT_NEAR(path.segment(0).heading, 0.0, 1e-6);  // leading repeats back-filled with the first heading
  EXPECT_NEAR(path.segment(3).heading, 0.0, 1e-6);  // inherits from the previous segment
  EXPECT_NEAR(path.segment(5).heading, kPi / 2, 1e-6);
  rt::PathTracker<T, 16> t(path);
  rt::PathProjection<T> p;
  ASSERT_EQ(t.project(T(-1), T(0.5), T(0), p), rt::StepStatus::kOk);  // before the repeated start
  EXPECT_TRUE(std::isfinite(p.d) && std::isfinite(p.psi));
  EXPECT_NEAR(p.phi_p, 0.0, 1e-6);
  ASSERT_EQ(t.project(T(6), T(-1), T(0), p), rt::StepStatus::kOk);  // outside the corner at a repeat
  EXPECT_NEAR(std::fabs(p.d), std::sqrt(2.0), 1e-5);
  EXPECT_LT(p.d, T(0));
  ASSERT_EQ(t.project(T(4), T(3), T(kPi / 2), p), rt::StepStatus::kOk);
  EXPECT_NEAR(p.phi_p, kPi / 2, 1e-6);
  EXPECT_NEAR(p.d, 1.0, 1e-5);

  rt::Path<T, 4> point;  // every waypoint equal: nothing to follow
  point.push_back(T(1), T(1));
  point.push_back(T(1), T(1));
  EXPECT_FALSE(point.valid());
  rt::PathTracker<T, 4> tp(point);
  EXPECT_EQ(tp.project(T(0), T(0), T(0), p), rt::StepStatus::kInvalidParameters);
  rt::Path<T, 4> one;
  one.push_back(T(1), T(1));
  rt::PathTracker<T, 4> t1(one);
  EXPECT_EQ(t1.project(T(0), T(0), T(0), p), rt::StepStatus::kInvalidParameters);
}

TYPED_TEST(PathTest, CapacityAndNonFiniteWaypoints) {
  using T = TypeParam;
  rt::Path<T, 3> path;
  EXPECT_FALSE(path.push_back(std::numeric_limits<T>::quiet_NaN(), T(0)));
  EXPECT_FALSE(path.push_back(T(0), std::numeric_limits<T>::infinity()));
  EXPECT_EQ(path.size(), 0u);
  EXPECT_TRUE(path.push_back(T(0), T(0)));
  EXPECT_TRUE(path.push_back(T(1), T(0)));
  EXPECT_TRUE(path.push_back(T(2), T(0)));
  EXPECT_FALSE(path.push_back(T(3), T(0)));
  EXPECT_EQ(path.size(), 3u);
  EXPECT_NEAR(path.length(), 2.0, 1e-6);
  rt::PathTracker<T, 3> t(path);
  rt::PathProjection<T> p;
  p.d = T(42);
  EXPECT_EQ(t.project(std::numeric_limits<T>::quiet_NaN(), T(0), T(0), p), rt::StepStatus::kInputNotFinite);
  EXPECT_EQ(p.d, T(42));  // untouched
  EXPECT_FALSE(t.locked());
}

// Closed loop: the follower drives the car along a sine path to its end, stops there (kPathEnd,
// v = 0, latched); the same code runs on 10 and on 10,000 waypoints.
template <typename T, std::size_t Cap>
void drive_to_end(std::size_t n_points, double spacing) {
  auto path = std::make_unique<rt::Path<T, Cap>>();
  for (std::size_t i = 0; i < n_points; ++i) {
    const double x = spacing * static_cast<double>(i);
    ASSERT_TRUE(path->push_back(static_cast<T>(x), static_cast<T>(2 * std::sin(x / 15))));
  }
  rt::PathFollower<T, Cap> follower(*path, {T(3), T(2), T(kPi / 5)}, {T(2), T(2)});
  const rt::CarLikeDynamics<T> car(T(0.05), T(3));
  typename rt::CarLikeDynamics<T>::State x{T(0), T(1), T(0)};
  const double length = static_cast<double>(path->length());
  const int max_steps = static_cast<int>(length / (2 * 0.05) * 3) + 2000;
  double max_abs_d_late = 0;
  int k = 0;
  rt::Command<T> cmd;
  rt::PathProjection<T> p;
  rt::StepStatus st = rt::StepStatus::kOk;
  for (; k < max_steps; ++k) {
    st = follower.step(x, cmd, p);
    if (st == rt::StepStatus::kPathEnd) break;
    ASSERT_EQ(st, rt::StepStatus::kOk);
    ASSERT_GT(cmd.v, T(0));
    if (p.s > 20) max_abs_d_late = std::max(max_abs_d_late, std::fabs(static_cast<double>(p.d)));
    x = car.step(x, {cmd.v, cmd.delta});
  }
  ASSERT_EQ(st, rt::StepStatus::kPathEnd) << "never reached the end";
  EXPECT_EQ(cmd.v, T(0));
  EXPECT_EQ(cmd.delta, T(0));
  EXPECT_NEAR(static_cast<double>(x[0]), static_cast<double>(path->waypoint_x(n_points - 1)), 0.5);
  EXPECT_LT(max_abs_d_late, 0.3);
  // latched: a pose back on the path still gets a stop until reset()
  EXPECT_EQ(follower.step({T(0), T(0), T(0)}, cmd, p), rt::StepStatus::kPathEnd);
  EXPECT_EQ(cmd.v, T(0));
  follower.reset();
  EXPECT_EQ(follower.step({T(0), T(0), T(0)}, cmd, p), rt::StepStatus::kOk);
  EXPECT_GT(cmd.v, T(0));
}

TYPED_TEST(PathTest, FollowerWorksOnTenAndTenThousandPoints) {
  using T = TypeParam;
  drive_to_end<T, 10>(10, 10.0);         // 90 m, 10 m spacing
  drive_to_end<T, 10000>(10000, 0.05);   // 500 m, 5 cm spacing
}

// ---------- bounded re-acquisition ----------

// An open spiral of two and a half laps, r = 40 - 10 theta / (2 pi) (laps 10 m apart, both
// counter-clockwise), one waypoint per metre of arc: far more segments than the tracker's window.
constexpr std::size_t kSpiralCapacity = 1024;
struct Spiral {
  std::vector<double> xs, ys;
};
template <typename T>
Spiral spiral(rt::Path<T, kSpiralCapacity>& path) {
  Spiral s;
  for (double theta = 0; theta < 5 * kPi;) {
    const double r = 40 - 10 * theta / (2 * kPi);
    const T x = static_cast<T>(r * std::cos(theta)), y = static_cast<T>(r * std::sin(theta));
    EXPECT_TRUE(path.push_back(x, y));
    s.xs.push_back(x);
    s.ys.push_back(y);
    theta += 1.0 / r;  // 1 m of arc
  }
  return s;
}

TYPED_TEST(PathTest, FarFromTheTrackedSegmentTheTrackerTakesTheNearestOne) {
  using T = TypeParam;
  auto path = std::make_unique<rt::Path<T, kSpiralCapacity>>();
  const Spiral s = spiral<T>(*path);
  ASSERT_GT(s.xs.size(), 300u);
  rt::PathTracker<T, kSpiralCapacity> tracker(*path), local(*path);
  ASSERT_TRUE(local.set_reacquire_distance(std::numeric_limits<T>::infinity()));  // the old tracker
  rt::PathProjection<T> p, q;
  // on the outer lap at theta = 0, heading along it
  ASSERT_EQ(tracker.project(T(40), T(0.2), T(kPi / 2), p), rt::StepStatus::kOk);
  ASSERT_EQ(local.project(T(40), T(0.2), T(kPi / 2), q), rt::StepStatus::kOk);
  EXPECT_FALSE(p.reacquired);
  ASSERT_LT(p.segment, 5u);
  // pushed 7 m inwards: 3 m from the second lap (r = 30 at theta = 2 pi), 7 m from the first
  ASSERT_EQ(tracker.project(T(33), T(0), T(kPi / 2), p), rt::StepStatus::kOk);
  ASSERT_EQ(local.project(T(33), T(0), T(kPi / 2), q), rt::StepStatus::kOk);
  const Brute b = brute_force(s.xs, s.ys, false, 33, 0);
  EXPECT_TRUE(p.reacquired);
  EXPECT_EQ(p.segment, b.index);
  EXPECT_NEAR(std::fabs(static_cast<double>(p.d)), b.dist, tol<T>());
  EXPECT_NEAR(b.dist, 3.0, 0.05);
  EXPECT_GT(static_cast<double>(p.s), 200.0) << "the second lap, one lap (about 250 m) further on";
  // the purely local tracker stays on the first lap, 7 m away
  EXPECT_FALSE(q.reacquired);
  EXPECT_LT(q.segment, 5u);
  EXPECT_NEAR(std::fabs(static_cast<double>(q.d)), 7.0, 0.05);
  // and the next projection tracks locally again from the new segment
  ASSERT_EQ(tracker.project(T(33), T(0.5), T(kPi / 2), p), rt::StepStatus::kOk);
  EXPECT_FALSE(p.reacquired);
  EXPECT_EQ(p.segment, brute_force(s.xs, s.ys, false, 33, 0.5).index);
}

TYPED_TEST(PathTest, WithinTheReacquireDistanceTheTrackerStaysLocal) {
  using T = TypeParam;
  auto path = std::make_unique<rt::Path<T, kSpiralCapacity>>();
  const Spiral s = spiral<T>(*path);
  rt::PathTracker<T, kSpiralCapacity> tracker(*path);
  ASSERT_TRUE(tracker.set_reacquire_distance(T(8)));
  EXPECT_EQ(tracker.reacquire_distance(), T(8));
  rt::PathProjection<T> p;
  ASSERT_EQ(tracker.project(T(40), T(0), T(kPi / 2), p), rt::StepStatus::kOk);
  // the same push, 7 m: nearer the second lap, but within 8 m of the tracked segment
  ASSERT_EQ(tracker.project(T(33), T(0), T(kPi / 2), p), rt::StepStatus::kOk);
  EXPECT_FALSE(p.reacquired);
  EXPECT_LT(p.segment, 5u);
  EXPECT_NE(p.segment, brute_force(s.xs, s.ys, false, 33, 0).index);
  // a useless distance is refused and changes nothing
  EXPECT_FALSE(tracker.set_reacquire_distance(T(0)));
  EXPECT_FALSE(tracker.set_reacquire_distance(std::numeric_limits<T>::quiet_NaN()));
  EXPECT_EQ(tracker.reacquire_distance(), T(8));
  EXPECT_EQ((rt::PathTracker<T, 4>::kDefaultReacquireDistance), T(5));
}

// Hysteresis: an out-and-back path whose legs run 12 m apart, y = 0 eastwards and y = 12
// westwards, in 2 m segments (so the other leg is far outside the local window). On the midline
// (6 m from both, beyond the 5 m distance) pose noise of 5 cm makes the two legs trade places as
// the nearest on most ticks; without the margin the tracker followed them, turning psi by pi at
// each switch. With it, the tracked leg holds.
TYPED_TEST(PathTest, PoseNoiseOnTheMidlineBetweenTwoLegsDoesNotSwitchTheTrackedLeg) {
  using T = TypeParam;
  constexpr std::size_t kCapacity = 64;
  rt::Path<T, kCapacity> path(false);
  for (int x = 0; x <= 50; x += 2) ASSERT_TRUE(path.push_back(T(x), T(0)));
  for (int y = 2; y <= 10; y += 2) ASSERT_TRUE(path.push_back(T(50), T(y)));
  for (int x = 50; x >= 0; x -= 2) ASSERT_TRUE(path.push_back(T(x), T(12)));
  rt::PathTracker<T, kCapacity> tracker(path);
  rt::PathProjection<T> p;
  const auto outbound = [&p] { return std::fabs(static_cast<double>(p.phi_p)) < 1.0; };
  ASSERT_EQ(tracker.project(T(10), T(5), T(0), p), rt::StepStatus::kOk);
  ASSERT_TRUE(outbound());
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.05);
  int leg_switches = 0, nearest_leg_changes = 0;
  bool nearest_outbound = true;
  for (int k = 0; k < 200; ++k) {
    const double y = 6.0 + noise(rng);
    ASSERT_EQ(tracker.project(T(10 + 0.15 * k), static_cast<T>(y), T(0), p), rt::StepStatus::kOk);
    leg_switches += outbound() ? 0 : 1;
    EXPECT_LT(std::fabs(static_cast<double>(p.psi)), 1e-6) << k << ": the eastward leg's heading";
    nearest_leg_changes += (y < 6.0) != nearest_outbound ? 1 : 0;
    nearest_outbound = y < 6.0;
  }
  EXPECT_GT(nearest_leg_changes, 50) << "the noise does make the legs trade places";
  EXPECT_EQ(leg_switches, 0);
  // The margin, 1 m: 6.4 m from the tracked leg and 5.6 m from the other (0.8 m nearer) holds...
  ASSERT_EQ(tracker.project(T(25), T(6.4), T(0), p), rt::StepStatus::kOk);
  EXPECT_FALSE(p.reacquired);
  EXPECT_TRUE(outbound());
  // ...6.6 m and 5.4 m (1.2 m nearer) is a re-acquisition, and psi turns by pi with the leg
  ASSERT_EQ(tracker.project(T(25), T(6.6), T(0), p), rt::StepStatus::kOk);
  EXPECT_TRUE(p.reacquired);
  EXPECT_FALSE(outbound());
  EXPECT_NEAR(static_cast<double>(p.s), 50 + 12 + 25, tol<T>() * 100) << "the westward leg at x = 25";
  EXPECT_NEAR(std::fabs(static_cast<double>(p.psi)), kPi, tol<T>());
  EXPECT_EQ((rt::PathTracker<T, kCapacity>::kReacquireMargin), T(1));
}

// Closed loop: the follower drives the car along the spiral's outer lap; 20 s in, the car is pushed
// 7 m inwards (a disturbance, the pose jumps). With re-acquisition it takes the inner lap, 3 m
// away, and follows it within a minute (|d| small, arc length beyond that lap's start); the old,
// purely local tracker crawls back across to the outer lap instead (law (15) slows the car to
// v_max / (1 + k_d |d|), 0.13 m/s at 7 m) and after 80 s is still far from any path it follows.
template <typename T>
struct PushedRun {
  double s_after = 0;         // arc length of the foot point at the end
  double d_max_late = 0;      // largest |d| over the last 20 s (60 s to 80 s after the push)
  double radius_after = 0;    // distance of the car from the spiral's centre at the end
  int reacquisitions = 0;
};
template <typename T>
PushedRun<T> pushed_run(bool reacquire) {
  auto path = std::make_unique<rt::Path<T, kSpiralCapacity>>();
  spiral<T>(*path);
  rt::PathFollower<T, kSpiralCapacity> follower(*path, {T(3), T(2), T(kPi / 5)}, {T(2), T(2)});
  if (!reacquire) follower.tracker().set_reacquire_distance(std::numeric_limits<T>::infinity());
  const rt::CarLikeDynamics<T> car(T(0.05), T(3));
  typename rt::CarLikeDynamics<T>::State x{T(40), T(0), T(kPi / 2)};
  PushedRun<T> run;
  rt::Command<T> cmd;
  rt::PathProjection<T> p;
  constexpr int kPush = 400, kSteps = 2000;  // push at 20 s, run to 100 s
  for (int k = 0; k < kSteps; ++k) {
    if (k == kPush) {  // 7 m towards the centre
      const double r = std::hypot(static_cast<double>(x[0]), static_cast<double>(x[1]));
      x[0] = static_cast<T>(static_cast<double>(x[0]) * (r - 7) / r);
      x[1] = static_cast<T>(static_cast<double>(x[1]) * (r - 7) / r);
    }
    EXPECT_EQ(follower.step(x, cmd, p), rt::StepStatus::kOk) << k;
    run.reacquisitions += p.reacquired ? 1 : 0;
    if (k >= kSteps - 400) run.d_max_late = std::max(run.d_max_late, std::fabs(static_cast<double>(p.d)));
    x = car.step(x, {cmd.v, cmd.delta});
  }
  run.s_after = static_cast<double>(p.s);
  run.radius_after = std::hypot(static_cast<double>(x[0]), static_cast<double>(x[1]));
  return run;
}

TYPED_TEST(PathTest, APushedVehicleReacquiresTheNearerLapAndFollowsIt) {
  using T = TypeParam;
  const PushedRun<T> with = pushed_run<T>(true);
  EXPECT_EQ(with.reacquisitions, 1);
  EXPECT_LT(with.d_max_late, 0.2) << "follows the path again";
  // Where the car is 80 s after the push, at most 2 m/s (v_max): the inner lap begins at the push's
  // angle plus 2 pi, about 250 m of arc from the start, and has r <= 30 (r = 40 - 10 theta / 2 pi);
  // the outer lap, within 160 m of the push (about 40 m from the start), has r > 31.
  EXPECT_GT(with.s_after, 250.0);
  EXPECT_LT(with.radius_after, 30.0) << "on the inner lap";

  const PushedRun<T> without = pushed_run<T>(false);
  EXPECT_EQ(without.reacquisitions, 0);
  EXPECT_GT(without.d_max_late, 1.0) << "still crawling back to the segment it tracked";
  EXPECT_LT(without.s_after, 200.0) << "still on the outer lap";
  EXPECT_GT(without.radius_after, 31.0) << "steered back across to the outer lap";
}

}  // namespace
