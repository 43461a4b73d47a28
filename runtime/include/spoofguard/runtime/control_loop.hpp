#pragma once
// One control tick of a car-like vehicle: the call sequence a firmware runs every dt
// (docs/firmware.md), written once. The simulator (sim/src/simulation.cpp) runs the same
// sequence step by step with its recording in between; the firmware examples and the ARM replay
// use this class.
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
  PathProjection<Scalar> projection;  ///< the estimated pose x^_k projected on the path (d, psi of (2))
  StepStatus follower = StepStatus::kOk;  ///< PathFollower::step: kOk, kPathEnd (stop), or a safe command
  StepStatus observer = StepStatus::kOk;  ///< Observer::step: kOk, kMeasurementNotFinite (y_k skipped), ...
  bool alarm = false;                 ///< AttackAlarm on theta^_k
};

/// Observer (21)/(22) + path follower (2), (15)-(16) + attack alarm, fed back through the estimate:
///
///   tick(y_k):  u_k = follower(x^_k)          the command from the estimate held for step k
///               alarm.update(theta^_k)
///               observer.step(y_k, u_k)       x^_{k+1}, theta^_{k+1}
///
/// The observer's input is the command applied, so odometry is the commanded (v, delta). A vehicle
/// with measured wheel speed and steering angle calls tick(y_k, u_measured) after applying the
/// command of the previous tick (see tick below). Gains and path must outlive the loop. No heap,
/// no exceptions: every failure is a StepStatus in the TickResult.
template <typename Scalar, int N, int M, int Q, std::size_t PathCapacity>
class ControlLoop {
 public:
  using GainsType = Gains<Scalar, N, M, Q>;
  using ObserverType = Observer<Scalar, N, M, Q>;
  using PathType = Path<Scalar, PathCapacity>;
  using OutputVector = typename ObserverType::OutputVector;
  using StateVector = typename ObserverType::StateVector;
  using Input = typename ObserverType::Input;

  ControlLoop(const GainsType& gains, const PathType& path) noexcept
      : observer_(gains), follower_(path, gains.vehicle, gains.controller), alarm_(gains.alarm) {}
  /// The loop keeps a reference to the path: a temporary would dangle.
  ControlLoop(const GainsType& gains, const PathType&& path) = delete;

  /// Observer::initialize from the first (unattacked) measurement and a prior pose; on success the
  /// alarm and the follower start afresh, on failure nothing changes (the status says why).
  StepStatus start(const OutputVector& y0, const StateVector& prior) noexcept {
    const StepStatus status = observer_.initialize(y0, prior);
    if (status == StepStatus::kOk) {
      alarm_.reset();
      follower_.reset();
    }
    return status;
  }

  /// One tick with the commanded input as odometry (the class comment). y_k may hold NaN for a
  /// dropped sample: the observer then predicts (kMeasurementNotFinite) and the command still comes.
  /// Before a successful start() there is no estimate to steer by: the command is a stop
  /// (v = 0, delta = 0) and both statuses are kNotInitialized.
  TickResult<Scalar> tick(const OutputVector& y) noexcept {
    TickResult<Scalar> result = command_from_estimate();
    if (result.follower == StepStatus::kNotInitialized) return result;
    const Input u{result.command.v, result.command.delta};
    result.observer = observer_.step(y, u);
    return result;
  }

  /// One tick with a measured input (odometry) in place of the command for the observer.
  TickResult<Scalar> tick(const OutputVector& y, const Input& odometry) noexcept {
    TickResult<Scalar> result = command_from_estimate();
    if (result.follower == StepStatus::kNotInitialized) return result;
    result.observer = observer_.step(y, odometry);
    return result;
  }

  const ObserverType& observer() const noexcept { return observer_; }
  ObserverType& observer() noexcept { return observer_; }
  const PathFollower<Scalar, PathCapacity>& follower() const noexcept { return follower_; }
  const AttackAlarm<Scalar>& alarm() const noexcept { return alarm_; }

 private:
  TickResult<Scalar> command_from_estimate() noexcept {
    TickResult<Scalar> result;
    if (!observer_.initialized()) {
      result.command = Command<Scalar>{Scalar(0), Scalar(0), false};
      result.follower = StepStatus::kNotInitialized;
      result.observer = StepStatus::kNotInitialized;
      return result;
    }
    result.follower = follower_.step(observer_.state_estimate(), result.command, result.projection);
    result.alarm = alarm_.update(observer_.attack_estimate());
    return result;
  }

  ObserverType observer_;
  PathFollower<Scalar, PathCapacity> follower_;
  AttackAlarm<Scalar> alarm_;
};

}  // namespace spoofguard::runtime
