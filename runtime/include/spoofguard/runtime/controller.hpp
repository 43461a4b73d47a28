#pragma once
// Path-following law (15)-(16) of Theorem 1 with the errata of docs/math.md 3 (signed d, psi relative to
// the path heading) and the saturation of Assumption 2. follower.hpp feeds it from a PathTracker.

#include <cmath>
#include <cstddef>

#include "spoofguard/runtime/gains.hpp"
#include "spoofguard/runtime/status.hpp"
#include "spoofguard/runtime/vector.hpp"

namespace spoofguard::runtime {

/// sinc(x) = sin(x) / x with sinc(0) = 1 (docs/math.md 2.2). For |x| < 0.1 the Taylor series
/// 1 - x^2/3! + x^4/5! - x^6/7! + x^8/9! (truncation < x^10/11! < 3e-18) is used, so there is no
/// division near 0; elsewhere sin(x) / x. Non-finite x gives NaN.
template <typename Scalar>
inline Scalar sinc(Scalar x) noexcept {
  constexpr Scalar kTaylorLimit = static_cast<Scalar>(0.1);
  if (std::fabs(x) < kTaylorLimit) {
    const Scalar x2 = x * x;
    return Scalar(1) -
           x2 / Scalar(6) *
               (Scalar(1) - x2 / Scalar(20) * (Scalar(1) - x2 / Scalar(42) * (Scalar(1) - x2 / Scalar(72))));
  }
  return std::sin(x) / x;
}

/// Command to the vehicle: traction speed v [m/s] and steering angle delta [rad].
template <typename Scalar>
struct Command {
  Scalar v = 0;
  Scalar delta = 0;
  bool saturated = false;  ///< (16) asked for |delta| > delta_max and was clipped (Assumption 2)
};

/// (15)-(16): v = v_max / (1 + k_d |d| + k_psi |psi|),
/// delta = sat(-atan((l / v) (k_psi psi + v d sinc psi)), delta_max).
///
/// Guarantees for every input: v and delta finite, v >= min_speed() > 0, |delta| <= delta_max.
/// - v is clamped below at min_speed() = kMinSpeedFraction * v_max, so a huge |d| (or an overflow
///   of k_d |d| to +inf) never makes v zero;
/// - psi is wrapped to (-pi, pi] first (the law is meant for the wrapped angle);
/// - non-finite d or psi: returns kInputNotFinite and safe_command() = {min_speed(), 0};
/// - parameters that are non-finite or out of range (l, v_max <= 0, k_d, k_psi < 0,
///   delta_max not in (0, pi/2)): kInvalidParameters and {kFallbackSpeed, 0}.
template <typename Scalar>
class PathFollowingController {
 public:
  static constexpr Scalar kMinSpeedFraction = static_cast<Scalar>(1e-9);
  static constexpr Scalar kFallbackSpeed = static_cast<Scalar>(1e-9);  ///< [m/s], invalid parameters

  PathFollowingController(const VehicleParameters<Scalar>& vehicle,
                          const ControllerParameters<Scalar>& gains) noexcept
      : vehicle_(vehicle), gains_(gains) {
    const Scalar half_pi = detail::kPi<Scalar> / Scalar(2);
    valid_ = std::isfinite(vehicle.wheelbase) && std::isfinite(vehicle.v_max) &&
             std::isfinite(vehicle.delta_max) && std::isfinite(gains.k_d) &&
             std::isfinite(gains.k_psi) && vehicle.wheelbase > Scalar(0) &&
             vehicle.v_max > Scalar(0) && vehicle.delta_max > Scalar(0) &&
             vehicle.delta_max < half_pi && gains.k_d >= Scalar(0) && gains.k_psi >= Scalar(0);
    min_speed_ = valid_ ? kMinSpeedFraction * vehicle.v_max : kFallbackSpeed;
    if (!(min_speed_ > Scalar(0))) min_speed_ = kFallbackSpeed;
  }

  bool parameters_valid() const noexcept { return valid_; }
  Scalar min_speed() const noexcept { return min_speed_; }
  const VehicleParameters<Scalar>& vehicle() const noexcept { return vehicle_; }
  const ControllerParameters<Scalar>& gains() const noexcept { return gains_; }

  /// Slowest forward motion, wheels straight: what the controller commands without usable input.
  Command<Scalar> safe_command() const noexcept { return Command<Scalar>{min_speed_, Scalar(0), false}; }

  /// (15)-(16) then saturation. `out` is always written.
  StepStatus compute(Scalar d, Scalar psi, Command<Scalar>& out) const noexcept {
    if (!valid_) {
      out = safe_command();
      return StepStatus::kInvalidParameters;
    }
    if (!std::isfinite(d) || !std::isfinite(psi)) {
      out = safe_command();
      return StepStatus::kInputNotFinite;
    }
    psi = wrap_angle(psi);
    // (15): the denominator is >= 1; it may overflow to +inf, then v = 0 and the clamp applies.
    const Scalar denom = Scalar(1) + gains_.k_d * std::fabs(d) + gains_.k_psi * std::fabs(psi);
    Scalar v = vehicle_.v_max / denom;
    if (!(v >= min_speed_)) v = min_speed_;
    // (16): (l / v)(k_psi psi + v d sinc psi) = l (k_psi psi / v + d sinc psi). The first term is
    // finite (|psi| <= pi, v >= min_speed); the second may be +-inf, atan(+-inf) = +-pi/2.
    const Scalar arg = vehicle_.wheelbase * (gains_.k_psi * psi / v + d * sinc(psi));
    Scalar delta = -std::atan(arg);
    if (!std::isfinite(delta)) {  // unreachable with valid parameters; kept as a guard
      out = Command<Scalar>{v, Scalar(0), false};
      return StepStatus::kNumericalFailure;
    }
    bool saturated = false;
    if (delta > vehicle_.delta_max) {
      delta = vehicle_.delta_max;
      saturated = true;
    } else if (delta < -vehicle_.delta_max) {
      delta = -vehicle_.delta_max;
      saturated = true;
    }
    out = Command<Scalar>{v, delta, saturated};
    return StepStatus::kOk;
  }

 private:
  VehicleParameters<Scalar> vehicle_;
  ControllerParameters<Scalar> gains_;
  Scalar min_speed_ = kFallbackSpeed;
  bool valid_ = false;
};

}  // namespace spoofguard::runtime
