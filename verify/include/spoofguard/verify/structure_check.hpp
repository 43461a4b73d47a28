#pragma once
// Check 1 of spoofguard-verify: sizes, finiteness, symmetry and definiteness of the candidate gains.
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "spoofguard/models/model.hpp"
#include "spoofguard/verify/verdict.hpp"

namespace spoofguard::verify {

/// Relative asymmetry max|K - K^T| / max|K| allowed for "K symmetric" (JSON keeps 17 digits, so a
/// symmetric K written by anyone reads back exactly; 1e-12 admits a MATLAB round trip).
inline constexpr double kSymmetryTolerance = 1e-12;

struct StructureCheck {
  Verdict verdict = Verdict::kFail;
  std::vector<std::string> problems;  ///< one sentence per failed condition (empty on pass)
  bool sizes_match = false;           ///< K p x p, L m x p, Q p x p
  bool all_finite = false;
  double k_asymmetry = 0;             ///< max|K - K^T| (absolute)
  double k_relative_asymmetry = 0;    ///< max|K - K^T| / max|K|
  double q_asymmetry = 0;             ///< max|Q - Q^T|
  double k_min_eigenvalue = 0, k_max_eigenvalue = 0;  ///< of the symmetric part of K
  double q_min_eigenvalue = 0, q_max_eigenvalue = 0;  ///< of the symmetric part of Q
  double k_condition = 0;             ///< k_max / k_min (infinite when k_min <= 0)
};

/// K symmetric (within kSymmetryTolerance) and positive definite, Q symmetric positive definite.
StructureCheck check_structure(const models::Model& model, const Eigen::MatrixXd& K,
                               const Eigen::MatrixXd& L, const Eigen::MatrixXd& Q);

}  // namespace spoofguard::verify
