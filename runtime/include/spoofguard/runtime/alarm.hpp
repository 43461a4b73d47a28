#pragma once
// Attack alarm on the attack estimate theta^ of (22), with hysteresis.

#include <array>
#include <cmath>
#include <cstddef>

#include "spoofguard/runtime/gains.hpp"

namespace spoofguard::runtime {

/// Raised when |theta^| (Euclidean norm) > threshold for on_steps consecutive updates; cleared when
/// |theta^| < clear_threshold for off_steps consecutive updates. Between the two thresholds the
/// alarm keeps its state and the pending count restarts. A non-finite input changes nothing
/// (neither the state nor the counters). on_steps, off_steps < 1 are treated as 1.
template <typename Scalar>
class AttackAlarm {
 public:
  /// The alarm refers to `params` (the gains' `alarm`, in flash in firmware), it does not copy
  /// them: they must outlive the alarm, and a temporary does not compile.
  explicit AttackAlarm(const AlarmParameters<Scalar>& params) noexcept : params_(&params) {}
  explicit AttackAlarm(const AlarmParameters<Scalar>&& params) = delete;

  /// Update with the norm |theta^|. Returns raised().
  bool update_norm(Scalar norm) noexcept {
    if (!std::isfinite(norm)) return raised_;
    if (!raised_) {
      count_ = norm > params_->threshold ? count_ + 1 : 0;
      if (count_ >= at_least_one(params_->on_steps)) {
        raised_ = true;
        count_ = 0;
      }
    } else {
      count_ = norm < params_->clear_threshold ? count_ + 1 : 0;
      if (count_ >= at_least_one(params_->off_steps)) {
        raised_ = false;
        count_ = 0;
      }
    }
    return raised_;
  }

  /// Update with theta^ itself (the observer's attack_estimate()). Returns raised().
  template <std::size_t K>
  bool update(const std::array<Scalar, K>& theta_hat) noexcept {
    Scalar sum = Scalar(0);
    Scalar max_abs = Scalar(0);
    for (std::size_t i = 0; i < K; ++i) {
      if (!std::isfinite(theta_hat[i])) return raised_;
      const Scalar a = std::fabs(theta_hat[i]);
      if (a > max_abs) max_abs = a;
      sum += a * a;
    }
    // a finite but huge theta^ may overflow the sum of squares: its max-norm is then far above
    // any threshold and is used instead
    return update_norm(std::isfinite(sum) ? std::sqrt(sum) : max_abs);
  }

  bool raised() const noexcept { return raised_; }
  /// Consecutive updates counted towards the next transition.
  int pending_steps() const noexcept { return count_; }
  void reset() noexcept {
    raised_ = false;
    count_ = 0;
  }
  const AlarmParameters<Scalar>& parameters() const noexcept { return *params_; }

 private:
  static int at_least_one(int steps) noexcept { return steps < 1 ? 1 : steps; }

  const AlarmParameters<Scalar>* params_;  // not owned (flash in firmware)
  int count_ = 0;
  bool raised_ = false;
};

}  // namespace spoofguard::runtime
