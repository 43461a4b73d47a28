#pragma once
// One control tick of a car-like vehicle: the call sequence a firmware runs every dt
// (docs/firmware.md), written once. The simulator (sim/src/simulation.cpp), the firmware examples
// and the ARM replay all call this class: decide() and observe() are the two halves of a tick, with
// the simulator's recording and plant step in between.
#include <cstddef>

#include "spoofguard/runtime/alarm.hpp"
#include "spoofguard/runtime/controller.hpp"
#include "spoofguard/runtime/follower.hpp"
#include "spoofguard/runtime/gains.hpp"
#include "spoofguard/runtime/observer.hpp"
#include "spoofguard/runtime/path.hpp"
#include "spoofguard/runtime/status.hpp"

namespace spoofguard::runtime {

/// What one tick did.
template <typename Scalar>
struct TickResult {
  Command<Scalar> command;            ///< to apply now, until the next tick: u_k = [v, delta]
  PathProjection<Scalar> projection;  ///< the steered pose (x^_k, or decide's argument) projected on the path (d, psi of (2))
  StepStatus follower = StepStatus::kOk;  ///< PathFollower::step: kOk, kPathEnd (stop), or a safe command
  StepStatus observer = StepStatus::kOk;  ///< Observer::step of this tick: kOk, kMeasurementPartial (some
                                          ///< channels skipped), kMeasurementNotFinite (predicted only), ...
  bool alarm = false;                 ///< AttackAlarm on theta^_k
  /// Odometry tick only: the odometry of the elapsed interval was not finite (a wheel-encoder
  /// glitch), so the deferred step used the command applied over that interval instead; `observer`
  /// is that step's status.
  bool odometry_rejected = false;
};

/// Observer (21)/(22) + path follower (2), (15)-(16) + attack alarm, fed back through the estimate.
/// A tick is two halves:
///
///   decide():        u_k = follower(x^_k)          the command from the estimate held for step k
///                    alarm.update(theta^_k)
///   observe(y_k, u): observer.step(y_k, u)         x^_{k+1}, theta^_{k+1}; u = the input over [k, k+1]
///
/// and the firmware calls one of two ticks every dt (docs/firmware.md):
///
///   tick(y_k)                      commanded input as odometry: decide(), then observe(y_k, u_k).
///   tick(y_k, u^meas_[k-1,k])      measured odometry (wheel speed, steering angle) over the interval
///                                  that just elapsed: observe(y_{k-1}, u^meas_[k-1,k]) with the
///                                  measurement kept from the previous tick, then decide(), then keep
///                                  y_k. The observer's step from k-1 to k needs the input over
///                                  [k-1, k], which is measured only at k: deferring the step by one
///                                  tick makes it causal without lagging the input, so the estimates
///                                  are those of observe(y_{k-1}, u^meas_[k-1,k]) at k-1, one tick later
///                                  in where the step happens. The first tick after start() has no
///                                  elapsed interval (decide only).
///
/// A simulator calls decide(), moves the plant over [k, k+1], measures the odometry of that interval
/// and calls observe(y_k, odometry): the numbers of the odometry tick. The loop refers to the gains
/// and the path (neither is copied): both must outlive it. No heap, no exceptions: every failure is a StepStatus in the TickResult.
/// Use one kind of tick per run: tick(y) and observe() forget the measurement an odometry tick keeps.
template <typename Scalar, int N, int M, int Q, std::size_t PathCapacity>
class ControlLoop {
 public:
  using GainsType = Gains<Scalar, N, M, Q>;
  using ObserverType = Observer<Scalar, N, M, Q>;
  using PathType = Path<Scalar, PathCapacity>;
  using OutputVector = typename ObserverType::OutputVector;
  using StateVector = typename ObserverType::StateVector;
  using Input = typename ObserverType::Input;

  /// The loop refers to the gains and to the path: the observer and the alarm keep pointers to
  /// the gains (matrices and alarm parameters), the tracker to the path. Only the follower's
  /// controller copies gains.vehicle and gains.controller (five scalars). In firmware the gains are
  /// the constexpr kGains of the generated header (flash), the path a static object. Both must
  /// outlive the loop; a temporary of either does not compile.
  ControlLoop(const GainsType& gains, const PathType& path) noexcept
      : observer_(gains), follower_(path, gains.vehicle, gains.controller), alarm_(gains.alarm) {}
  ControlLoop(const GainsType& gains, const PathType&& path) = delete;
  ControlLoop(const GainsType&& gains, const PathType& path) = delete;
  ControlLoop(const GainsType&& gains, const PathType&& path) = delete;

  /// Observer::initialize from the first (unattacked) measurement and a prior pose; on success the
  /// alarm and the follower start afresh and no measurement is kept (the next odometry tick has no
  /// elapsed interval); on failure nothing changes (the status says why). y0 must be complete (every
  /// channel finite, else kMeasurementNotFinite): a loop with a slower channel calls start() on
  /// every tick until it returns kOk, i.e. it waits for the first tick at which every channel has a
  /// sample; the ticks before are stops (kNotInitialized).
  StepStatus start(const OutputVector& y0, const StateVector& prior) noexcept {
    const StepStatus status = observer_.initialize(y0, prior);
    if (status == StepStatus::kOk) {
      alarm_.reset();
      follower_.reset();
      has_kept_measurement_ = false;
    }
    return status;
  }

  /// The first half of a tick: the follower on the estimate x^_k, then the alarm on theta^_k.
  /// Before a successful start() there is no estimate to steer by: the command is a stop
  /// (v = 0, delta = 0) and both statuses are kNotInitialized. The observer status is kOk otherwise
  /// (decide does not step the observer).
  TickResult<Scalar> decide() noexcept { return decide_on(observer_.state_estimate()); }

  /// decide() steering by a pose the caller gives (measurement feedback: the controller is fed a
  /// measured pose, the alarm still reads theta^_k). Not initialized: a stop, as decide().
  TickResult<Scalar> decide(const StateVector& steering_pose) noexcept { return decide_on(steering_pose); }

  /// The second half: observer.step(y_k, input), input = what moved the vehicle over [k, k+1]
  /// (the command, or the odometry of that interval). y_k may hold NaN in the channels with no
  /// sample (a dropout, a slower sensor not due): those channels are skipped and the others
  /// correct (kMeasurementPartial); with every channel NaN the observer predicts only
  /// (kMeasurementNotFinite).
  StepStatus observe(const OutputVector& y, const Input& input) noexcept {
    has_kept_measurement_ = false;  // stepped by hand: a kept y_{k-1} would be stale
    return observer_.step(y, input);
  }

  /// One tick with the commanded input as odometry: decide(), then observe(y_k, u_k). y_k may hold
  /// NaN in channels with no sample (observe()): the command still comes.
  TickResult<Scalar> tick(const OutputVector& y) noexcept {
    TickResult<Scalar> result = decide();
    if (result.follower == StepStatus::kNotInitialized) return result;
    result.observer = observe(y, Input{result.command.v, result.command.delta});
    return result;
  }

  /// One tick with measured odometry over the interval that just elapsed (the class comment): the
  /// deferred observer step with the kept measurement, decide(), keep y. result.observer is the
  /// deferred step's status (kOk on the first tick after start(), which has no step).
  /// A non-finite odometry loses no interval: the deferred step then uses the command applied over
  /// it (result.odometry_rejected).
  TickResult<Scalar> tick(const OutputVector& y, const Input& odometry_over_elapsed_interval) noexcept {
    return odometry_tick(y, odometry_over_elapsed_interval, nullptr);
  }

  /// The odometry tick steering by a pose the caller gives (measurement feedback), as decide(pose).
  TickResult<Scalar> tick(const OutputVector& y, const Input& odometry_over_elapsed_interval,
                          const StateVector& steering_pose) noexcept {
    return odometry_tick(y, odometry_over_elapsed_interval, &steering_pose);
  }

  const ObserverType& observer() const noexcept { return observer_; }
  ObserverType& observer() noexcept { return observer_; }
  const PathFollower<Scalar, PathCapacity>& follower() const noexcept { return follower_; }
  /// The follower, to tune its tracker (PathTracker::set_reacquire_distance).
  PathFollower<Scalar, PathCapacity>& follower() noexcept { return follower_; }
  const AttackAlarm<Scalar>& alarm() const noexcept { return alarm_; }

 private:
  TickResult<Scalar> odometry_tick(const OutputVector& y, const Input& odometry,
                                   const StateVector* steering_pose) noexcept {
    StepStatus stepped = StepStatus::kOk;
    bool rejected = false;
    if (observer_.initialized() && has_kept_measurement_) {
      stepped = observer_.step(kept_measurement_, odometry);
      if (stepped == StepStatus::kInputNotFinite) {  // the state is unchanged: step on the command
        rejected = true;
        stepped = observer_.step(kept_measurement_, applied_command_);
      }
    }
    TickResult<Scalar> result = steering_pose ? decide_on(*steering_pose) : decide();
    if (result.follower == StepStatus::kNotInitialized) return result;
    result.observer = stepped;
    result.odometry_rejected = rejected;
    kept_measurement_ = y;
    applied_command_ = Input{result.command.v, result.command.delta};
    has_kept_measurement_ = true;
    return result;
  }

  TickResult<Scalar> decide_on(const StateVector& steering_pose) noexcept {
    TickResult<Scalar> result;
    if (!observer_.initialized()) {
      result.command = Command<Scalar>{Scalar(0), Scalar(0), false};
      result.follower = StepStatus::kNotInitialized;
      result.observer = StepStatus::kNotInitialized;
      return result;
    }
    result.follower = follower_.step(steering_pose, result.command, result.projection);
    result.alarm = alarm_.update(observer_.attack_estimate());
    return result;
  }

  ObserverType observer_;
  PathFollower<Scalar, PathCapacity> follower_;
  AttackAlarm<Scalar> alarm_;
  OutputVector kept_measurement_{};  ///< y_{k-1} for the deferred step of the odometry tick (NaN: dropped)
  Input applied_command_{};          ///< u_{k-1}, the command over the elapsed interval (odometry fallback)
  bool has_kept_measurement_ = false;
};

}  // namespace spoofguard::runtime
