// Compile-only check: the runtime builds as firmware would build it (-fno-exceptions -fno-rtti,
// strict warnings), every template instantiated for float and double. Linked into nothing.
#include "spoofguard/runtime/runtime.hpp"

namespace rt = spoofguard::runtime;

template class rt::Observer<float, 3, 2, 2>;
template class rt::Observer<double, 3, 2, 2>;
template class rt::Observer<double, 3, 3, 2>;
template class rt::Path<float, 16>;
template class rt::Path<double, 16>;
template class rt::PathTracker<float, 16>;
template class rt::PathTracker<double, 16>;
template class rt::PathFollowingController<float>;
template class rt::PathFollowingController<double>;
template class rt::PathFollower<float, 16>;
template class rt::PathFollower<double, 16>;
template class rt::AttackAlarm<float>;
template class rt::AttackAlarm<double>;
template struct rt::CarLikeDynamics<float>;
template struct rt::CarLikeDynamics<double>;
template class rt::ControlLoop<float, 3, 2, 2, 16>;
template class rt::ControlLoop<double, 3, 3, 2, 16>;

// every step function is noexcept
static_assert(noexcept(std::declval<rt::Observer<float, 3, 2, 2>&>().step({}, {})));
static_assert(noexcept(std::declval<rt::PathFollower<double, 16>&>().step({}, std::declval<rt::Command<double>&>())));
static_assert(noexcept(std::declval<rt::AttackAlarm<float>&>().update(std::array<float, 2>{})));
static_assert(noexcept(rt::sinc(1.0f)) && noexcept(rt::wrap_angle(1.0)));

float freestanding_check_alarm(const std::array<float, 2>& t) {
  static constexpr rt::AlarmParameters<float> kParameters{1.0f, 0.5f, 2, 2};
  rt::AttackAlarm<float> a(kParameters);
  return a.update(t) ? 1.0f : 0.0f;
}
