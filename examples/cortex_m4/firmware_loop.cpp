// spoofguard in the firmware: one ControlLoop in float, gains generated with --scalar float and
// certified for float by spoofguard-verify, a closed path in flash copied into the tracker's
// segments at start.
#include "firmware_loop.h"

#include <cstddef>
#include <type_traits>

#include "car_like_heading_gains.hpp"
#include "spoofguard/runtime/control_loop.hpp"

namespace rt = spoofguard::runtime;
namespace vehicle = spoofguard::gains::car_like_heading;

static_assert(vehicle::kCertified, "the firmware must hold gains spoofguard-verify certified");
static_assert(std::is_same_v<vehicle::Scalar, float>, "the gains must be certified for float (--scalar float)");
static_assert(vehicle::kOutputs == SPOOFGUARD_OUTPUTS, "firmware_loop.h disagrees with the model's outputs");

namespace firmware {

constexpr std::size_t kPathCapacity = 16;
using Loop = rt::ControlLoop<float, vehicle::kStates, vehicle::kOutputs, vehicle::kAttacks, kPathCapacity>;

// A 60 m x 30 m rectangular track with cut corners, counter-clockwise [m].
constexpr float kWaypoints[][2] = {{0, 0},   {50, 0},  {60, 5},   {60, 25}, {50, 30},
                                   {10, 30}, {0, 25},  {-5, 15},  {0, 5}};

rt::Path<float, kPathCapacity> g_spoofguard_path(/*closed=*/true);
Loop g_spoofguard_loop(vehicle::kGains<float>, g_spoofguard_path);

}  // namespace firmware

namespace {
rt::Vector<float, SPOOFGUARD_OUTPUTS> to_vector(const float* values) {
  rt::Vector<float, SPOOFGUARD_OUTPUTS> out{};
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = values[i];
  return out;
}
}  // namespace

extern "C" uint8_t spoofguard_start(const float y0[SPOOFGUARD_OUTPUTS], const float prior[3]) {
  firmware::g_spoofguard_path.clear();
  for (const auto& waypoint : firmware::kWaypoints) {
    firmware::g_spoofguard_path.push_back(waypoint[0], waypoint[1]);
  }
  const rt::Vector<float, 3> prior_pose{prior[0], prior[1], prior[2]};
  return static_cast<uint8_t>(firmware::g_spoofguard_loop.start(to_vector(y0), prior_pose));
}

extern "C" spoofguard_tick_result spoofguard_tick(const float y[SPOOFGUARD_OUTPUTS], const float odometry[2]) {
  const rt::TickResult<float> tick = firmware::g_spoofguard_loop.tick(to_vector(y), {odometry[0], odometry[1]});
  return spoofguard_tick_result{tick.command.v, tick.command.delta, static_cast<uint8_t>(tick.follower),
                                static_cast<uint8_t>(tick.observer), static_cast<uint8_t>(tick.alarm ? 1 : 0)};
}
