// The replay image's world in double (qemu_replay_world.h): runtime::CarLikeDynamics<double> and
// runtime::PathTracker<double> on the gain header's kGains<double>, as spoofguard-sim runs them.
#include "qemu_replay_world.h"

#include <cstddef>

#include "car_like_heading_gains.hpp"
#include "spoofguard/runtime/car_like.hpp"
#include "spoofguard/runtime/path.hpp"

namespace rt = spoofguard::runtime;
namespace vehicle = spoofguard::gains::car_like_heading;

namespace {
constexpr std::size_t kTruePathCapacity = 512;  // the paper path at 0.5 m spacing: 436 waypoints
static_assert(vehicle::kStates == REPLAY_WORLD_STATES, "the replay's world is the car-like vehicle");
rt::Path<double, kTruePathCapacity> g_true_path;
rt::PathTracker<double, kTruePathCapacity> g_true_tracker(g_true_path);
}  // namespace

extern "C" int replay_world_set_path(const double* xy, size_t waypoint_count, int closed) {
  g_true_path.clear();
  g_true_path.set_closed(closed != 0);
  for (std::size_t i = 0; i < waypoint_count; ++i) {
    if (!g_true_path.push_back(xy[2 * i], xy[2 * i + 1])) return 0;
  }
  return 1;
}

extern "C" void replay_world_measure(const double x[REPLAY_WORLD_STATES], const double* theta, double* y) {
  const auto& gains = vehicle::kGains<double>;
  for (int i = 0; i < vehicle::kOutputs; ++i) {
    double acc = 0;
    for (int j = 0; j < vehicle::kStates; ++j) acc += gains.C[i][j] * x[j];
    for (int j = 0; j < vehicle::kAttacks; ++j) acc += gains.Phi[i][j] * theta[j];
    y[i] = acc;
  }
}

extern "C" void replay_world_step(double x[REPLAY_WORLD_STATES], double v, double delta) {
  const auto& gains = vehicle::kGains<double>;
  const rt::CarLikeDynamics<double> plant(gains.dt, gains.vehicle.wheelbase);
  const rt::Vector<double, 3> next = plant.step({x[0], x[1], x[2]}, {v, delta});
  for (int i = 0; i < REPLAY_WORLD_STATES; ++i) x[i] = next[static_cast<std::size_t>(i)];
}

extern "C" int replay_world_path_error(const double x[REPLAY_WORLD_STATES], double* d) {
  rt::PathProjection<double> truth;
  g_true_tracker.reset();
  if (g_true_tracker.project(x[0], x[1], x[2], truth) != rt::StepStatus::kOk) return 0;
  *d = truth.d;
  return 1;
}
