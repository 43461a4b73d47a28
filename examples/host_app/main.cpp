// A short closed loop on the host with the generated gains: a car-like plant (4)-(6), measured
// pose y = C x (the heading model measures x, y and phi), wheel odometry, and spoofguard's control
// loop fed back through the observer: every dt the firmware's odometry tick tick(y_k, odometry),
// the odometry measured over the interval since the previous tick (docs/firmware.md, "One tick").
// It starts 1 m beside a circle of radius 20 m and must settle on it.
// Exit 0 when the vehicle ends within 0.2 m of the path with every tick reporting ok, else 1.
#include <cmath>
#include <cstdio>

#include "car_like_heading_gains.hpp"
#include "spoofguard/runtime/runtime.hpp"

namespace rt = spoofguard::runtime;
namespace vehicle = spoofguard::gains::car_like_heading;

int main() {
  constexpr const auto& gains = vehicle::kGains<double>;
  static_assert(vehicle::kCertified, "the build must use gains spoofguard-verify certified");

  constexpr std::size_t kWaypoints = 128;
  constexpr double kPi = 3.14159265358979323846;
  constexpr double kRadius = 20.0;
  rt::Path<double, kWaypoints> path(/*closed=*/true);
  for (std::size_t i = 0; i < kWaypoints; ++i) {
    const double angle = 2.0 * kPi * static_cast<double>(i) / kWaypoints;
    path.push_back(kRadius * std::cos(angle), kRadius * std::sin(angle));
  }

  rt::ControlLoop<double, vehicle::kStates, vehicle::kOutputs, vehicle::kAttacks, kWaypoints> loop(gains, path);
  const rt::CarLikeDynamics<double> plant(gains.dt, gains.vehicle.wheelbase);
  rt::Vector<double, 3> x{kRadius + 1.0, 0.0, kPi / 2};  // 1 m outside the circle, heading along it

  auto measure = [&](const rt::Vector<double, 3>& state) {
    rt::Vector<double, vehicle::kOutputs> y{};
    for (int i = 0; i < vehicle::kOutputs; ++i) {
      for (int j = 0; j < vehicle::kStates; ++j) y[i] += gains.C[i][j] * state[j];
    }
    return y;
  };

  if (loop.start(measure(x), x) != rt::StepStatus::kOk) {
    std::fprintf(stderr, "host_app: observer initialization failed\n");
    return 1;
  }
  const int steps = static_cast<int>(30.0 / gains.dt);
  int faulty_ticks = 0;
  double d_first = 0.0, d_last = 0.0;
  rt::Vector<double, 2> odometry{};  // the wheels over the elapsed interval (none before the first tick)
  for (int k = 0; k < steps; ++k) {
    const rt::TickResult<double> tick = loop.tick(measure(x), odometry);
    if (tick.follower != rt::StepStatus::kOk || tick.observer != rt::StepStatus::kOk) ++faulty_ticks;
    if (k == 0) d_first = tick.projection.d;
    d_last = tick.projection.d;
    x = plant.step(x, {tick.command.v, tick.command.delta});
    odometry = {tick.command.v, tick.command.delta};  // this plant's wheels turn as commanded
  }
  const double distance = std::hypot(x[0], x[1]) - kRadius;
  std::printf("host_app: %d ticks of %.3f s; estimated path error %.3f m -> %.3f m; "
              "true distance to the path at the end %.4f m; faulty ticks %d\n",
              steps, gains.dt, d_first, d_last, distance, faulty_ticks);
  return std::fabs(distance) < 0.2 && faulty_ticks == 0 ? 0 : 1;
}
