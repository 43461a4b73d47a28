#pragma once
// The paper's gains written out by hand for runtime tests (independent of the emitter):
// C = [I2 0], Phi = I2, A = I3, A_ft = 0.5 I2, K^-1 L^T = 0.1 [0; 0; 0; I2],
// Phi_a^T Xi = [0 0 0 g I2] with g = 0.5 * 2 / (0.25 + 0.1) = 1 / 0.35, C^+ = [I2; 0].
// Alarm: threshold 1 m, clear 0.5 m, 3 steps on and off.
#include "spoofguard/runtime/gains.hpp"

namespace spoofguard::test_support {

template <typename T>
runtime::Gains<T, 3, 2, 2> paper_gains_by_hand() {
  const T g = T(1) / T(0.35);
  return runtime::Gains<T, 3, 2, 2>{
      T(0.05),
      {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}},
      {{1, 0, 0}, {0, 1, 0}},
      {{1, 0}, {0, 1}},
      {{T(0.5), 0}, {0, T(0.5)}},
      {{0, 0}, {0, 0}, {0, 0}, {T(0.1), 0}, {0, T(0.1)}},
      {{0, 0, 0, g, 0}, {0, 0, 0, 0, g}},
      {{1, 0}, {0, 1}, {0, 0}},
      {T(3), T(2), T(0.6283185307179586)},
      {T(2), T(2)},
      {T(1), T(0.5), 3, 3}};
}

}  // namespace spoofguard::test_support
