// The firmware's one C++ translation unit: the C API of spoofguard (spoofguard/runtime/c_api.h)
// defined on one ControlLoop in float, with the gains generated for this vehicle with --scalar
// float and certified for float by spoofguard-verify (docs/firmware.md). The rest is C (main.c).
#include <type_traits>

#include "car_like_heading_gains.hpp"
#include "spoofguard/runtime/c_api_loop.hpp"

namespace vehicle = spoofguard::gains::car_like_heading;

static_assert(vehicle::kCertified, "the firmware must hold gains spoofguard-verify certified");
static_assert(std::is_same_v<vehicle::Scalar, float>, "the gains must be certified for float (--scalar float)");

#ifndef FIRMWARE_PATH_CAPACITY
#define FIRMWARE_PATH_CAPACITY 16  // most waypoints of the path; the replay image (qemu_replay.c) sets 512
#endif
SPOOFGUARD_DEFINE_C_API(vehicle, FIRMWARE_PATH_CAPACITY)
