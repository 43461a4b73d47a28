#pragma once
// Check 4 of spoofguard-verify: detectability of (Aa, Ca) by the PBH test (docs/math.md 7.2).
#include <Eigen/Dense>
#include <complex>
#include <string>
#include <vector>

#include "spoofguard/models/model.hpp"
#include "spoofguard/verify/verdict.hpp"

namespace spoofguard::verify {

/// A mode of Aa with |lambda| >= 1 that Ca does not see: Aa v = lambda v, Ca v = 0.
struct UndetectableMode {
  std::complex<double> eigenvalue;
  Eigen::VectorXcd direction;    ///< unit v (z coordinates), phase chosen so the largest entry is real > 0
  double pbh_sigma_min = 0;      ///< |[Aa - lambda I; Ca] v|: the PBH residual of the direction
  std::string description;       ///< e.g. "heading error phi: Aa v = v, Ca v = 0"
};

struct DetectabilityCheck {
  Verdict verdict = Verdict::kFail;  ///< pass: (Aa, Ca) detectable
  double tolerance = 0;              ///< sigma_min <= tolerance counts as rank deficient
  double unit_circle_tolerance = 0;  ///< |lambda| >= 1 - this counts as on or outside the circle
  std::vector<UndetectableMode> modes;
  std::string consequence;           ///< what an undetectable mode means for (27) (docs/math.md 7.2)
};

/// The modes of A on the unobservable subspace of (A, C) (null space of the observability matrix,
/// singular values <= 1e-9 of the largest), clustered (radius 1e-4 max(1, |lambda|), mean as the
/// eigenvalue) so that a defective eigenvalue is found; those with |lambda| >= 1 - 1e-9 are reported,
/// each direction a null vector of A - lambda I there, as z = [x; 0] (docs/math.md 7.2).
/// `c1` is c1 = nu + epsilon1 rho + epsilon2 beta of (35) for the constants in use (named in the
/// consequence when a mode exists).
DetectabilityCheck check_detectability(const models::Model& model, const models::AugmentedSystem& system,
                                       double c1);

/// Names of the augmented state z = [x; w]: car_like "x", "y", "phi", then "w1".."wm"; generic
/// "x1".."xn", "w1".."wm".
std::vector<std::string> augmented_state_names(const models::Model& model);

}  // namespace spoofguard::verify
