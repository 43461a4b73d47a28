#pragma once
// Models, gains and synthesis provenance built in memory for the emitter tests and for the
// generator of the synth-provenance headers that synth_provenance_header_test compiles.
#include <Eigen/Dense>
#include <random>
#include <string>

#include "spoofguard/models/model.hpp"
#include "spoofguard/codegen/emitter.hpp"

namespace spoofguard::test_support {

// A car-like model whose heading is measured and trusted: C = I_3, Phi = [I_2; 0] (docs/math.md 7.3, the
// configuration Theorem 2 can certify). Built here, not read from a file; dt and A_f are not round.
inline models::Model heading_model(std::mt19937_64& rng, const std::string& name = "heading_random") {
  std::uniform_real_distribution<double> u(0.5, 2.0);
  models::Model m;
  m.name = name;
  m.kind = models::ModelKind::kCarLike;
  m.dt = 0.01 * u(rng);
  m.source = "built/in/emitter_test.toml";
  m.source_sha256 = std::string(64, 'a');
  m.vehicle = {2.5 * u(rng), 1.5 * u(rng), 0.6 * u(rng), u(rng), u(rng)};
  m.has_vehicle = true;
  m.A = Eigen::MatrixXd::Identity(3, 3);
  m.C = Eigen::MatrixXd::Identity(3, 3);
  m.Phi = Eigen::MatrixXd::Zero(3, 2);
  m.Phi(0, 0) = 1.0;
  m.Phi(1, 1) = 1.0;
  m.A_f = Eigen::MatrixXd::Zero(3, 3);
  for (int i = 0; i < 3; ++i) m.A_f(i, i) = 10.0 * u(rng);
  m.alarm = {0.3 * u(rng), 0.1 * u(rng), 3, 17};
  return m;
}

inline Eigen::MatrixXd random_matrix(std::mt19937_64& rng, int rows, int cols) {
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::MatrixXd x(rows, cols);
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) x(i, j) = g(rng);
  }
  return x;
}
inline Eigen::MatrixXd random_spd(std::mt19937_64& rng, int p) {
  const Eigen::MatrixXd b = random_matrix(rng, p, p);
  Eigen::MatrixXd k = b * b.transpose() + 0.5 * Eigen::MatrixXd::Identity(p, p);
  return 0.5 * (k + k.transpose());  // exactly symmetric
}

// A synthesis provenance whose numbers need all 17 digits (not what synth would find: the emitter
// does not check them against (27), it only carries them).
inline codegen::SynthesisProvenance example_synthesis(std::mt19937_64& rng, bool certified,
                                             const std::string& scalar = "double",
                                             const std::string& solver = "ipopt") {
  std::uniform_real_distribution<double> u(0.5, 2.0);
  codegen::SynthesisProvenance s;
  s.solver = solver;
  s.scalar = scalar;
  s.certified = certified;
  if (!certified) s.not_certified_reason = "rho = -10 (declared) violates Assumption 3: witness z~ = (0.1, 0, 0)";
  s.theorem2_holds = certified;    // the reason above: the constants are invalid, so Theorem 2 does not apply
  s.alpha_condition_holds = true;  // (32) is a separate condition: it may hold either way
  s.margin = 1e-3 * u(rng);
  s.alpha_min = 1e2 * u(rng);
  s.epsilon1 = u(rng);
  s.epsilon2 = 1e-7 * u(rng);
  s.nu = 0.5 * s.margin;
  s.rho = 0.02 * u(rng);
  s.beta = -u(rng) / 3.0;
  s.eta = 0.0;
  s.constant_sources = "rho auto, beta auto, eta auto, epsilon1 searched, epsilon2 searched, nu searched";
  s.normalization = "1e-3 I <= K <= 1 I";
  return s;
}

}  // namespace spoofguard::test_support
