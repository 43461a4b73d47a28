#pragma once
// The rounding bound of check `realizable` beyond forming J_q^T P J_q - P from the computed J_q
// (docs/math.md 10.7): the computed basis U of N's complement against an exact one, the products
// inside the joint error matrix J, and the product U^T J U. Private to verify.
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "spoofguard/models/model.hpp"
#include "spoofguard/verify/realizable.hpp"
#include "spoofguard/verify/sampling_pattern.hpp"

namespace spoofguard::verify::detail {

struct QuotientRounding {
  double basis_distance = 0;         ///< epsilon_U >= ||U - U_exact Q||_2 (10.7, step 1)
  std::vector<double> vertex_error;  ///< delta_i >= ||fl(U^T J(D_i) U) - Q^T U_exact^T J_exact(D_i) U_exact Q||_2
  std::vector<double> vertex_norm;   ///< ||J_q,i||_F of the computed quotient
  std::string trouble;               ///< non-empty: J(D_i) N_b != N_b beyond rounding (N is not N)
};

/// The bounds of docs/math.md 10.7 for the gains as held, one per vertex of `problem`: its D_i
/// (car_like: the polygon's; generic: D = 0) and the channels its step samples (10.9: the mask is
/// applied exactly, to C, Phi and M's columns, so the bound is that of the masked model).
QuotientRounding quotient_rounding(const models::Model& model, const RealizableProblem& problem,
                                   const Eigen::MatrixXd& correction_gain, const Eigen::MatrixXd& attack_gain);

}  // namespace spoofguard::verify::detail
