// Fuzz target: the runtime fed arbitrary measurements and odometry. The bytes are the run: byte 0
// picks the scalar (float or double); then records of 5 numbers (raw 8-byte patterns, so NaN,
// Inf, subnormals and 1e308 all come): the first is y_0 (2) and the prior pose (3), every later
// one y (2), odometry (v, delta) and a number whose sign says whether the odometry is used. The control loop (observer + follower + alarm) must
// keep its promises on every tick: state finite, command finite with 0 <= v <= v_max and
// |delta| <= delta_max, a status from the documented set; a crash or sanitizer report is a bug.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "../runtime/paper_gains_by_hand.hpp"
#include "spoofguard/runtime/control_loop.hpp"

namespace {

namespace rt = spoofguard::runtime;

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
void run(Bytes bytes) {
  static const auto gains = spoofguard::test_support::paper_gains_by_hand<T>();
  static const rt::Path<T, 8> path = [] {
    rt::Path<T, 8> square(/*closed=*/true);
    square.push_back(T(0), T(0));
    square.push_back(T(40), T(0));
    square.push_back(T(40), T(40));
    square.push_back(T(0), T(40));
    return square;
  }();
  rt::ControlLoop<T, 3, 2, 2, 8> loop(gains, path);
  constexpr std::size_t kRecord = 5 * sizeof(double);
  if (!bytes.has(kRecord)) return;
  const std::array<T, 2> y0{static_cast<T>(bytes.number()), static_cast<T>(bytes.number())};
  const std::array<T, 3> prior{static_cast<T>(bytes.number()), static_cast<T>(bytes.number()),
                               static_cast<T>(bytes.number())};
  const rt::StepStatus started = loop.start(y0, prior);
  require(started == rt::StepStatus::kOk || started == rt::StepStatus::kMeasurementNotFinite ||
              started == rt::StepStatus::kInputNotFinite || started == rt::StepStatus::kNumericalFailure,
          "start returned an undocumented status");
  for (int tick = 0; tick < 4096 && bytes.has(kRecord); ++tick) {
    const std::array<T, 2> y{static_cast<T>(bytes.number()), static_cast<T>(bytes.number())};
    const std::array<T, 2> odometry{static_cast<T>(bytes.number()), static_cast<T>(bytes.number())};
    const bool use_odometry = std::signbit(bytes.number());
    const rt::TickResult<T> result = use_odometry ? loop.tick(y, odometry) : loop.tick(y);
    const auto& observer = loop.observer();
    require(finite(observer.state_estimate()) && finite(observer.filter_state()) &&
                finite(observer.filter_estimate()) && finite(observer.attack_estimate()),
            "the observer holds a non-finite state");
    require(std::isfinite(result.command.v) && std::isfinite(result.command.delta), "a non-finite command");
    require(result.command.v >= T(0) && result.command.v <= gains.vehicle.v_max, "a speed outside [0, v_max]");
    require(std::fabs(result.command.delta) <= gains.vehicle.delta_max, "a steering angle beyond delta_max");
    require(result.follower != rt::StepStatus::kNumericalFailure && result.follower != rt::StepStatus::kNotInitialized,
            "an undocumented follower status");
    if (result.follower == rt::StepStatus::kOk) {
      require(std::isfinite(result.projection.d) && std::isfinite(result.projection.psi), "a non-finite projection");
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  if (data[0] & 1) {
    run<float>(Bytes(data, size));
  } else {
    run<double>(Bytes(data, size));
  }
  return 0;
}
