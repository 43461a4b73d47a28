#pragma once
// The simulated vehicle: the discrete model (4)-(6), or RK4 integration of (1) with sub-steps.
#include <Eigen/Dense>

#include "spoofguard/models/scenario.hpp"

namespace spoofguard::models {

/// x_{k+1} from x_k and u_k = [v, delta] over one sample time dt.
Eigen::VectorXd plant_step(const Model& model, Integration integration, int substeps,
                           const Eigen::VectorXd& x, const Eigen::Vector2d& u);

/// The same with the plant's own wheelbase l (model mismatch: the observer keeps the model's l).
/// car_like only; a generic model has no wheelbase.
Eigen::VectorXd plant_step(const Model& model, Integration integration, int substeps, double wheelbase,
                           const Eigen::VectorXd& x, const Eigen::Vector2d& u);

}  // namespace spoofguard::models
