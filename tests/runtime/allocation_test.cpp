// Zero heap allocations in the step functions: global operator new/delete are replaced in this
// executable and count every allocation, and (outside sanitizer builds, whose runtime owns malloc)
// so are malloc, calloc and realloc; the counter tests show both hooks see what they should. Where
// the malloc hook cannot count (a control malloc is not counted), the malloc half of a test says
// "not checked" (skipped) after the operator new half has been checked, never a pass.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <vector>

#include "paper_gains_by_hand.hpp"
#include "spoofguard/runtime/runtime.hpp"
#include "sanitizers.hpp"

namespace {
std::atomic<long> g_allocations{0};
std::atomic<long> g_malloc_calls{0};

void* counted_alloc(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n == 0 ? 1 : n);
}
void* counted_aligned_alloc(std::size_t n, std::align_val_t al) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  const std::size_t a = static_cast<std::size_t>(al);
  const std::size_t size = ((n == 0 ? 1 : n) + a - 1) / a * a;
  return std::aligned_alloc(a, size);
}
}  // namespace

#if defined(SPOOFGUARD_ADDRESS_SANITIZER) || defined(SPOOFGUARD_THREAD_SANITIZER)
constexpr bool kMallocHooked = false;  // the sanitizer runtime interposes malloc itself
#else
constexpr bool kMallocHooked = true;
// glibc's own entry points, so the replacements below can forward to them.
extern "C" void* __libc_malloc(std::size_t);
extern "C" void* __libc_calloc(std::size_t, std::size_t);
extern "C" void* __libc_realloc(void*, std::size_t);
extern "C" void* malloc(std::size_t n) {
  g_malloc_calls.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}
extern "C" void* calloc(std::size_t count, std::size_t n) {
  g_malloc_calls.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(count, n);
}
extern "C" void* realloc(void* p, std::size_t n) {
  g_malloc_calls.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, n);
}
#endif

// Replacements of the global allocation functions (all forms). malloc/free underneath, so
// AddressSanitizer still sees every block.
void* operator new(std::size_t n) {
  if (void* p = counted_alloc(n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  if (void* p = counted_alloc(n)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return counted_alloc(n); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return counted_alloc(n); }
void* operator new(std::size_t n, std::align_val_t a) {
  if (void* p = counted_aligned_alloc(n, a)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t a) {
  if (void* p = counted_aligned_alloc(n, a)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return counted_aligned_alloc(n, a);
}
void* operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return counted_aligned_alloc(n, a);
}
// These deletes are the replacement allocation functions themselves, so free() is the matching
// release of what the operators above got from malloc(). GCC 12 at -O1 and above (the asan preset)
// inlines a caller's new/delete pair into free() of an operator-new pointer and warns
// -Wmismatched-new-delete; that warning does not apply to the definitions of the operators.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace {

namespace rt = spoofguard::runtime;

void* volatile g_sink = nullptr;  // makes an allocation observable, so it cannot be elided

using spoofguard::test_support::paper_gains_by_hand;

/// Whether a control malloc moves the malloc counter (it cannot in a sanitizer build, whose
/// runtime owns malloc).
bool malloc_counter_counts() {
  const long before = g_malloc_calls.load();
  void* p = std::malloc(24);
  g_sink = p;
  std::free(p);
  return g_malloc_calls.load() - before == 1;
}

/// The malloc half of an allocation proof: zero calls, or "not checked" (a skip with the reason)
/// when the counter provably cannot count. In a build that hooks malloc a counter that misses the
/// control malloc is a failure, not a skip. Call it last: a skip ends the test, and any failure
/// recorded before it still fails the test (GoogleTest reports a failed test that also skipped as
/// failed).
void expect_no_malloc_calls(long calls) {
  if (!kMallocHooked && !malloc_counter_counts()) {
    GTEST_SKIP() << "malloc/calloc/realloc not checked: the sanitizer runtime owns malloc and a control "
                    "malloc was not counted (operator new/delete were checked: zero)";
  }
  ASSERT_TRUE(malloc_counter_counts()) << "the malloc hook missed a control malloc";
  EXPECT_EQ(calls, 0);
}

template <typename T>
class AllocationTest : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(AllocationTest, Scalars);

// static storage: the path object is large and must not be on the heap or count as a step cost
template <typename T>
rt::Path<T, 2048> g_path(true);

// g_path filled with a closed ellipse of 2000 points, so 10,000 steps never reach an end.
template <typename T>
const rt::Path<T, 2048>& ellipse_path() {
  rt::Path<T, 2048>& path = g_path<T>;
  path.clear();
  for (int i = 0; i < 2000; ++i) {
    const double a = 6.283185307179586 * i / 2000;
    path.push_back(static_cast<T>(60 * std::cos(a)), static_cast<T>(40 * std::sin(a)));
  }
  return path;
}

TYPED_TEST(AllocationTest, TenThousandStepsAllocateNothing) {
  using T = TypeParam;
  const rt::Path<T, 2048>& path = ellipse_path<T>();
  const auto g = paper_gains_by_hand<T>();

  const long before = g_allocations.load();
  const long mallocs_before = g_malloc_calls.load();
  // everything from here on lives on the stack
  rt::Observer<T, 3, 2, 2> obs(g);
  rt::PathFollower<T, 2048> follower(path, g.vehicle, g.controller);
  rt::PathTracker<T, 2048> truth_tracker(path);
  rt::AttackAlarm<T> alarm(g.alarm);
  const rt::CarLikeDynamics<T> car(g.dt, g.vehicle.wheelbase);
  std::array<T, 3> x{T(60), T(1), T(1.6)};
  int ok_steps = 0, alarms = 0;
  T sum_d = T(0);
  obs.initialize({x[0], x[1]}, x);
  for (int k = 0; k < 10000; ++k) {
    const std::array<T, 2> theta{k > 5000 ? T(0.001) * T(k - 5000) : T(0), T(0)};
    const std::array<T, 2> y{x[0] + theta[0], x[1] + theta[1]};
    rt::Command<T> cmd;
    rt::PathProjection<T> proj;
    if (follower.step(obs.state_estimate(), cmd, proj) == rt::StepStatus::kOk) ++ok_steps;
    if (obs.step(y, {cmd.v, cmd.delta}) != rt::StepStatus::kOk) --ok_steps;
    if (alarm.update(obs.attack_estimate())) ++alarms;
    truth_tracker.project(x, proj);
    sum_d += std::fabs(proj.d);
    x = car.step(x, {cmd.v, cmd.delta});
  }
  const long after = g_allocations.load();
  const long mallocs_after = g_malloc_calls.load();
  EXPECT_EQ(after - before, 0);
  // the loop did real work (and the optimizer could not drop it)
  EXPECT_EQ(ok_steps, 10000);
  EXPECT_GT(alarms, 1000);
  EXPECT_LT(sum_d / T(10000), T(1));
  expect_no_malloc_calls(mallocs_after - mallocs_before);
}

TEST(AllocationCounterTest, CountsAVectorAllocation) {
  const long before = g_allocations.load();
  {
    std::vector<int> v(100, 1);
    g_sink = v.data();
  }
  {
    auto* p = new double[7];
    g_sink = p;
    delete[] p;
  }
  const long after = g_allocations.load();
  EXPECT_EQ(after - before, 2);
}

TEST(AllocationCounterTest, CountsMallocCallocAndRealloc) {
  if (!kMallocHooked && !malloc_counter_counts()) {
    GTEST_SKIP() << "not checked: the sanitizer runtime owns malloc and a control malloc was not counted";
  }
  const long before = g_malloc_calls.load();
  void* p = std::malloc(16);
  g_sink = p;
  p = std::realloc(p, 64);
  g_sink = p;
  std::free(p);
  void* q = std::calloc(4, 8);
  g_sink = q;
  std::free(q);
  EXPECT_EQ(g_malloc_calls.load() - before, 3);
}

}  // namespace

TYPED_TEST(AllocationTest, ControlLoopTicksAllocateNothing) {
  using T = TypeParam;
  const rt::Path<T, 2048>& path = ellipse_path<T>();
  const auto g = paper_gains_by_hand<T>();
  const long before = g_allocations.load();
  const long mallocs_before = g_malloc_calls.load();
  rt::ControlLoop<T, 3, 2, 2, 2048> loop(g, path);
  const rt::CarLikeDynamics<T> car(g.dt, g.vehicle.wheelbase);
  std::array<T, 3> x{T(60), T(1), T(1.6)};
  std::array<T, 2> odometry{T(0), T(0)};
  int ok_ticks = 0;
  loop.start({x[0], x[1]}, x);
  // The three ways to run a tick, a third of the run each: tick(y), the odometry tick
  // tick(y, odometry of the elapsed interval), decide() + observe().
  for (int k = 0; k < 10000; ++k) {
    const std::array<T, 2> y{x[0], x[1]};
    rt::TickResult<T> tick;
    if (k < 3333) {
      tick = loop.tick(y);
    } else if (k < 6666) {
      tick = loop.tick(y, odometry);
    } else {
      tick = loop.decide();
      tick.observer = loop.observe(y, {tick.command.v, tick.command.delta});
    }
    if (tick.follower == rt::StepStatus::kOk && tick.observer == rt::StepStatus::kOk) ++ok_ticks;
    odometry = {tick.command.v, tick.command.delta};
    x = car.step(x, odometry);
  }
  const rt::TickResult<T> steered = loop.decide(x);  // the measurement-feedback half
  const long allocations = g_allocations.load() - before;
  const long mallocs = g_malloc_calls.load() - mallocs_before;
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(ok_ticks, 10000);
  EXPECT_EQ(steered.follower, rt::StepStatus::kOk);
  expect_no_malloc_calls(mallocs);
}
