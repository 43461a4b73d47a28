#pragma once
// The data the runtime needs, as plain fixed-size aggregates. A generated gains header
// (spoofguard-emit / synth) defines one constexpr object of this type; the logic lives once here.

namespace spoofguard::runtime {

/// Car-like vehicle of (1)/(4)-(6) and Assumption 2.
template <typename Scalar>
struct VehicleParameters {
  Scalar wheelbase;  ///< l [m], rear axle to steering axle
  Scalar v_max;      ///< v_max [m/s] of (15)
  Scalar delta_max;  ///< steering saturation [rad], Assumption 2 (pi/5 in the paper)
};

/// Gains of the path-following law (15)-(16).
template <typename Scalar>
struct ControllerParameters {
  Scalar k_d;    ///< k_d > 0 of (15)
  Scalar k_psi;  ///< k_psi > 0 of (15)-(16)
};

/// Attack alarm: raised when |theta^| > threshold for on_steps consecutive steps, cleared when
/// |theta^| < clear_threshold for off_steps consecutive steps (hysteresis, clear_threshold <= threshold).
template <typename Scalar>
struct AlarmParameters {
  Scalar threshold;        ///< [m], Euclidean norm of theta^
  Scalar clear_threshold;  ///< [m]
  int on_steps;            ///< >= 1
  int off_steps;           ///< >= 1
};

/// Everything the observer (21) with the realizable attack update (22) and the controller need.
/// N: states (3 for car_like), M: outputs, Q: attack channels. Row-major C arrays so that a
/// generated header can brace-initialize a constexpr object.
template <typename Scalar, int N, int M, int Q>
struct Gains {
  static constexpr int kStates = N;
  static constexpr int kOutputs = M;
  static constexpr int kAttacks = Q;
  static constexpr int kAugmented = N + M;  ///< p of (10)

  Scalar dt;                              ///< sample time [s]
  Scalar A[N][N];                         ///< linear part of (7)
  Scalar C[M][N];                         ///< (8)
  Scalar Phi[M][Q];                       ///< attack profile of (8)
  Scalar A_ft[M][M];                      ///< dt A_f of (9)
  Scalar correction_gain[N + M][M];       ///< K^-1 L^T of (21) (errata: + sign, acts on w - w^)
  Scalar attack_gain[Q][N + M];           ///< Phi_a^T Xi of (22), Xi = 2 (Phi_a Phi_a^T + Q)^-1 (24)
  Scalar initial_state_map[N][M];         ///< C^+ (Moore-Penrose): x^_0 = x_prior + C^+ (y_0 - C x_prior)
  VehicleParameters<Scalar> vehicle;
  ControllerParameters<Scalar> controller;
  AlarmParameters<Scalar> alarm;
};

}  // namespace spoofguard::runtime
