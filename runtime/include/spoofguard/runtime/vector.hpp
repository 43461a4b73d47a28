#pragma once
// Fixed-size vectors of the runtime (std::array, no heap) and the few helpers the units share.

#include <array>
#include <cmath>
#include <cstddef>

namespace spoofguard::runtime {

/// Column vector of K scalars.
template <typename Scalar, int K>
using Vector = std::array<Scalar, static_cast<std::size_t>(K)>;

namespace detail {

template <typename Scalar, std::size_t K>
inline bool all_finite(const std::array<Scalar, K>& v) noexcept {
  for (std::size_t i = 0; i < K; ++i) {
    if (!std::isfinite(v[i])) return false;
  }
  return true;
}

template <typename Scalar, std::size_t R, std::size_t C>
inline bool all_finite(const Scalar (&a)[R][C]) noexcept {
  for (std::size_t i = 0; i < R; ++i) {
    for (std::size_t j = 0; j < C; ++j) {
      if (!std::isfinite(a[i][j])) return false;
    }
  }
  return true;
}

template <typename Scalar>
constexpr Scalar kPi = static_cast<Scalar>(3.141592653589793238462643383279502884L);
template <typename Scalar>
constexpr Scalar kTwoPi = static_cast<Scalar>(6.283185307179586476925286766559005768L);

}  // namespace detail

/// Wraps an angle to (-pi, pi], where pi is the Scalar nearest to pi. Angles already in range are
/// returned unchanged (no trig, one compare); others use std::remainder (exact). A non-finite
/// angle is returned unchanged (NaN stays NaN): callers check isfinite.
template <typename Scalar>
inline Scalar wrap_angle(Scalar a) noexcept {
  constexpr Scalar pi = detail::kPi<Scalar>;
  constexpr Scalar two_pi = detail::kTwoPi<Scalar>;
  if (a > -pi && a <= pi) return a;
  if (!std::isfinite(a)) return a;
  Scalar r = std::remainder(a, two_pi);  // in [-pi, pi]
  if (r <= -pi) r += two_pi;             // -pi -> +pi
  if (r > pi) r = pi;                    // guard (cannot happen with IEEE remainder)
  return r;
}

}  // namespace spoofguard::runtime
