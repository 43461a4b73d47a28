// Matrices the runtime needs from candidate gains K, L, Q: (21), (24), (22) and C^+.
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <cmath>
#include <string>

#include "spoofguard/common/error.hpp"
#include "spoofguard/common/number_text.hpp"
#include "spoofguard/models/model.hpp"
#include "toml_reader.hpp"

namespace spoofguard::models {

namespace {

constexpr double kMaxCondition = 1e12;
constexpr double kSymmetryTolerance = 1e-12;  // relative to the largest entry

void require_shape(const Eigen::MatrixXd& m, Eigen::Index rows, Eigen::Index cols, const std::string& name,
                   const std::string& what) {
  if (m.rows() != rows || m.cols() != cols) {
    throw common::InputError("gains", name,
                     "expected " + std::to_string(rows) + " x " + std::to_string(cols) + " (" + what +
                         "), got " + common::text::shape(m));
  }
}

void require_finite(const Eigen::MatrixXd& m, const std::string& name) {
  if (!m.allFinite()) throw common::NumericalError(name + ": expected finite entries, got NaN or Inf");
}

/// Checks that S is symmetric positive definite and well conditioned; `name` names it in messages.
void require_spd(const Eigen::MatrixXd& S, const std::string& name, const std::string& why) {
  require_finite(S, name);
  const double scale = std::max(1.0, S.cwiseAbs().maxCoeff());
  const double asym = (S - S.transpose()).cwiseAbs().maxCoeff();
  if (asym > kSymmetryTolerance * scale) {
    throw common::NumericalError(name + ": expected a symmetric matrix (" + why + "), got max |" + name + " - " +
                         name + "^T| = " + detail::format_number(asym));
  }
  const Eigen::VectorXd eig = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(
                                  0.5 * (S + S.transpose()), Eigen::EigenvaluesOnly)
                                  .eigenvalues();
  const double lo = eig.minCoeff();
  const double hi = eig.maxCoeff();
  if (!(lo > 0)) {
    throw common::NumericalError(name + ": expected positive definite (" + why + "), got smallest eigenvalue " +
                         detail::format_number(lo) + (lo == 0 ? " (singular)" : ""));
  }
  if (hi / lo > kMaxCondition) {
    throw common::NumericalError(name + ": expected condition number <= 1e12 (" + why + "), got " +
                         detail::format_number(hi / lo) + " (ill-conditioned: eigenvalues in [" +
                         detail::format_number(lo) + ", " + detail::format_number(hi) + "])");
  }
}

Eigen::MatrixXd spd_solve(const Eigen::MatrixXd& S, const Eigen::MatrixXd& rhs, const std::string& name) {
  const Eigen::LLT<Eigen::MatrixXd> llt(0.5 * (S + S.transpose()));
  if (llt.info() != Eigen::Success) {
    throw common::NumericalError(name + ": Cholesky factorization failed (not positive definite)");
  }
  if (!(llt.rcond() > 1.0 / kMaxCondition)) {
    throw common::NumericalError(name + ": expected reciprocal condition number >= 1e-12, got " +
                         detail::format_number(llt.rcond()));
  }
  return llt.solve(rhs);
}

}  // namespace

ObserverMatrices derive_observer_matrices(const Model& model, const Eigen::MatrixXd& K,
                                          const Eigen::MatrixXd& L, const Eigen::MatrixXd& Q) {
  const AugmentedSystem sys = augment(model);
  const Eigen::Index n = model.n();
  const Eigen::Index m = model.m();
  const Eigen::Index p = model.p();
  require_shape(K, p, p, "K", "p x p, p = n + m");
  require_shape(L, m, p, "L", "m x p");
  require_shape(Q, p, p, "Q", "p x p");
  require_finite(L, "L");

  ObserverMatrices out;
  // (21): correction gain K^-1 L^T (K = K^T > 0, Theorem 2).
  require_spd(K, "K", "Theorem 2 needs K = K^T > 0");
  out.correction_gain = spd_solve(K, L.transpose(), "K");

  // (24): Xi = 2 (Phi_a Phi_a^T + Q)^-1 (Q = Q^T > 0).
  require_spd(Q, "Q", "(24) needs Q = Q^T > 0");
  const Eigen::MatrixXd S = sys.Phi_a * sys.Phi_a.transpose() + Q;
  require_spd(S, "Phi_a Phi_a^T + Q", "(24)");
  out.xi = 2.0 * spd_solve(S, Eigen::MatrixXd::Identity(p, p), "Phi_a Phi_a^T + Q");
  out.xi = 0.5 * (out.xi + out.xi.transpose());

  // (22): attack gain Phi_a^T Xi.
  out.attack_gain = sys.Phi_a.transpose() * out.xi;

  // Initialization x^_0 = x_prior + C^+ (y_0 - C x_prior): Moore-Penrose pseudo-inverse.
  out.initial_state_map = Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd>(model.C).pseudoInverse();
  if (out.initial_state_map.rows() != n || out.initial_state_map.cols() != m) {
    throw common::InternalError("models/observer_matrices: C^+ is " + common::text::shape(out.initial_state_map) +
                                ", expected n x m = " + std::to_string(n) + " x " + std::to_string(m));
  }

  require_finite(out.correction_gain, "K^-1 L^T");
  require_finite(out.xi, "Xi");
  require_finite(out.attack_gain, "Phi_a^T Xi");
  require_finite(out.initial_state_map, "C^+");
  return out;
}

}  // namespace spoofguard::models
