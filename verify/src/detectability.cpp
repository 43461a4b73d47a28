#include "spoofguard/verify/detectability.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace spoofguard::verify {
namespace {

std::string number(double x) {
  std::ostringstream s;
  s.precision(6);
  s << x;
  return s.str();
}

std::string eigenvalue_text(std::complex<double> lambda) {
  if (std::abs(lambda.imag()) <= 1e-12 * std::max(1.0, std::abs(lambda))) return number(lambda.real());
  return number(lambda.real()) + (lambda.imag() < 0 ? " - " : " + ") + number(std::abs(lambda.imag())) + "i";
}

// "heading error phi" for a direction along one state, else a combination "0.71 x + 0.71 y".
std::string direction_text(const Eigen::VectorXcd& v, const std::vector<std::string>& names,
                           const models::Model& model) {
  Eigen::Index largest = 0;
  v.cwiseAbs().maxCoeff(&largest);
  const double rest = std::sqrt(std::max(0.0, v.squaredNorm() - std::norm(v(largest))));
  if (rest <= 1e-9) {
    const std::string& name = names[static_cast<std::size_t>(largest)];
    if (model.kind == models::ModelKind::kCarLike && name == "phi") return "heading error phi";
    return "error in " + name;
  }
  std::ostringstream s;
  s.precision(3);
  bool first = true;
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (std::abs(v(i)) <= 1e-9) continue;
    const double re = v(i).real();
    if (!first) s << (re < 0 ? " - " : " + ");
    else if (re < 0) s << "-";
    s << std::abs(re) << " " << names[static_cast<std::size_t>(i)];
    first = false;
  }
  return "error direction " + s.str();
}

}  // namespace

std::vector<std::string> augmented_state_names(const models::Model& model) {
  std::vector<std::string> names;
  if (model.kind == models::ModelKind::kCarLike && model.n() == 3) {
    names = {"x", "y", "phi"};
  } else {
    for (int i = 1; i <= model.n(); ++i) names.push_back("x" + std::to_string(i));
  }
  for (int i = 1; i <= model.m(); ++i) names.push_back("w" + std::to_string(i));
  return names;
}

// PBH (docs/math.md 7.2): lambda with |lambda| >= 1 is undetectable iff [Aa - lambda I; Ca] loses
// rank; the null vectors are the directions Ca cannot see.
DetectabilityCheck check_detectability(const models::Model& model, const models::AugmentedSystem& system,
                                       double c1) {
  DetectabilityCheck r;
  const Eigen::MatrixXd& Aa = system.Aa;
  const Eigen::MatrixXd& Ca = system.Ca;
  const Eigen::Index p = Aa.rows();
  Eigen::MatrixXd stacked(p + Ca.rows(), p);
  stacked << Aa, Ca;
  const double scale = std::max(1.0, stacked.jacobiSvd().singularValues()(0));
  r.tolerance = 1e-9 * scale;
  r.unit_circle_tolerance = 1e-9;
  const auto names = augmented_state_names(model);

  Eigen::ComplexEigenSolver<Eigen::MatrixXcd> eig(Aa.cast<std::complex<double>>());
  std::vector<std::complex<double>> tested;
  for (Eigen::Index k = 0; k < p; ++k) {
    const std::complex<double> lambda = eig.eigenvalues()(k);
    if (std::abs(lambda) < 1.0 - r.unit_circle_tolerance) continue;
    // A repeated eigenvalue is tested once; its whole null space is reported.
    const bool seen = std::any_of(tested.begin(), tested.end(), [&](std::complex<double> t) {
      return std::abs(t - lambda) <= 1e-7 * std::max(1.0, std::abs(lambda));
    });
    if (seen) continue;
    tested.push_back(lambda);
    Eigen::MatrixXcd pbh(p + Ca.rows(), p);
    pbh << Aa.cast<std::complex<double>>() - lambda * Eigen::MatrixXcd::Identity(p, p),
        Ca.cast<std::complex<double>>();
    Eigen::JacobiSVD<Eigen::MatrixXcd> svd(pbh, Eigen::ComputeFullV);
    const auto& sigma = svd.singularValues();
    for (Eigen::Index j = 0; j < p; ++j) {
      if (sigma(j) > r.tolerance) continue;
      UndetectableMode mode;
      mode.eigenvalue = lambda;
      mode.pbh_sigma_min = sigma(j);
      Eigen::VectorXcd v = svd.matrixV().col(j);
      Eigen::Index largest = 0;
      v.cwiseAbs().maxCoeff(&largest);
      v *= std::conj(v(largest)) / std::abs(v(largest));  // largest entry real and positive
      for (Eigen::Index i = 0; i < v.size(); ++i) {
        if (std::abs(v(i)) < 1e-14) v(i) = 0.0;
      }
      mode.direction = v;
      mode.description = direction_text(v, names, model) + " (eigenvalue " + eigenvalue_text(lambda) +
                         ", |lambda| = " + number(std::abs(lambda)) +
                         "): Aa v = lambda v and Ca v = 0, the measurement never sees it";
      r.modes.push_back(mode);
    }
  }
  if (r.modes.empty()) {
    r.verdict = Verdict::kPass;
    r.consequence = "(Aa, Ca) is detectable: every mode with |lambda| >= 1 is seen by Ca";
  } else {
    r.verdict = Verdict::kFail;
    r.consequence =
        "an undetectable mode with |lambda| >= 1 has G v = lambda v for every L, so (36), hence (27), needs "
        "c1 = nu + epsilon1 rho + epsilon2 beta < 0 (docs/math.md 7.2); with valid rho, beta >= 0 and "
        "nu > 0 no gains can satisfy (27). Here c1 = " +
        number(c1) + (c1 < 0 ? " < 0: possible only because a constant is invalid (see assumption3)"
                             : " >= 0: (27) is infeasible for every K, L");
  }
  return r;
}

}  // namespace spoofguard::verify
