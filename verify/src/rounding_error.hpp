#pragma once
// Floating-point rounding bounds shared by the certificates (docs/math.md, "Rounding"): the unit
// roundoff of IEEE double and Higham's gamma_k, the relative error of k successive roundings
// (Accuracy and Stability of Numerical Algorithms, lemma 3.1). Private to verify.

namespace spoofguard::verify {

inline constexpr double kUnitRoundoff = 0x1p-53;  // u for IEEE double, round to nearest
// Every bound is itself evaluated in floating point; a relative error of (N + 10) u in evaluating
// it is covered by this factor (N < 10^13).
inline constexpr double kBoundSafety = 1.01;

/// gamma_k = k u / (1 - k u), for k u < 1.
inline double gamma(double k) {
  const double ku = k * kUnitRoundoff;
  return ku / (1.0 - ku);
}

}  // namespace spoofguard::verify
