#pragma once
// The C++ side of the C API (c_api.h): the one control loop behind it, for the generated gains a
// firmware chose. SPOOFGUARD_DEFINE_C_API(gains namespace, path capacity), written once in one C++
// translation unit, instantiates CApiLoop for that header's kGains<float> and defines the extern "C"
// functions of c_api.h, each a forward to it. No exception crosses the C boundary: every member is
// noexcept, as the runtime is.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <new>
#include <type_traits>

#include "spoofguard/runtime/c_api.h"
#include "spoofguard/runtime/control_loop.hpp"
#include "spoofguard/runtime/status.hpp"

namespace spoofguard::runtime {

static_assert(SPOOFGUARD_OK == static_cast<int>(StepStatus::kOk) &&
                  SPOOFGUARD_MEASUREMENT_NOT_FINITE == static_cast<int>(StepStatus::kMeasurementNotFinite) &&
                  SPOOFGUARD_INPUT_NOT_FINITE == static_cast<int>(StepStatus::kInputNotFinite) &&
                  SPOOFGUARD_NUMERICAL_FAILURE == static_cast<int>(StepStatus::kNumericalFailure) &&
                  SPOOFGUARD_NOT_INITIALIZED == static_cast<int>(StepStatus::kNotInitialized) &&
                  SPOOFGUARD_INVALID_PARAMETERS == static_cast<int>(StepStatus::kInvalidParameters) &&
                  SPOOFGUARD_PATH_END == static_cast<int>(StepStatus::kPathEnd) &&
                  SPOOFGUARD_MEASUREMENT_PARTIAL == static_cast<int>(StepStatus::kMeasurementPartial),
              "c_api.h's status values must be runtime::StepStatus's");

/// ControlLoop<float, N, M, Q, PathCapacity> on the gains object kGains (the constexpr kGains<float>
/// of a generated header: the loop refers to it in flash) and a path of its own.
///
/// Why the storage is what it is: the object is constant-initialized (a constexpr constructor:
/// zeroed bytes and a flag, in .bss), so it needs no C++ static constructor, which a C firmware's
/// startup code may never run; the ControlLoop is constructed in that storage (a union member) by
/// the first set_path or start (placement new: no heap). The path is a static member, apart from
/// the loop's state, so that an image's state figure is the loop alone.
template <const auto& kGains, std::size_t PathCapacity>
class CApiLoop {
 public:
  using GainsType = std::remove_cv_t<std::remove_reference_t<decltype(kGains)>>;
  static constexpr int kStates = GainsType::kStates;
  static constexpr int kOutputs = GainsType::kOutputs;
  static constexpr int kAttacks = GainsType::kAttacks;
  static_assert(std::is_same_v<GainsType, Gains<float, kStates, kOutputs, kAttacks>>,
                "the C API runs in float: pass a header's kGains<float>");
  using Loop = ControlLoop<float, kStates, kOutputs, kAttacks, PathCapacity>;
  using PathType = Path<float, PathCapacity>;

  constexpr CApiLoop() noexcept = default;
  CApiLoop(const CApiLoop&) = delete;
  CApiLoop& operator=(const CApiLoop&) = delete;
  ~CApiLoop() = default;  // the Loop in storage_ is never destroyed: it lives as long as the image

  static spoofguard_sizes sizes() noexcept {
    return spoofguard_sizes{static_cast<std::size_t>(kStates), static_cast<std::size_t>(kOutputs),
                            static_cast<std::size_t>(kAttacks), PathCapacity};
  }

  static float dt() noexcept { return kGains.dt; }

  spoofguard_status set_path(const float* xy, std::size_t waypoint_count, int closed) noexcept {
    Loop& control_loop = loop();
    control_loop.observer().reset();  // a new path needs a new start
    path_.clear();
    path_.set_closed(closed != 0);
    if (xy == nullptr || waypoint_count < 2 || waypoint_count > PathCapacity) return invalid();
    for (std::size_t i = 0; i < 2 * waypoint_count; ++i) {
      if (!std::isfinite(xy[i])) return invalid();
    }
    for (std::size_t i = 0; i < waypoint_count; ++i) path_.push_back(xy[2 * i], xy[2 * i + 1]);
    if (!path_.valid()) {
      path_.clear();
      return invalid();
    }
    return status(StepStatus::kOk);
  }

  spoofguard_status start(const float* y0, std::size_t output_count, const float* prior_pose) noexcept {
    // No valid path: refused, so that a firmware that forgot set_path cannot start; the follower's
    // answer on such a path would be its minimum-speed crawl straight ahead, not a stop.
    if (y0 == nullptr || prior_pose == nullptr || output_count != static_cast<std::size_t>(kOutputs) ||
        !path_.valid()) {
      return invalid();
    }
    const typename Loop::StateVector prior{prior_pose[0], prior_pose[1], prior_pose[2]};
    return status(loop().start(read<kOutputs>(y0), prior));
  }

  spoofguard_tick_result tick(const float* y, std::size_t output_count, const float* odometry) noexcept {
    if (y == nullptr || output_count != static_cast<std::size_t>(kOutputs)) {
      spoofguard_tick_result stop{};  // v = 0, delta = 0
      stop.follower = stop.observer = invalid();
      return stop;
    }
    if (!constructed_) {  // neither set_path nor start yet: the loop's own answer before a start
      spoofguard_tick_result stop{};
      stop.follower = stop.observer = status(StepStatus::kNotInitialized);
      return stop;
    }
    const typename Loop::OutputVector measurement = read<kOutputs>(y);
    const TickResult<float> result = odometry == nullptr
                                         ? built().tick(measurement)
                                         : built().tick(measurement, typename Loop::Input{odometry[0], odometry[1]});
    spoofguard_tick_result out{};
    out.v = result.command.v;
    out.delta = result.command.delta;
    out.d = result.projection.d;
    out.psi = result.projection.psi;
    out.follower = status(result.follower);
    out.observer = status(result.observer);
    out.alarm = flag(result.alarm);
    out.saturated = flag(result.command.saturated);
    out.odometry_rejected = flag(result.odometry_rejected);
    return out;
  }

  spoofguard_status estimate(float* x_hat, std::size_t state_count) noexcept {
    return write<kStates>(x_hat, state_count, [this]() -> const auto& { return built().observer().state_estimate(); });
  }

  spoofguard_status attack_estimate(float* theta_hat, std::size_t attack_count) noexcept {
    return write<kAttacks>(theta_hat, attack_count, [this]() -> const auto& { return built().observer().attack_estimate(); });
  }

  std::uint8_t alarm() noexcept { return flag(constructed_ && built().alarm().raised()); }

  static const char* status_name(spoofguard_status code) noexcept {
    return code <= SPOOFGUARD_MEASUREMENT_PARTIAL ? to_string(static_cast<StepStatus>(code)) : "unknown";
  }

 private:
  // The loop, constructed in place by the first set_path or start (so the constructor, with its
  // check of the gains, is not on the tick's code path).
  Loop& loop() noexcept {
    if (!constructed_) {
      ::new (static_cast<void*>(&storage_.loop)) Loop(kGains, path_);  // makes `loop` the active member
      constructed_ = true;
    }
    return storage_.loop;
  }
  Loop& built() noexcept { return storage_.loop; }

  template <int K>
  static Vector<float, K> read(const float* values) noexcept {
    Vector<float, K> out{};
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = values[i];
    return out;
  }

  template <int K, typename Read>
  spoofguard_status write(float* to, std::size_t count, Read read_estimate) noexcept {
    if (to == nullptr || count != static_cast<std::size_t>(K)) return invalid();
    if (!constructed_ || !built().observer().initialized()) return status(StepStatus::kNotInitialized);
    const Vector<float, K>& from = read_estimate();
    for (std::size_t i = 0; i < from.size(); ++i) to[i] = from[i];
    return status(StepStatus::kOk);
  }

  static spoofguard_status status(StepStatus s) noexcept { return static_cast<spoofguard_status>(s); }
  static spoofguard_status invalid() noexcept { return status(StepStatus::kInvalidParameters); }
  static std::uint8_t flag(bool b) noexcept { return static_cast<std::uint8_t>(b ? 1 : 0); }

  // Room for the loop, constant-initialized with no Loop in it (Loop has no constexpr constructor).
  union Storage {
    constexpr Storage() noexcept : unused(0) {}
    unsigned char unused;
    Loop loop;
  };
  static_assert(std::is_trivially_destructible_v<Loop>, "the storage never destroys the loop");

  // NOLINTNEXTLINE(cppcoreguidelines-avoid-non-const-global-variables): the path of the API's one loop
  static inline PathType path_{};
  Storage storage_{};
  bool constructed_ = false;
};

}  // namespace spoofguard::runtime

/// Defines the functions of c_api.h on the generated header whose namespace is `gains_namespace`
/// (its kGains<float>), with a path of at most `path_capacity` waypoints. Once per firmware, in a
/// C++ translation unit that includes that header and this one. The loop object is
/// spoofguard_c_api::g_spoofguard_loop (the name an image check finds the state by).
// NOLINTNEXTLINE(cppcoreguidelines-macro-usage): no template can define extern "C" functions
#define SPOOFGUARD_DEFINE_C_API(gains_namespace, path_capacity)                                            \
  namespace spoofguard_c_api {                                                                            \
  ::spoofguard::runtime::CApiLoop<gains_namespace::kGains<float>, (path_capacity)> g_spoofguard_loop;     \
  }                                                                                                       \
  extern "C" spoofguard_sizes spoofguard_get_sizes(void) {                                                \
    return spoofguard_c_api::g_spoofguard_loop.sizes();                                                   \
  }                                                                                                       \
  extern "C" float spoofguard_dt(void) { return spoofguard_c_api::g_spoofguard_loop.dt(); }                \
  extern "C" spoofguard_status spoofguard_set_path(const float* xy, size_t waypoint_count, int closed) {  \
    return spoofguard_c_api::g_spoofguard_loop.set_path(xy, waypoint_count, closed);                      \
  }                                                                                                       \
  extern "C" spoofguard_status spoofguard_start(const float* y0, size_t output_count,                     \
                                                const float prior_pose[3]) {                              \
    return spoofguard_c_api::g_spoofguard_loop.start(y0, output_count, prior_pose);                       \
  }                                                                                                       \
  extern "C" spoofguard_tick_result spoofguard_tick(const float* y, size_t output_count,                  \
                                                    const float* odometry) {                              \
    return spoofguard_c_api::g_spoofguard_loop.tick(y, output_count, odometry);                           \
  }                                                                                                       \
  extern "C" spoofguard_status spoofguard_estimate(float* x_hat, size_t state_count) {                    \
    return spoofguard_c_api::g_spoofguard_loop.estimate(x_hat, state_count);                              \
  }                                                                                                       \
  extern "C" spoofguard_status spoofguard_attack_estimate(float* theta_hat, size_t attack_count) {        \
    return spoofguard_c_api::g_spoofguard_loop.attack_estimate(theta_hat, attack_count);                  \
  }                                                                                                       \
  extern "C" uint8_t spoofguard_alarm(void) { return spoofguard_c_api::g_spoofguard_loop.alarm(); }       \
  extern "C" const char* spoofguard_status_name(spoofguard_status status) {                               \
    return ::spoofguard::runtime::CApiLoop<gains_namespace::kGains<float>, (path_capacity)>::status_name(  \
        status);                                                                                          \
  }
