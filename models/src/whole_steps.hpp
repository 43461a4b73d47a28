#pragma once
// Sample periods and phases are declared in seconds and run in whole steps of dt (model files'
// [sensors] sample_period, scenario files' [noise] sample_period and sample_phase).
#include <algorithm>
#include <cmath>
#include <optional>

namespace spoofguard::models::detail {

/// `seconds` as a whole number of steps of `dt` (0 included), to a relative 1e-9 so that 0.2 / 0.05
/// passes; nullopt when it is not a whole multiple, not finite, negative or above `max_steps`.
inline std::optional<int> whole_steps(double seconds, double dt, double max_steps) {
  const double steps = seconds / dt;
  const double whole = std::round(steps);
  if (!(std::isfinite(steps) && whole >= 0 && whole <= max_steps &&
        std::fabs(steps - whole) <= 1e-9 * std::max(1.0, whole))) {
    return std::nullopt;
  }
  return static_cast<int>(whole);
}

}  // namespace spoofguard::models::detail
