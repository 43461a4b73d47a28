#pragma once
// A matrix of a gains record (rows of numbers in JSON, as spoofguard-synth writes K and L), read for
// the tool tests that check a written record independently of the library's reader.
#include <Eigen/Dense>
#include <nlohmann/json.hpp>

namespace spoofguard::tool_test {

inline Eigen::MatrixXd matrix(const nlohmann::json& rows) {
  Eigen::MatrixXd X(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(rows.at(0).size()));
  for (Eigen::Index i = 0; i < X.rows(); ++i) {
    for (Eigen::Index j = 0; j < X.cols(); ++j) X(i, j) = rows.at(i).at(j).get<double>();
  }
  return X;
}

}  // namespace spoofguard::tool_test
