#include "spoofguard/verify/structure_check.hpp"

#include "spoofguard/common/number_text.hpp"

#include <cmath>
#include <limits>
#include <sstream>

namespace spoofguard::verify {
namespace {

using common::text::number;
std::string size_text(const Eigen::MatrixXd& m) { return common::text::shape(m); }

// Extreme eigenvalues of the symmetric part (what every quadratic form x^T K x sees).
void extreme_eigenvalues(const Eigen::MatrixXd& m, double& lo, double& hi) {
  const Eigen::MatrixXd sym = 0.5 * (m + m.transpose());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(sym, Eigen::EigenvaluesOnly);
  lo = eig.eigenvalues().minCoeff();
  hi = eig.eigenvalues().maxCoeff();
}

}  // namespace

StructureCheck check_structure(const models::Model& model, const Eigen::MatrixXd& K,
                               const Eigen::MatrixXd& L, const Eigen::MatrixXd& Q) {
  StructureCheck r;
  const Eigen::Index p = model.p(), m = model.m();
  r.sizes_match = K.rows() == p && K.cols() == p && L.rows() == m && L.cols() == p &&
                  Q.rows() == p && Q.cols() == p;
  if (!r.sizes_match) {
    r.problems.push_back("sizes: expected K " + std::to_string(p) + " x " + std::to_string(p) + ", L " +
                         std::to_string(m) + " x " + std::to_string(p) + ", Q " + std::to_string(p) +
                         " x " + std::to_string(p) + " (p = n + m), got K " + size_text(K) + ", L " +
                         size_text(L) + ", Q " + size_text(Q));
    return r;
  }
  r.all_finite = K.allFinite() && L.allFinite() && Q.allFinite();
  if (!r.all_finite) {
    r.problems.push_back("a gain entry is not finite (NaN or Inf)");
    return r;
  }
  r.k_asymmetry = (K - K.transpose()).cwiseAbs().maxCoeff();
  const double k_scale = K.cwiseAbs().maxCoeff();
  r.k_relative_asymmetry = k_scale > 0 ? r.k_asymmetry / k_scale : 0.0;
  r.q_asymmetry = (Q - Q.transpose()).cwiseAbs().maxCoeff();
  const double q_scale = Q.cwiseAbs().maxCoeff();
  const double q_relative_asymmetry = q_scale > 0 ? r.q_asymmetry / q_scale : 0.0;
  extreme_eigenvalues(K, r.k_min_eigenvalue, r.k_max_eigenvalue);
  extreme_eigenvalues(Q, r.q_min_eigenvalue, r.q_max_eigenvalue);
  r.k_condition = r.k_min_eigenvalue > 0 ? r.k_max_eigenvalue / r.k_min_eigenvalue
                                         : std::numeric_limits<double>::infinity();

  if (r.k_relative_asymmetry > kSymmetryTolerance) {
    r.problems.push_back("K is not symmetric: max|K - K^T| = " + number(r.k_asymmetry) + " (" +
                         number(r.k_relative_asymmetry) + " of max|K|, allowed " +
                         number(kSymmetryTolerance) + ")");
  }
  if (q_relative_asymmetry > kSymmetryTolerance) {
    r.problems.push_back("Q is not symmetric: max|Q - Q^T| = " + number(r.q_asymmetry));
  }
  // Positive definite with a margin over the eigensolver's rounding (about p u ||K||).
  const double k_floor = 64.0 * static_cast<double>(p) * std::numeric_limits<double>::epsilon() *
                         std::abs(r.k_max_eigenvalue);
  if (!(r.k_min_eigenvalue > k_floor)) {
    r.problems.push_back("K is not positive definite: smallest eigenvalue " + number(r.k_min_eigenvalue));
  }
  const double q_floor = 64.0 * static_cast<double>(p) * std::numeric_limits<double>::epsilon() *
                         std::abs(r.q_max_eigenvalue);
  if (!(r.q_min_eigenvalue > q_floor)) {
    r.problems.push_back("Q is not positive definite: smallest eigenvalue " + number(r.q_min_eigenvalue));
  }
  r.verdict = r.problems.empty() ? Verdict::kPass : Verdict::kFail;
  return r;
}

}  // namespace spoofguard::verify
