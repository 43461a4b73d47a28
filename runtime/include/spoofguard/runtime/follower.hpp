#pragma once
// The path follower: a PathTracker (2) feeding the controller (15)-(16), and the stop at the end
// of an open path.
#include <cstddef>

#include "spoofguard/runtime/controller.hpp"
#include "spoofguard/runtime/gains.hpp"
#include "spoofguard/runtime/path.hpp"
#include "spoofguard/runtime/status.hpp"
#include "spoofguard/runtime/vector.hpp"

namespace spoofguard::runtime {

/// Tracker + controller: pose -> projection (2) -> command (15)-(16).
///
/// step() returns
/// - kOk: command of (15)-(16) (v > 0);
/// - kPathEnd: an open path's end was reached: the command is a stop, v = 0 and delta = 0. This is
///   the ONLY case in which v is not > 0. The stop is latched until reset() (a stopped vehicle
///   with a noisy pose estimate does not creep on and off);
/// - kInputNotFinite (pose has a NaN/Inf) / kInvalidParameters (path or controller parameters
///   unusable): the controller's safe_command() (minimum speed, wheels straight), tracker unchanged.
/// The path must outlive the follower.
template <typename Scalar, std::size_t Capacity>
class PathFollower {
 public:
  using PathType = Path<Scalar, Capacity>;
  using Pose = Vector<Scalar, 3>;

  PathFollower(const PathType& path, const VehicleParameters<Scalar>& vehicle,
               const ControllerParameters<Scalar>& gains) noexcept
      : tracker_(path), controller_(vehicle, gains) {}
  // The tracker keeps a pointer to the path: a temporary path does not compile. The vehicle and
  // controller parameters are copied (five scalars), so temporaries of those are fine.
  PathFollower(const PathType&& path, const VehicleParameters<Scalar>& vehicle,
               const ControllerParameters<Scalar>& gains) = delete;

  StepStatus step(const Pose& pose, Command<Scalar>& cmd, PathProjection<Scalar>& projection) noexcept {
    if (stopped_) {
      cmd = Command<Scalar>{Scalar(0), Scalar(0), false};
      return StepStatus::kPathEnd;
    }
    const StepStatus st = tracker_.project(pose[0], pose[1], pose[2], projection);
    if (st != StepStatus::kOk) {
      cmd = controller_.safe_command();
      return st;
    }
    if (projection.at_end) {
      stopped_ = true;
      cmd = Command<Scalar>{Scalar(0), Scalar(0), false};
      return StepStatus::kPathEnd;
    }
    return controller_.compute(projection.d, projection.psi, cmd);
  }

  StepStatus step(const Pose& pose, Command<Scalar>& cmd) noexcept {
    PathProjection<Scalar> projection;
    return step(pose, cmd, projection);
  }

  /// Clears the stop latch and the tracker (next projection is a full search).
  void reset() noexcept {
    stopped_ = false;
    tracker_.reset();
  }

  bool stopped() const noexcept { return stopped_; }
  const PathTracker<Scalar, Capacity>& tracker() const noexcept { return tracker_; }
  PathTracker<Scalar, Capacity>& tracker() noexcept { return tracker_; }
  const PathFollowingController<Scalar>& controller() const noexcept { return controller_; }

 private:
  PathTracker<Scalar, Capacity> tracker_;
  PathFollowingController<Scalar> controller_;
  bool stopped_ = false;
};

}  // namespace spoofguard::runtime
