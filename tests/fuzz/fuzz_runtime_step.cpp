// Fuzz target: the runtime fed arbitrary measurements and odometry. The bytes are the run. Byte 0
// picks the scalar (bit 0: float or double) and the path (bit 1: a closed square or an open L, whose
// end stops the vehicle). Then records of 5 numbers, raw 8-byte patterns (NaN, Inf, subnormals and
// 1e308 all come): the first is y_0 (2) and the prior pose (3); every later one is y (2), odometry
// (v, delta) and a number that picks the call: its sign bit set, the odometry tick
// tick(y, odometry) (the observer step deferred to the kept measurement); else its lowest bit set,
// the halves decide() then observe(y, odometry); else tick(y) with the command as odometry. Bits 1
// and 2 of that number make channel 0 and channel 1 of y NaN (a channel not sampled at this tick, as
// a multi-rate vehicle passes it), so that every sample set S (docs/math.md 4.6) comes often.
//
// After every tick the control loop must keep the promises of status.hpp, observer.hpp and
// control_loop.hpp:
// - the observer's state is finite; the command finite, 0 <= v <= v_max, |delta| <= delta_max;
// - the statuses come from the documented set; follower kOk means v > 0, kPathEnd and
//   kNotInitialized mean a stop;
// - observer kInputNotFinite, kNumericalFailure, kNotInitialized: the observer's state unchanged;
//   kMeasurementNotFinite: theta^ unchanged;
// - a step that ran (kOk, kMeasurementPartial, kMeasurementNotFinite) says which channels of the y
//   it used were finite: all, some, none (the odometry tick's y is the one kept from its previous
//   tick);
// - follower kOk: the projection finite.
// A broken promise aborts (the fuzzer keeps the input); a crash or sanitizer report is a bug too.
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>

#include "../runtime/paper_gains_by_hand.hpp"
#include "spoofguard/runtime/control_loop.hpp"

namespace {

namespace rt = spoofguard::runtime;
constexpr std::size_t kCapacity = 8;

void require(bool condition, const char* what) {
  if (!condition) {
    std::fprintf(stderr, "fuzz_runtime_step: %s\n", what);
    std::abort();
  }
}

template <typename T, std::size_t K>
bool finite(const std::array<T, K>& values) {
  for (const T v : values) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

class Bytes {
 public:
  Bytes(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  bool has(std::size_t n) const { return used_ + n <= size_; }
  double number() {
    double value = 0;
    std::memcpy(&value, data_ + used_, sizeof value);
    used_ += sizeof value;
    return value;
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t used_ = 1;  // byte 0 is the mode
};

template <typename T>
const rt::Path<T, kCapacity>& fuzz_path(bool open) {
  static const rt::Path<T, kCapacity> square = [] {
    rt::Path<T, kCapacity> path(/*closed=*/true);
    for (const auto& p : {std::array<T, 2>{0, 0}, {40, 0}, {40, 40}, {0, 40}}) path.push_back(p[0], p[1]);
    return path;
  }();
  static const rt::Path<T, kCapacity> ell = [] {
    rt::Path<T, kCapacity> path(/*closed=*/false);
    for (const auto& p : {std::array<T, 2>{0, 0}, {10, 0}, {10, 10}}) path.push_back(p[0], p[1]);
    return path;
  }();
  return open ? ell : square;
}

/// The status a step that runs must report for measurement y (observer.hpp).
template <typename T>
rt::StepStatus sampled_status(const std::array<T, 2>& y) {
  const int finite_channels = (std::isfinite(y[0]) ? 1 : 0) + (std::isfinite(y[1]) ? 1 : 0);
  if (finite_channels == 2) return rt::StepStatus::kOk;
  return finite_channels == 0 ? rt::StepStatus::kMeasurementNotFinite : rt::StepStatus::kMeasurementPartial;
}

template <typename T>
struct ObserverState {
  std::array<T, 3> x_hat;
  std::array<T, 2> w, w_hat, theta_hat;
  bool operator==(const ObserverState& other) const {
    // Bitwise: "unchanged" means the very same numbers.
    return std::memcmp(this, &other, sizeof *this) == 0;
  }
};

template <typename T, typename Observer>
ObserverState<T> snapshot(const Observer& observer) {
  return ObserverState<T>{observer.state_estimate(), observer.filter_state(), observer.filter_estimate(),
                          observer.attack_estimate()};
}

template <typename T>
void run(Bytes bytes, bool open_path) {
  static const auto gains = spoofguard::test_support::paper_gains_by_hand<T>();
  rt::ControlLoop<T, 3, 2, 2, kCapacity> loop(gains, fuzz_path<T>(open_path));
  constexpr std::size_t kRecord = 5 * sizeof(double);
  if (!bytes.has(kRecord)) return;
  const std::array<T, 2> y0{static_cast<T>(bytes.number()), static_cast<T>(bytes.number())};
  const std::array<T, 3> prior{static_cast<T>(bytes.number()), static_cast<T>(bytes.number()),
                               static_cast<T>(bytes.number())};
  const rt::StepStatus started = loop.start(y0, prior);
  require(started == rt::StepStatus::kOk || started == rt::StepStatus::kMeasurementNotFinite ||
              started == rt::StepStatus::kInputNotFinite || started == rt::StepStatus::kNumericalFailure,
          "start returned an undocumented status");
  require((started == rt::StepStatus::kOk) == loop.observer().initialized(), "start's status and the observer disagree");
  std::array<T, 2> kept{};  // the y the next odometry tick steps with
  bool has_kept = false;
  for (int tick = 0; tick < 4096 && bytes.has(kRecord); ++tick) {
    std::array<T, 2> y{static_cast<T>(bytes.number()), static_cast<T>(bytes.number())};
    const std::array<T, 2> odometry{static_cast<T>(bytes.number()), static_cast<T>(bytes.number())};
    const double pick = bytes.number();
    std::uint64_t pick_bits = 0;
    std::memcpy(&pick_bits, &pick, sizeof pick_bits);
    if (pick_bits & 2u) y[0] = std::numeric_limits<T>::quiet_NaN();
    if (pick_bits & 4u) y[1] = std::numeric_limits<T>::quiet_NaN();
    const auto before = snapshot<T>(loop.observer());
    rt::TickResult<T> result;
    std::array<T, 2> stepped_with = y;
    bool stepped_known = true;
    if (std::signbit(pick)) {
      stepped_with = kept;
      stepped_known = has_kept;
      result = loop.tick(y, odometry);
      kept = y;
      has_kept = loop.observer().initialized();
    } else if (pick_bits & 1u) {
      result = loop.decide();
      require(snapshot<T>(loop.observer()) == before, "decide() changed the observer's state");
      const rt::StepStatus observed = loop.observe(y, odometry);
      if (result.follower != rt::StepStatus::kNotInitialized) {
        result.observer = observed;
      } else {
        require(observed == rt::StepStatus::kNotInitialized, "observe() before start did not say so");
      }
      has_kept = false;
    } else {
      result = loop.tick(y);
      has_kept = false;
    }
    const auto after = snapshot<T>(loop.observer());

    require(finite(after.x_hat) && finite(after.w) && finite(after.w_hat) && finite(after.theta_hat),
            "the observer holds a non-finite state");
    require(std::isfinite(result.command.v) && std::isfinite(result.command.delta), "a non-finite command");
    require(result.command.v >= T(0) && result.command.v <= gains.vehicle.v_max, "a speed outside [0, v_max]");
    require(std::fabs(result.command.delta) <= gains.vehicle.delta_max, "a steering angle beyond delta_max");

    switch (result.follower) {
      case rt::StepStatus::kOk:
        require(result.command.v > T(0), "follower kOk with v = 0");
        require(std::isfinite(result.projection.d) && std::isfinite(result.projection.psi), "a non-finite projection");
        break;
      case rt::StepStatus::kPathEnd:
        require(open_path, "kPathEnd on a closed path");
        [[fallthrough]];
      case rt::StepStatus::kNotInitialized:
        require(result.command.v == T(0) && result.command.delta == T(0), "no stop with kPathEnd / kNotInitialized");
        break;
      case rt::StepStatus::kInputNotFinite:
        break;  // the safe command; the observer's estimate is finite, so this is the tracker's overflow
      default:
        require(false, "an undocumented follower status");
    }
    if (stepped_known && rt::observer_stepped(result.observer) && result.follower != rt::StepStatus::kNotInitialized) {
      require(result.observer == sampled_status(stepped_with), "the status does not match the finite channels of y");
    }
    switch (result.observer) {
      case rt::StepStatus::kOk:
      case rt::StepStatus::kMeasurementPartial:
        break;
      case rt::StepStatus::kMeasurementNotFinite:
        require(std::memcmp(&before.theta_hat, &after.theta_hat, sizeof before.theta_hat) == 0,
                "theta^ changed on a dropped measurement");
        break;
      case rt::StepStatus::kInputNotFinite:
      case rt::StepStatus::kNumericalFailure:
      case rt::StepStatus::kNotInitialized:
        require(before == after, "the observer's state changed on a refused step");
        break;
      default:
        require(false, "an undocumented observer status");
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const bool open_path = (data[0] & 2) != 0;
  if (data[0] & 1) {
    run<float>(Bytes(data, size), open_path);
  } else {
    run<double>(Bytes(data, size), open_path);
  }
  return 0;
}
