#pragma once
// Attack-resilient observer: the augmented model (9)-(12), the observer (21) with the errata of
// docs/math.md 3.2 (+ sign, correction acts on h - Ca z^ = w - w^) and the REALIZABLE attack update (22)
// derived in docs/math.md 4.3 (it reads only data available on board, never the true state).

#include <array>
#include <cmath>
#include <cstddef>

#include "spoofguard/runtime/car_like.hpp"
#include "spoofguard/runtime/gains.hpp"
#include "spoofguard/runtime/status.hpp"
#include "spoofguard/runtime/vector.hpp"

namespace spoofguard::runtime {

/// Observer<Scalar, N, M, Q, Dynamics>: N states, M outputs, Q attack channels, p = N + M.
///
/// Dynamics provides kStates (== N), Input (a Vector<Scalar, kInputs>) and
/// `Vector<Scalar, N> f(const Vector<Scalar, N>& x, const Input& u) const noexcept`, the
/// nonlinear part of (7) (x_{k+1} = A x_k + f(x_k, u_k)); CarLikeDynamics is the default.
///
/// Held state (all finite, always): x^_k (N), the on-board filter state w_k (M, (9) driven by the
/// measurement), its estimate w^_k (M) and theta^_k (Q). step(y_k, u_k) is a one-step predictor:
/// the estimates held at step k are the ones the controller uses at step k; step() then moves them
/// to k+1:
///
///   r_k         = A_ft (y_k - C x^_k - Phi theta^_k)                                  realizable (22)
///   z^_{k+1}    = Aa z^_k + fa(x^_k, u_k) + Phi_a theta^_k + K^-1 L^T (w_k - w^_k)      (21), errata
///   theta^_{k+1} = theta^_k + Gamma_w r_k                                              realizable (22)
///   w_{k+1}     = (I - A_ft) w_k + A_ft y_k                                             (9) with y
///
/// A non-finite channel y_j of y_k is a channel not sampled at step k: it is skipped alone, the
/// others still correct (step(); docs/math.md 4.6). Multi-rate sensors pass NaN in the channels
/// that are not due.
///
/// with z = [x; w], Aa = [A 0; A_ft C, I - A_ft], Phi_a = [0; A_ft Phi], fa = [f; 0] (11),
/// K^-1 L^T = gains.correction_gain (p x M) and Gamma_w = the last M columns of
/// gains.attack_gain = Phi_a^T Xi (Q x p); the first N columns multiply the x-block of the
/// residual, which is identically 0 (docs/math.md 4.3), so they are not used.
template <typename Scalar, int N, int M, int Q, typename Dynamics = CarLikeDynamics<Scalar>>
class Observer {
  static_assert(N >= 1 && M >= 1 && Q >= 1, "sizes must be positive");
  static_assert(Dynamics::kStates == N, "Dynamics::kStates must equal N");

 public:
  using GainsType = Gains<Scalar, N, M, Q>;
  using StateVector = Vector<Scalar, N>;
  using OutputVector = Vector<Scalar, M>;
  using AttackVector = Vector<Scalar, Q>;
  using Input = typename Dynamics::Input;
  static constexpr int kStates = N;
  static constexpr int kOutputs = M;
  static constexpr int kAttacks = Q;
  static constexpr int kAugmented = N + M;

  /// Dynamics built as Dynamics(gains.dt, gains.vehicle.wheelbase) (CarLikeDynamics).
  /// The observer refers to `gains` (it does not copy them): in firmware, the constexpr kGains of
  /// the generated header, which stays in flash; on a host, a Gains that outlives the observer.
  explicit Observer(const GainsType& gains) noexcept
      : gains_(&gains), dynamics_(gains.dt, gains.vehicle.wheelbase) {
    valid_ = check_gains();
  }
  Observer(const GainsType& gains, const Dynamics& dynamics) noexcept
      : gains_(&gains), dynamics_(dynamics) {
    valid_ = check_gains();
  }
  /// Temporary gains would dangle: a Gains rvalue does not compile.
  explicit Observer(const GainsType&& gains) = delete;
  Observer(const GainsType&& gains, const Dynamics& dynamics) = delete;

  /// Initialization from the first (unattacked) measurement y_0 and a prior x_prior:
  /// x^_0 = x_prior + C^+ (y_0 - C x_prior) (gains.initial_state_map = C^+), w^_0 = C x^_0
  /// (consistent with Ca z^), theta^_0 = 0, w_0 = y_0. Non-finite y_0: kMeasurementNotFinite,
  /// non-finite x_prior: kInputNotFinite; in both cases (and on kNumericalFailure) the observer
  /// is left as it was.
  StepStatus initialize(const OutputVector& y0, const StateVector& x_prior) noexcept {
    if (!valid_) return StepStatus::kInvalidParameters;
    if (!detail::all_finite(y0)) return StepStatus::kMeasurementNotFinite;
    if (!detail::all_finite(x_prior)) return StepStatus::kInputNotFinite;
    const OutputVector cx_prior = mul_C(x_prior);
    StateVector x0;
    for (int i = 0; i < N; ++i) {
      Scalar acc = x_prior[ix(i)];
      for (int j = 0; j < M; ++j) acc += gains_->initial_state_map[i][j] * (y0[ix(j)] - cx_prior[ix(j)]);
      x0[ix(i)] = acc;
    }
    const OutputVector wh0 = mul_C(x0);
    if (!detail::all_finite(x0) || !detail::all_finite(wh0)) return StepStatus::kNumericalFailure;
    x_hat_ = x0;
    w_hat_ = wh0;
    w_ = y0;
    theta_hat_.fill(Scalar(0));
    initialized_ = true;
    return StepStatus::kOk;
  }

  /// Sets the whole state (restore from a checkpoint, tests). Rejects any non-finite value
  /// (kInputNotFinite, state unchanged). Marks the observer initialized.
  StepStatus set_state(const StateVector& x_hat, const OutputVector& w, const OutputVector& w_hat,
                       const AttackVector& theta_hat) noexcept {
    if (!valid_) return StepStatus::kInvalidParameters;
    if (!detail::all_finite(x_hat) || !detail::all_finite(w) || !detail::all_finite(w_hat) ||
        !detail::all_finite(theta_hat)) {
      return StepStatus::kInputNotFinite;
    }
    x_hat_ = x_hat;
    w_ = w;
    w_hat_ = w_hat;
    theta_hat_ = theta_hat;
    initialized_ = true;
    return StepStatus::kOk;
  }

  /// One step: (21) with the errata, realizable (22), (9). See the class comment.
  /// Each channel j of y_k is used only if it is finite (docs/math.md 4.6, the mask D_S of the
  /// sample set S): a missing channel contributes no innovation (e_j = w_j - w^_j is taken as 0 in
  /// the correction K^-1 L^T e) and the predicted measurement y^_j = [C x^_k + Phi theta^_k]_j stands
  /// in for y_j in the residual r = A_ft (y - y^) of (22) and in the filter (9). The other channels
  /// correct as usual. Statuses:
  /// - kOk: every channel finite;
  /// - kMeasurementPartial: some channels non-finite, at least one finite: those skipped, the rest
  ///   corrected;
  /// - kMeasurementNotFinite: every channel non-finite: no correction term, theta^ unchanged, the
  ///   prediction z^_{k+1} = Aa z^_k + fa + Phi_a theta^_k is kept, and w advances with y^_k in place
  ///   of y_k (the per-channel rule with S empty);
  /// - kInputNotFinite (u_k has a NaN/Inf), kNotInitialized, kInvalidParameters: state unchanged;
  /// - kNumericalFailure: the update overflowed; state unchanged.
  StepStatus step(const OutputVector& y, const Input& u) noexcept {
    if (!valid_) return StepStatus::kInvalidParameters;
    if (!initialized_) return StepStatus::kNotInitialized;
    if (!detail::all_finite(u)) return StepStatus::kInputNotFinite;
    // the sample set S of this step: the finite channels (docs/math.md 4.6)
    std::array<bool, static_cast<std::size_t>(M)> sampled{};
    int sampled_count = 0;
    for (int i = 0; i < M; ++i) {
      sampled[ix(i)] = std::isfinite(y[ix(i)]);
      sampled_count += sampled[ix(i)] ? 1 : 0;
    }

    // predicted measurement y^_k = C x^_k + Phi theta^_k (the Ca z + Phi theta part of (9))
    const OutputVector cx = mul_C(x_hat_);
    OutputVector y_hat;
    for (int i = 0; i < M; ++i) {
      Scalar acc = cx[ix(i)];
      for (int j = 0; j < Q; ++j) acc += gains_->Phi[i][j] * theta_hat_[ix(j)];
      y_hat[ix(i)] = acc;
    }
    // the measurement the step uses: y_j where sampled, y^_j in place of a missing channel
    // (D_S y + (I - D_S) y^)
    OutputVector y_used;
    for (int i = 0; i < M; ++i) y_used[ix(i)] = sampled[ix(i)] ? y[ix(i)] : y_hat[ix(i)];
    // innovation of (21): h_k - Ca z^_k = w_k - w^_k, masked: D_S (w_k - w^_k)
    OutputVector e;
    for (int i = 0; i < M; ++i) e[ix(i)] = sampled[ix(i)] ? w_[ix(i)] - w_hat_[ix(i)] : Scalar(0);

    // (21), x-block: A x^ + f(x^, u) + [K^-1 L^T]_x D_S (w - w^)
    const StateVector fx = dynamics_.f(x_hat_, u);
    StateVector x_next;
    for (int i = 0; i < N; ++i) {
      Scalar acc = fx[ix(i)];
      for (int j = 0; j < N; ++j) acc += gains_->A[i][j] * x_hat_[ix(j)];
      for (int j = 0; j < M; ++j) acc += gains_->correction_gain[i][j] * e[ix(j)];
      x_next[ix(i)] = acc;
    }
    // (21), w-block: A_ft C x^ + (I - A_ft) w^ + A_ft Phi theta^ + [K^-1 L^T]_w D_S (w - w^)
    //              = w^ + A_ft (y^ - w^) + [K^-1 L^T]_w D_S (w - w^)
    OutputVector w_hat_next;
    for (int i = 0; i < M; ++i) {
      Scalar acc = w_hat_[ix(i)];
      for (int j = 0; j < M; ++j) {
        acc += gains_->A_ft[i][j] * (y_hat[ix(j)] - w_hat_[ix(j)]) +
               gains_->correction_gain[N + i][j] * e[ix(j)];
      }
      w_hat_next[ix(i)] = acc;
    }
    // realizable (22): theta^ + Gamma_w A_ft D_S (y - y^); with no channel sampled the residual is
    // 0 and theta^ is held as it is (not added to, so that a -0 stays -0)
    AttackVector theta_next = theta_hat_;
    if (sampled_count > 0) {
      OutputVector r;
      for (int i = 0; i < M; ++i) {
        Scalar acc = Scalar(0);
        for (int j = 0; j < M; ++j) acc += gains_->A_ft[i][j] * (y_used[ix(j)] - y_hat[ix(j)]);
        r[ix(i)] = acc;
      }
      for (int q = 0; q < Q; ++q) {
        Scalar acc = theta_hat_[ix(q)];
        for (int j = 0; j < M; ++j) acc += gains_->attack_gain[q][N + j] * r[ix(j)];
        theta_next[ix(q)] = acc;
      }
    }
    // (9) on board: w + A_ft (y - w) = (I - A_ft) w + A_ft y, with y^_j in place of a missing y_j
    OutputVector w_next;
    for (int i = 0; i < M; ++i) {
      Scalar acc = w_[ix(i)];
      for (int j = 0; j < M; ++j) acc += gains_->A_ft[i][j] * (y_used[ix(j)] - w_[ix(j)]);
      w_next[ix(i)] = acc;
    }

    if (!detail::all_finite(x_next) || !detail::all_finite(w_hat_next) ||
        !detail::all_finite(theta_next) || !detail::all_finite(w_next)) {
      return StepStatus::kNumericalFailure;
    }
    x_hat_ = x_next;
    w_hat_ = w_hat_next;
    theta_hat_ = theta_next;
    w_ = w_next;
    if (sampled_count == M) return StepStatus::kOk;
    return sampled_count == 0 ? StepStatus::kMeasurementNotFinite : StepStatus::kMeasurementPartial;
  }

  /// Forgets the state (step() returns kNotInitialized until initialize() or set_state()).
  void reset() noexcept {
    x_hat_.fill(Scalar(0));
    w_.fill(Scalar(0));
    w_hat_.fill(Scalar(0));
    theta_hat_.fill(Scalar(0));
    initialized_ = false;
  }

  const StateVector& state_estimate() const noexcept { return x_hat_; }   ///< x^_k
  const OutputVector& filter_state() const noexcept { return w_; }        ///< w_k, (9) from y
  const OutputVector& filter_estimate() const noexcept { return w_hat_; } ///< w^_k
  const AttackVector& attack_estimate() const noexcept { return theta_hat_; }  ///< theta^_k
  /// C x^_k + Phi theta^_k: the measurement the observer expects at step k.
  OutputVector predicted_measurement() const noexcept {
    OutputVector out = mul_C(x_hat_);
    for (int i = 0; i < M; ++i) {
      for (int j = 0; j < Q; ++j) out[ix(i)] += gains_->Phi[i][j] * theta_hat_[ix(j)];
    }
    return out;
  }

  bool initialized() const noexcept { return initialized_; }
  /// All gains finite and dt > 0 (checked once at construction).
  bool parameters_valid() const noexcept { return valid_; }
  const GainsType& gains() const noexcept { return *gains_; }
  const Dynamics& dynamics() const noexcept { return dynamics_; }

 private:
  static constexpr std::size_t ix(int i) noexcept { return static_cast<std::size_t>(i); }

  OutputVector mul_C(const StateVector& x) const noexcept {
    OutputVector out;
    for (int i = 0; i < M; ++i) {
      Scalar acc = Scalar(0);
      for (int j = 0; j < N; ++j) acc += gains_->C[i][j] * x[ix(j)];
      out[ix(i)] = acc;
    }
    return out;
  }

  bool check_gains() const noexcept {
    const GainsType& g = *gains_;
    return std::isfinite(g.dt) && g.dt > Scalar(0) && detail::all_finite(g.A) &&
           detail::all_finite(g.C) && detail::all_finite(g.Phi) && detail::all_finite(g.A_ft) &&
           detail::all_finite(g.correction_gain) && detail::all_finite(g.attack_gain) &&
           detail::all_finite(g.initial_state_map);
  }

  const GainsType* gains_;  // not owned: the gains outlive the observer (flash in firmware)
  Dynamics dynamics_;
  StateVector x_hat_{};
  OutputVector w_{};
  OutputVector w_hat_{};
  AttackVector theta_hat_{};
  bool valid_ = false;
  bool initialized_ = false;
};

}  // namespace spoofguard::runtime
