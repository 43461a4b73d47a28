#pragma once
// Car-like discrete kinematics (4)-(6) (errata: v/l in (6), wheelbase l), written as the
// nonlinear part of (7): x_{k+1} = A x_k + f(x_k, u_k) with A = I_3.

#include <array>
#include <cmath>

#include "spoofguard/runtime/vector.hpp"

namespace spoofguard::runtime {

/// State x = [x, y, phi] (rear axle position [m], heading [rad]); input u = [v, delta]
/// (traction speed [m/s], steering angle [rad]). Satisfies the observer's Dynamics concept:
/// kStates, kInputs, State, Input, f(x, u). The one source of (4)-(6): the plant's Euler step, the
/// augmented system's f (models), the chi-square anchor's EKF (sim) and the observer all call it.
template <typename Scalar>
struct CarLikeDynamics {
  static constexpr int kStates = 3;
  static constexpr int kInputs = 2;
  using State = Vector<Scalar, 3>;
  using Input = Vector<Scalar, 2>;
  /// Row-major 3 x 3: jacobian[i][j] = d(x_{k+1})_i / d(x_k)_j.
  using Jacobian = std::array<State, 3>;

  Scalar dt;         ///< sample time [s]
  Scalar wheelbase;  ///< l [m]

  constexpr CarLikeDynamics(Scalar dt_in, Scalar wheelbase_in) noexcept
      : dt(dt_in), wheelbase(wheelbase_in) {}

  /// f(x, u) = dt [v cos phi, v sin phi, (v / l) tan delta]: the increment of (4)-(6), the
  /// nonlinearity of (7) with A = I_3. |delta| < pi/2 is the caller's business (Assumption 2).
  State f(const State& x, const Input& u) const noexcept {
    const Scalar v = u[0];
    const Scalar step = dt * v;
    return State{step * std::cos(x[2]), step * std::sin(x[2]),
                 step / wheelbase * std::tan(u[1])};
  }

  /// x_{k+1} = x_k + f(x_k, u_k): (4)-(6). The heading is not wrapped (the path tracker wraps psi).
  State step(const State& x, const Input& u) const noexcept {
    const State df = f(x, u);
    return State{x[0] + df[0], x[1] + df[1], x[2] + df[2]};
  }

  /// d(x_{k+1}) / d(x_k) of step() = I + df/dx: only the heading column moves,
  /// dt v [-sin phi, cos phi, 0] (the linearization an EKF on (4)-(6) propagates its covariance with).
  Jacobian jacobian(const State& x, const Input& u) const noexcept {
    const Scalar step = dt * u[0];
    return Jacobian{State{Scalar(1), Scalar(0), -(step * std::sin(x[2]))},
                    State{Scalar(0), Scalar(1), step * std::cos(x[2])},
                    State{Scalar(0), Scalar(0), Scalar(1)}};
  }
};

}  // namespace spoofguard::runtime
