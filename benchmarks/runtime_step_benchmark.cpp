// One runtime step as firmware runs it each tick: path projection + controller (15)-(16) on the
// estimate, observer (21) with the realizable (22), attack alarm. Gains: the generated paper header.
// And the path projection alone, on the path and in its re-acquisition worst case.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "car_like_paper_gains.hpp"
#include "spoofguard/runtime/runtime.hpp"

namespace {

namespace rt = spoofguard::runtime;
namespace paper = spoofguard::gains::car_like_paper;

constexpr std::size_t kPathCapacity = 10000;
constexpr int kSamples = 4096;

template <typename Scalar>
void BM_ObserverControllerStep(benchmark::State& state) {
  const auto& gains = paper::kGains<Scalar>;
  // A closed circle of radius 20 m with state.range(0) waypoints; the measurements walk along it
  // with a spoofed offset, so every part of a real tick (projection window, control, attack
  // estimate) runs. The incremental search makes the cost independent of the number of waypoints.
  const auto points = static_cast<std::size_t>(state.range(0));
  rt::Path<Scalar, kPathCapacity> path(true);
  const double radius = 20.0;
  for (std::size_t i = 0; i < points; ++i) {
    const double a = 2 * M_PI * static_cast<double>(i) / static_cast<double>(points);
    path.push_back(static_cast<Scalar>(radius * std::cos(a)), static_cast<Scalar>(radius * std::sin(a)));
  }
  std::vector<rt::Vector<Scalar, paper::kOutputs>> measurements(kSamples);
  for (int k = 0; k < kSamples; ++k) {
    const double a = 0.005 * k;
    measurements[k] = {static_cast<Scalar>(radius * std::cos(a) + 1.0),
                       static_cast<Scalar>(radius * std::sin(a) - 0.5)};
  }
  rt::PathFollower<Scalar, kPathCapacity> follower(path, gains.vehicle, gains.controller);
  rt::Observer<Scalar, paper::kStates, paper::kOutputs, paper::kAttacks> observer(gains);
  rt::AttackAlarm<Scalar> alarm(gains.alarm);
  observer.initialize(measurements[0], {Scalar(radius), Scalar(0), Scalar(M_PI / 2)});
  int k = 0;
  for (auto _ : state) {
    rt::Command<Scalar> command;
    follower.step(observer.state_estimate(), command);
    observer.step(measurements[k], {command.v, command.delta});
    benchmark::DoNotOptimize(alarm.update(observer.attack_estimate()));
    k = (k + 1) & (kSamples - 1);
    if (k == 0) {  // back to the first sample: one full path search per 4096 steps (amortized)
      observer.initialize(measurements[0], {Scalar(radius), Scalar(0), Scalar(M_PI / 2)});
      follower.reset();
    }
  }
  benchmark::DoNotOptimize(observer.attack_estimate());
}
BENCHMARK_TEMPLATE(BM_ObserverControllerStep, double)->Arg(10)->Arg(10000);
BENCHMARK_TEMPLATE(BM_ObserverControllerStep, float)->Arg(10)->Arg(10000);

template <typename Scalar>
void BM_ObserverStepOnly(benchmark::State& state) {
  const auto& gains = paper::kGains<Scalar>;
  rt::Observer<Scalar, paper::kStates, paper::kOutputs, paper::kAttacks> observer(gains);
  observer.initialize({Scalar(1), Scalar(2)}, {Scalar(1), Scalar(2), Scalar(0.3)});
  const rt::Vector<Scalar, 2> y{Scalar(1.5), Scalar(2.1)};
  const typename decltype(observer)::Input u{Scalar(1.2), Scalar(0.1)};
  for (auto _ : state) {
    observer.step(y, u);
    benchmark::DoNotOptimize(observer.attack_estimate());
  }
}
BENCHMARK_TEMPLATE(BM_ObserverStepOnly, double);
BENCHMARK_TEMPLATE(BM_ObserverStepOnly, float);

// One projection on a circle of state.range(0) waypoints, radius 20 m: a pose on the path (the
// local window search), or the tracker's worst case, a pose at the centre, 20 m from every segment
// and so farther than the re-acquisition distance: every projection then also passes over the
// whole path (docs/firmware.md, "Path tracking and re-acquisition").
template <typename Scalar>
void BM_PathProjection(benchmark::State& state) {
  const auto points = static_cast<std::size_t>(state.range(0));
  const bool far = state.range(1) != 0;
  rt::Path<Scalar, kPathCapacity> path(true);
  const double radius = 20.0;
  for (std::size_t i = 0; i < points; ++i) {
    const double a = 2 * M_PI * static_cast<double>(i) / static_cast<double>(points);
    path.push_back(static_cast<Scalar>(radius * std::cos(a)), static_cast<Scalar>(radius * std::sin(a)));
  }
  rt::PathTracker<Scalar, kPathCapacity> tracker(path);
  rt::PathProjection<Scalar> projection;
  tracker.project(Scalar(radius), Scalar(0.1), Scalar(M_PI / 2), projection);  // locked on segment 0
  const Scalar x = far ? Scalar(0) : Scalar(radius);
  for (auto _ : state) {
    tracker.project(x, Scalar(0.1), Scalar(M_PI / 2), projection);
    benchmark::DoNotOptimize(projection.d);
  }
}
BENCHMARK_TEMPLATE(BM_PathProjection, float)->Args({16, 0})->Args({16, 1})->Args({10000, 0})->Args({10000, 1});

}  // namespace

BENCHMARK_MAIN();
