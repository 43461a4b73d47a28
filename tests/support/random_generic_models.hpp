#pragma once
// A deterministic (seeded) generator of model files of kind "generic" (docs/model-format.md) for
// the solver cross-checks: random sizes, an A of chosen spectral radius (below, near and above 1),
// random C and Phi, A_f = a I, declared Assumption-3 constants and searched multipliers; some
// instances carry an undetectable mode (|lambda| > 1, C v = 0), which makes (27) infeasible
// (docs/math.md 7.2). The same seed gives the same texts on every platform: the random numbers
// come from std::mt19937_64 (whose output the standard fixes) through our own transforms, not
// through the implementation-defined std:: distributions.
#include <Eigen/Dense>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace spoofguard::test_support {

/// Uniform and normal numbers and matrices from mt19937_64's standardized output
/// (std::uniform_real_distribution and std::normal_distribution differ between standard libraries).
class Random {
 public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }  ///< [0, 1)
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  int integer(int lo, int hi) { return lo + static_cast<int>(uniform() * static_cast<double>(hi - lo + 1)); }
  double normal() {  // Box-Muller
    constexpr double kPi = 3.14159265358979323846;
    const double u1 = 1.0 - uniform(), u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
  }
  Eigen::MatrixXd normal(Eigen::Index rows, Eigen::Index cols) {
    Eigen::MatrixXd X(rows, cols);
    for (Eigen::Index i = 0; i < rows; ++i) {
      for (Eigen::Index j = 0; j < cols; ++j) X(i, j) = normal();
    }
    return X;
  }
  Eigen::MatrixXd symmetric(Eigen::Index n) {  ///< X + X^T, X standard normal
    const Eigen::MatrixXd X = normal(n, n);
    return X + X.transpose();
  }

 private:
  std::mt19937_64 engine_;
};

enum class RadiusClass { kStable, kNearOne, kUnstable };
std::string to_string(RadiusClass c);

struct GenericInstance {
  std::string label;           ///< "random_<seed>_<index>", also the model name
  std::string toml;            ///< the model file text (parse with models::parse_model)
  int n = 0, m = 0, q = 0;
  RadiusClass radius_class = RadiusClass::kStable;
  double spectral_radius = 0;  ///< of A as designed (before an undetectable mode was planted)
  bool undetectable = false;   ///< A v = lambda v with |lambda| >= 1.1 and C v = 0 (planted)
  double undetectable_lambda = 0;
  bool neutral = false;        ///< a neutral direction was planted (GeneratorOptions::neutral_every)
  double a = 0;                ///< A_f = a I
  double rho = 0, beta = 0, eta = 0;
};

struct GeneratorOptions {
  int n_min = 2, n_max = 8;    ///< n uniform in [n_min, n_max]; m in [1, n], q in [1, m]
  double dt = 0.05;
  /// Every `undetectable_every`-th instance (index % undetectable_every == undetectable_every - 1)
  /// gets an undetectable mode; 0: none.
  int undetectable_every = 6;
  /// Every `neutral_every`-th instance (index % neutral_every == 0, not an undetectable one) gets a
  /// neutral direction of the realizable observer (docs/math.md (D25)): A v = v for a unit v and
  /// Phi's first column = C v, so a constant error along v and an attack of the same size give the
  /// same measurement; 0: none.
  int neutral_every = 0;
  /// Declare rho = beta = eta = 0 (valid for f = 0, the linear models of Theorem R's tests).
  bool zero_constants = false;
};

/// Instance `index` of the stream `seed` (independent of the other indices). Radius classes
/// cycle with the index: stable (rho(A) in [0.3, 0.95]), near one ([0.97, 1.03]), unstable
/// ([1.05, 1.5]); a in [2, 15], rho in [0, 0.1], beta in [0, 0.02], eta in [0, 0.02], all uniform.
GenericInstance random_generic_model(std::uint64_t seed, int index, const GeneratorOptions& options = {});

/// Instances 0 .. count-1 of the stream `seed`.
std::vector<GenericInstance> random_generic_models(std::uint64_t seed, int count,
                                                   const GeneratorOptions& options = {});

}  // namespace spoofguard::test_support
