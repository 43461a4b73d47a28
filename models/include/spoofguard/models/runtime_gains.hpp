#pragma once
// The one Model -> runtime::Gains mapping. runtime_gains_data() says once which number of the
// model and of its derived observer matrices goes into which field of runtime::Gains;
// make_runtime_gains() copies that into the fixed-size aggregate at run time (the simulator and
// the verifier read gains records), and the emitter (codegen) prints the very same data as the
// generated header's constexpr object (firmware uses the header).
#include <Eigen/Dense>
#include <string>

#include "spoofguard/common/error.hpp"
#include "spoofguard/common/number_text.hpp"
#include "spoofguard/models/model.hpp"
#include "spoofguard/runtime/gains.hpp"

namespace spoofguard::models {

/// The fields of runtime::Gains, in its declaration order, with run-time sizes (N = n, M = m,
/// Q = q): what the runtime holds, as double.
struct RuntimeGainsData {
  double dt = 0;                      ///< sample time [s]
  Eigen::MatrixXd A;                  ///< N x N, linear part of (7)
  Eigen::MatrixXd C;                  ///< M x N, (8)
  Eigen::MatrixXd Phi;                ///< M x Q, attack profile of (8)
  Eigen::MatrixXd A_ft;               ///< M x M, dt A_f of (9)
  Eigen::MatrixXd correction_gain;    ///< (N + M) x M, K^-1 L^T of (21)
  Eigen::MatrixXd attack_gain;        ///< Q x (N + M), Phi_a^T Xi of (22)
  Eigen::MatrixXd initial_state_map;  ///< N x M, C^+
  runtime::VehicleParameters<double> vehicle{};
  runtime::ControllerParameters<double> controller{};
  runtime::AlarmParameters<double> alarm{};
};

/// The mapping: the model's dt, A, C, Phi, dt A_f, vehicle, controller and alarm; the derived
/// correction gain, attack gain and C^+ (models::derive_observer_matrices). xi is not held.
inline RuntimeGainsData runtime_gains_data(const Model& model, const ObserverMatrices& matrices) {
  RuntimeGainsData data;
  data.dt = model.dt;
  data.A = model.A;
  data.C = model.C;
  data.Phi = model.Phi;
  data.A_ft = augment(model).A_ft;  // A_ft = dt A_f, (9)
  data.correction_gain = matrices.correction_gain;
  data.attack_gain = matrices.attack_gain;
  data.initial_state_map = matrices.initial_state_map;
  data.vehicle = {model.vehicle.wheelbase, model.vehicle.v_max, model.vehicle.delta_max};
  data.controller = {model.vehicle.k_d, model.vehicle.k_psi};
  data.alarm = {model.alarm.threshold, model.alarm.clear_threshold, model.alarm.on_steps, model.alarm.off_steps};
  return data;
}

/// Copies a matrix into a fixed-size array; the sizes must agree (a mismatch is a bug of the caller,
/// which dispatches the compile-time sizes from the model).
template <typename Scalar, int Rows, int Cols>
void copy_matrix(const Eigen::MatrixXd& from, Scalar (&to)[Rows][Cols], const char* field = "matrix") {
  if (from.rows() != Rows || from.cols() != Cols) {
    throw common::InternalError(std::string("models/runtime_gains: ") + field + " is " + common::text::shape(from) +
                                ", runtime::Gains holds " + std::to_string(Rows) + " x " + std::to_string(Cols));
  }
  for (int r = 0; r < Rows; ++r) {
    for (int c = 0; c < Cols; ++c) to[r][c] = static_cast<Scalar>(from(r, c));
  }
}

template <typename Scalar, int N, int M, int Q>
runtime::Gains<Scalar, N, M, Q> make_runtime_gains(const RuntimeGainsData& data) {
  runtime::Gains<Scalar, N, M, Q> gains{};
  gains.dt = static_cast<Scalar>(data.dt);
  copy_matrix(data.A, gains.A, "A");
  copy_matrix(data.C, gains.C, "C");
  copy_matrix(data.Phi, gains.Phi, "Phi");
  copy_matrix(data.A_ft, gains.A_ft, "A_ft");
  copy_matrix(data.correction_gain, gains.correction_gain, "correction_gain");
  copy_matrix(data.attack_gain, gains.attack_gain, "attack_gain");
  copy_matrix(data.initial_state_map, gains.initial_state_map, "initial_state_map");
  gains.vehicle = {static_cast<Scalar>(data.vehicle.wheelbase), static_cast<Scalar>(data.vehicle.v_max),
                   static_cast<Scalar>(data.vehicle.delta_max)};
  gains.controller = {static_cast<Scalar>(data.controller.k_d), static_cast<Scalar>(data.controller.k_psi)};
  gains.alarm = {static_cast<Scalar>(data.alarm.threshold), static_cast<Scalar>(data.alarm.clear_threshold),
                 data.alarm.on_steps, data.alarm.off_steps};
  return gains;
}

/// runtime::Gains at run time (simulator, verifier). An Observer or ControlLoop refers to it: keep it alive.
template <typename Scalar, int N, int M, int Q>
runtime::Gains<Scalar, N, M, Q> make_runtime_gains(const Model& model, const ObserverMatrices& matrices) {
  return make_runtime_gains<Scalar, N, M, Q>(runtime_gains_data(model, matrices));
}

}  // namespace spoofguard::models
