#pragma once
// How verify's messages and tables print numbers and shapes (private to verify/src).
#include <Eigen/Core>
#include <cmath>
#include <sstream>
#include <string>

namespace spoofguard::common::text {

/// `digits` significant digits ("inf", "-inf", "nan" for non-finite values).
inline std::string number(double x, int digits = 6) {
  if (!std::isfinite(x)) return std::isnan(x) ? "nan" : (x > 0 ? "inf" : "-inf");
  std::ostringstream s;
  s.precision(digits);
  s << x;
  return s.str();
}

/// "R x C".
inline std::string shape(const Eigen::MatrixXd& m) {
  return std::to_string(m.rows()) + " x " + std::to_string(m.cols());
}

}  // namespace spoofguard::common::text
