#pragma once
// The steps a mode of modulus rho needs to shrink below a residual r twice over (docs/verify.md,
// (V9) for the leak's step runs with r = 1e-9, (V11) for the printed error's envelope with r = 0.01):
// ceil(2 ln r / ln rho), at least `floor_steps`, clamped to 1e15 so that the count stays a finite
// integer however close rho is to 1. Callers decide rho >= 1 (no count exists) themselves.
#include <algorithm>
#include <cmath>

namespace spoofguard::verify::detail {

// |lambda| >= 1 - this: a mode on or outside the unit circle (checks identifiability and realizable).
inline constexpr double kUnitCircleTolerance = 1e-9;

inline long long steps_to_shrink_twice(double residual, double modulus, double floor_steps) {
  if (modulus <= 0) return static_cast<long long>(std::ceil(floor_steps));  // gone after one step
  const double k = 2.0 * std::log(residual) / std::log(modulus);
  return static_cast<long long>(std::ceil(std::min(std::max(k, floor_steps), 1e15)));
}

}  // namespace spoofguard::verify::detail
