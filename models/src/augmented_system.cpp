// The augmented system (10)-(12) and the car-like nonlinearity f of (7).
#include <string>

#include "spoofguard/common/error.hpp"
#include "spoofguard/models/model.hpp"
#include "spoofguard/runtime/car_like.hpp"

namespace spoofguard::models {

namespace {

void check_model_shapes(const Model& model) {
  const std::string file = model.source.empty() ? std::string("<model>") : model.source.string();
  const Eigen::Index n = model.A.rows();
  const Eigen::Index m = model.C.rows();
  if (n == 0 || model.A.cols() != n) throw common::InputError(file, "linear.A", "expected a square n x n matrix with n >= 1");
  if (m == 0 || model.C.cols() != n) throw common::InputError(file, "sensors.C", "expected m x n with m >= 1");
  if (model.Phi.rows() != m || model.Phi.cols() == 0) throw common::InputError(file, "sensors.Phi", "expected m x q with q >= 1");
  if (model.A_f.rows() != m || model.A_f.cols() != m) throw common::InputError(file, "sensors.A_f", "expected m x m");
  if (!(model.dt > 0)) throw common::InputError(file, "model.dt", "expected a number > 0");
}

}  // namespace

AugmentedSystem augment(const Model& model) {
  check_model_shapes(model);
  const Eigen::Index n = model.n();
  const Eigen::Index m = model.m();
  const Eigen::Index q = model.q();
  const Eigen::Index p = n + m;

  AugmentedSystem sys;
  sys.A_ft = model.dt * model.A_f;  // A_ft = dt A_f, below (9)

  // (11): Aa = [A 0; A_ft C  I_m - A_ft]
  sys.Aa = Eigen::MatrixXd::Zero(p, p);
  sys.Aa.topLeftCorner(n, n) = model.A;
  sys.Aa.bottomLeftCorner(m, n) = sys.A_ft * model.C;
  sys.Aa.bottomRightCorner(m, m) = Eigen::MatrixXd::Identity(m, m) - sys.A_ft;

  // (11): Phi_a = [0; A_ft Phi]
  sys.Phi_a = Eigen::MatrixXd::Zero(p, q);
  sys.Phi_a.bottomRows(m) = sys.A_ft * model.Phi;

  // (12): h = Ca z, Ca = [0 I_m]
  sys.Ca = Eigen::MatrixXd::Zero(m, p);
  sys.Ca.rightCols(m) = Eigen::MatrixXd::Identity(m, m);
  return sys;
}

Eigen::VectorXd nonlinearity(const Model& model, const Eigen::VectorXd& x, const Eigen::Vector2d& u) {
  // Callers dispatch on the model kind and size first: reaching here otherwise is a bug.
  if (model.kind != ModelKind::kCarLike) {
    throw common::InternalError("models/augmented_system: nonlinearity called for model '" + model.name +
                                "', kind = \"generic\": its f is not known to spoofguard");
  }
  if (x.size() != 3) {
    throw common::InternalError("models/augmented_system: nonlinearity needs the 3 car_like states, got " +
                                std::to_string(x.size()));
  }
  // (4)-(6) as x_{k+1} = I x_k + f(x_k, u_k), errata (6): v/l; written once in runtime/car_like.hpp.
  const runtime::CarLikeDynamics<double> car(model.dt, model.vehicle.wheelbase);
  const runtime::CarLikeDynamics<double>::State f = car.f({x(0), x(1), x(2)}, {u(0), u(1)});
  return Eigen::Vector3d(f[0], f[1], f[2]);
}

}  // namespace spoofguard::models
