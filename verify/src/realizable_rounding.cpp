// The rounding bound of check `realizable` for the quotient itself (docs/math.md 10.7): how far the
// computed J_q,i = fl(U^T J(D_i) U) may be from the quotient of the exact model by the exact N.
#include "realizable_rounding.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "spoofguard/verify/identifiability.hpp"
#include "rounding_error.hpp"

namespace spoofguard::verify::detail {
namespace {

using Eigen::MatrixXd;

// |J| built from the absolute values of its factors: J's entries are products and sums of model
// entries and gains (A_ft C, Gamma_w A_ft Phi, ...), each within gamma_k of this entrywise (10.7).
MatrixXd absolute_joint_matrix(const models::Model& model, const MatrixXd& M, const MatrixXd& Gamma, const MatrixXd& D) {
  const int n = model.n(), m = model.m(), q = model.q();
  const MatrixXd A_ft = models::augment(model).A_ft.cwiseAbs(), C = model.C.cwiseAbs(), Phi = model.Phi.cwiseAbs();
  const MatrixXd G = Gamma.rightCols(m).cwiseAbs();
  MatrixXd J = MatrixXd::Zero(n + m + q, n + m + q);
  J.block(0, 0, n, n) = model.A.cwiseAbs() + D.cwiseAbs();
  J.block(0, n, n, m) = M.topRows(n).cwiseAbs();
  J.block(n, 0, m, n) = A_ft * C;
  J.block(n, n, m, m) = MatrixXd::Identity(m, m) + A_ft + M.bottomRows(m).cwiseAbs();
  J.block(n, n + m, m, q) = A_ft * Phi;
  J.block(n + m, 0, q, n) = G * A_ft * C;
  J.block(n + m, n + m, q, q) = MatrixXd::Identity(q, q) + G * A_ft * Phi;
  return J;
}

// epsilon_U (10.7, step 1): the angle between the computed N_b and the exact N from R's residual
// and its smallest nonzero singular value (Wedin), then U's distance to an exact orthonormal basis
// of N's complement from its own orthonormality defect and its angle to N_b.
double basis_distance(const RealizableProblem& problem) {
  const NeutralSubspace& N = problem.neutral;
  const MatrixXd& U = N.complement;
  const double size = static_cast<double>(U.rows());
  const double o_U = (U.transpose() * U - MatrixXd::Identity(U.cols(), U.cols())).norm();
  if (N.dimension() == 0) return o_U;
  const double o_N = (N.basis.transpose() * N.basis - MatrixXd::Identity(N.dimension(), N.dimension())).norm();
  const double r_norm = N.equations_norm * std::sqrt(size);  // ||R||_F <= sqrt(rank) ||R||_2
  const double residual = N.equations_residual + gamma(size + 1.0) * r_norm * N.basis.norm();
  const double sigma = N.smallest_kept_singular_value - gamma(4.0 * size) * size * r_norm;
  if (!(sigma > 0) || !(o_N < 0.5)) return std::numeric_limits<double>::infinity();
  const double angle_N = residual / sigma / (1.0 - o_N);
  return 2.0 * (o_U + (U.transpose() * N.basis).norm() + 2.0 * (angle_N + o_N));
}

}  // namespace

QuotientRounding quotient_rounding(const models::Model& model, const RealizableProblem& problem,
                                   const MatrixXd& correction_gain, const MatrixXd& attack_gain) {
  QuotientRounding out;
  const MatrixXd& U = problem.neutral.complement;
  const MatrixXd& N = problem.neutral.basis;
  const double size = static_cast<double>(U.rows());
  const double eps = basis_distance(problem);
  const double o_U = (U.transpose() * U - MatrixXd::Identity(U.cols(), U.cols())).norm();
  out.basis_distance = eps;
  const MatrixXd U_abs = U.cwiseAbs();
  for (std::size_t v = 0; v < problem.vertices.size(); ++v) {
    const MatrixXd& D = problem.vertex_linearization[v];
    const std::vector<bool>& sampled = problem.vertex_sampled[v];
    const MatrixXd J = sampled_joint_error_matrix(model, correction_gain, attack_gain, D, sampled);
    const MatrixXd J_abs = absolute_joint_matrix(masked_model(model, sampled),
                                                 masked_correction_gain(correction_gain, sampled), attack_gain, D);
    // N_b is N only if J fixes it to rounding level (it does exactly, for every gain and every
    // sampled set: 10.2, 10.9).
    if (N.cols() > 0 && (J * N - N).norm() > 64.0 * size * kUnitRoundoff * J_abs.norm() * (1.0 + N.norm())) {
      out.trouble = "the computed N is not a fixed set of the joint error (||J N_b - N_b|| = " +
                    std::to_string((J * N - N).norm()) + "): the neutral subspace was not found";
    }
    // J's own products (up to three factors with inner dimensions <= m: gamma_{2 size + 1} covers
    // Gamma_w A_ft C and the sums), the product U^T J U (inner dimensions size, twice: gamma_{2 size}),
    // and U against the exact basis (R2).
    const double g_J = gamma(2.0 * size + 1.0);
    const double formed_J = g_J * J_abs.norm() * (1.0 + o_U) * (1.0 + o_U);
    const double formed_q = gamma(2.0 * size) * (U_abs.transpose() * (J.cwiseAbs() + J_abs * g_J) * U_abs).norm();
    const double basis = (2.0 + o_U + eps) * eps * J.norm();
    out.vertex_error.push_back(formed_J + formed_q + basis);
    out.vertex_norm.push_back((U.transpose() * J * U).norm());
  }
  return out;
}

}  // namespace spoofguard::verify::detail
