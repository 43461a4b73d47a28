#pragma once
// Mathematical constants (C++17 has no std::numbers).

namespace spoofguard::common {

inline constexpr double kPi = 3.14159265358979323846;

}  // namespace spoofguard::common
