#pragma once
// (27) assembled densely from a model's own matrices (docs/math.md 6.2), independent of
// models::augment and verify::assemble_lmi27, for the tests that check synth's answers:
//   Aa = [A 0; dt A_f C, I - dt A_f], Ca = [0 I], P = K Aa - L^T Ca,
//   [ -K + c1 I   P^T + c2 I   P^T ]      c1 = nu + epsilon1 rho + epsilon2 beta
//   [  P + c3 I   K + c4 I     0   ]      c2 = c3 = (eta epsilon2 - epsilon1) / 2
//   [  P          0           -K   ]      c4 = -epsilon2
#include <Eigen/Dense>

#include "spoofguard/models/model.hpp"
#include "spoofguard/verify/lmi.hpp"

namespace spoofguard::test_support {

inline Eigen::MatrixXd dense_lmi27(const models::Model& model, const Eigen::MatrixXd& K, const Eigen::MatrixXd& L,
                                   const verify::LmiConstants& c) {
  const Eigen::Index n = model.A.rows(), m = model.C.rows(), p = n + m;
  Eigen::MatrixXd Aa = Eigen::MatrixXd::Zero(p, p), Ca = Eigen::MatrixXd::Zero(m, p);
  Aa.topLeftCorner(n, n) = model.A;
  Aa.bottomLeftCorner(m, n) = model.dt * model.A_f * model.C;
  Aa.bottomRightCorner(m, m) = Eigen::MatrixXd::Identity(m, m) - model.dt * model.A_f;
  Ca.rightCols(m).setIdentity();
  const Eigen::MatrixXd P = K * Aa - L.transpose() * Ca, I = Eigen::MatrixXd::Identity(p, p);
  const double c1 = c.nu + c.epsilon1 * c.rho + c.epsilon2 * c.beta, c2 = (c.eta * c.epsilon2 - c.epsilon1) / 2,
               c4 = -c.epsilon2;
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(3 * p, 3 * p);
  M.block(0, 0, p, p) = -K + c1 * I;
  M.block(0, p, p, p) = P.transpose() + c2 * I;
  M.block(0, 2 * p, p, p) = P.transpose();
  M.block(p, 0, p, p) = P + c2 * I;
  M.block(p, p, p, p) = K + c4 * I;
  M.block(2 * p, 0, p, p) = P;
  M.block(2 * p, 2 * p, p, p) = -K;
  return M;
}

inline double lambda_max(const Eigen::MatrixXd& M) {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (M + M.transpose()), Eigen::EigenvaluesOnly);
  return eig.eigenvalues().maxCoeff();
}

}  // namespace spoofguard::test_support
