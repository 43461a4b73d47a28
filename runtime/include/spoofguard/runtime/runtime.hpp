#pragma once
// spoofguard runtime: header-only, C++17, standard library only, no heap, no exceptions, no RTTI,
// no I/O. Everything the firmware needs in one include.
//
//   status.hpp      StepStatus
//   vector.hpp      Vector<Scalar, K> (std::array), wrap_angle
//   gains.hpp       Gains, VehicleParameters, ControllerParameters, AlarmParameters
//   car_like.hpp    CarLikeDynamics: (4)-(6)
//   path.hpp        Path, PathTracker, PathProjection: (2)
//   controller.hpp  sinc, PathFollowingController: (15)-(16); PathFollower
//   observer.hpp    Observer: (9)-(12), (21), realizable (22)
//   alarm.hpp       AttackAlarm
//   control_loop.hpp ControlLoop: the call sequence of one tick (observer + follower + alarm)

#include "spoofguard/runtime/alarm.hpp"
#include "spoofguard/runtime/car_like.hpp"
#include "spoofguard/runtime/control_loop.hpp"
#include "spoofguard/runtime/controller.hpp"
#include "spoofguard/runtime/follower.hpp"
#include "spoofguard/runtime/gains.hpp"
#include "spoofguard/runtime/observer.hpp"
#include "spoofguard/runtime/path.hpp"
#include "spoofguard/runtime/status.hpp"
#include "spoofguard/runtime/vector.hpp"
