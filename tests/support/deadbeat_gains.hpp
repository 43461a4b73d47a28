#pragma once
// The LMI-feasible "deadbeat" gains on the heading model (models/car_like_heading.toml): per channel
// M_i = [2; 1.5] makes G_i = [1 -2; 0.5 -1] nilpotent, so (27) can hold, but the joint realizable
// matrix of each attacked channel, [1 -2 0; 0.5 -1 0.5; -10/7 0 -3/7], has the eigenvalue 1 and the
// roots of l^2 + (10/7) l + 10/7 (|l|^2 = 10/7 > 1): the observer that runs diverges.
#include <Eigen/Dense>

#include "spoofguard/models/gains_record.hpp"

namespace spoofguard::test_support {

inline models::GainsRecord deadbeat_gains() {
  models::GainsRecord g;
  g.K = Eigen::MatrixXd::Zero(6, 6);
  g.L = Eigen::MatrixXd::Zero(3, 6);
  for (int i = 0; i < 3; ++i) {
    g.K(i, i) = 2.25, g.K(i, 3 + i) = g.K(3 + i, i) = -2.5, g.K(3 + i, 3 + i) = 6.0;
    g.L(i, i) = 0.75, g.L(i, 3 + i) = 4.0;
  }
  g.Q = 0.1 * Eigen::MatrixXd::Identity(6, 6);
  return g;
}

}  // namespace spoofguard::test_support
