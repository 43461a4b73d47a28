// The simulated vehicle: the discrete model (4)-(6), or RK4 integration of the continuous (1).
#include "spoofguard/models/plant.hpp"

#include <cmath>
#include <string>

#include "spoofguard/common/error.hpp"
#include "spoofguard/common/number_text.hpp"
#include "spoofguard/runtime/car_like.hpp"

namespace spoofguard::models {

namespace {

// (1): x' = [v cos phi, v sin phi, v/l tan delta].
Eigen::Vector3d car_like_rate(double wheelbase, const Eigen::Vector3d& x, double v, double tan_delta) {
  return Eigen::Vector3d(v * std::cos(x(2)), v * std::sin(x(2)), v / wheelbase * tan_delta);
}

}  // namespace

Eigen::VectorXd plant_step(const Model& model, Integration integration, int substeps,
                           const Eigen::VectorXd& x, const Eigen::Vector2d& u) {
  return plant_step(model, integration, substeps, model.vehicle.wheelbase, x, u);
}

Eigen::VectorXd plant_step(const Model& model, Integration integration, int substeps, double wheelbase,
                           const Eigen::VectorXd& x, const Eigen::Vector2d& u) {
  // The scenario file and the simulator check every argument below before stepping: a violation
  // here is a bug in the caller.
  if (x.size() != model.n()) {
    throw common::InternalError("models/plant: state has " + std::to_string(x.size()) + " entries, model '" +
                                model.name + "' has n = " + std::to_string(model.n()));
  }
  if (model.kind == ModelKind::kGeneric) {
    // f of a generic model is unknown: the plant is its linear part x_{k+1} = A x_k.
    if (integration != Integration::kDiscrete) {
      throw common::InternalError("models/plant: model '" + model.name +
                                  "' is kind = \"generic\": no continuous model to integrate with RK4");
    }
    return model.A * x;
  }
  if (!(wheelbase > 0)) {
    throw common::InternalError("models/plant: wheelbase must be > 0, got " + common::text::exact(wheelbase));
  }
  const double l = wheelbase;
  if (integration == Integration::kDiscrete) {
    // (4)-(6) (errata: v/l in (6)), with the plant's own wheelbase: written once in runtime/car_like.hpp.
    const runtime::CarLikeDynamics<double> car(model.dt, l);
    const runtime::CarLikeDynamics<double>::State next = car.step({x(0), x(1), x(2)}, {u(0), u(1)});
    return Eigen::Vector3d(next[0], next[1], next[2]);
  }
  if (substeps < 1) {
    throw common::InternalError("models/plant: substeps must be >= 1, got " + std::to_string(substeps));
  }
  const double v = u(0);
  const double tan_delta = std::tan(u(1));
  // Classic RK4 on (1), inputs held constant over dt (zero-order hold), `substeps` equal steps.
  const double h = model.dt / substeps;
  Eigen::Vector3d s = x;
  for (int i = 0; i < substeps; ++i) {
    const Eigen::Vector3d k1 = car_like_rate(l, s, v, tan_delta);
    const Eigen::Vector3d k2 = car_like_rate(l, s + 0.5 * h * k1, v, tan_delta);
    const Eigen::Vector3d k3 = car_like_rate(l, s + 0.5 * h * k2, v, tan_delta);
    const Eigen::Vector3d k4 = car_like_rate(l, s + h * k3, v, tan_delta);
    s += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  return Eigen::VectorXd(s);
}

}  // namespace spoofguard::models
