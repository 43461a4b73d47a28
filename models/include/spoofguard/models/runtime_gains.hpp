#pragma once
// Fills the runtime's fixed-size Gains aggregate from a model and its derived observer matrices,
// at run time (the simulator reads gains records; firmware uses the generated header instead).
#include "spoofguard/models/model.hpp"
#include "spoofguard/runtime/gains.hpp"

namespace spoofguard::models {

template <typename Scalar, int Rows, int Cols>
void copy_matrix(const Eigen::MatrixXd& from, Scalar (&to)[Rows][Cols]) {
  for (int r = 0; r < Rows; ++r) {
    for (int c = 0; c < Cols; ++c) to[r][c] = static_cast<Scalar>(from(r, c));
  }
}

template <typename Scalar, int N, int M, int Q>
runtime::Gains<Scalar, N, M, Q> make_runtime_gains(const models::Model& model,
                                                   const models::ObserverMatrices& matrices) {
  runtime::Gains<Scalar, N, M, Q> gains{};
  gains.dt = static_cast<Scalar>(model.dt);
  copy_matrix(model.A, gains.A);
  copy_matrix(model.C, gains.C);
  copy_matrix(model.Phi, gains.Phi);
  copy_matrix(models::augment(model).A_ft, gains.A_ft);  // A_ft = dt A_f, (9)
  copy_matrix(matrices.correction_gain, gains.correction_gain);
  copy_matrix(matrices.attack_gain, gains.attack_gain);
  copy_matrix(matrices.initial_state_map, gains.initial_state_map);
  gains.vehicle = {static_cast<Scalar>(model.vehicle.wheelbase),
                   static_cast<Scalar>(model.vehicle.v_max),
                   static_cast<Scalar>(model.vehicle.delta_max)};
  gains.controller = {static_cast<Scalar>(model.vehicle.k_d), static_cast<Scalar>(model.vehicle.k_psi)};
  gains.alarm = {static_cast<Scalar>(model.alarm.threshold),
                 static_cast<Scalar>(model.alarm.clear_threshold), model.alarm.on_steps,
                 model.alarm.off_steps};
  return gains;
}

}  // namespace spoofguard::models
