// Theorem R's geometry (docs/math.md 10.2-10.4): the translation invariance of f, the neutral
// subspace N (D25), the polygon of heading linearizations (D28) and the quotient matrices (D26).
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "spoofguard/common/math_constants.hpp"
#include "spoofguard/common/error.hpp"
#include "spoofguard/verify/detectability.hpp"
#include "spoofguard/verify/identifiability.hpp"
#include "spoofguard/verify/realizable.hpp"
#include "rounding_error.hpp"

namespace spoofguard::verify {
namespace {

using Eigen::MatrixXd;

using common::kPi;
// R's singular values relative to the largest, after each block row of R is scaled to norm 1 (so
// neither the size of the sensor entries nor of A - I decides the rank): at most this is zero ...
constexpr double kZeroRelative = 1e-14;
// ... at least this is not; in between N's dimension is not decided by the data (inconclusive).
constexpr double kNonzeroRelative = 1e-6;
// The polygon is computed with its radius enlarged by this factor: the rounded corners
// (radius * cos, radius * sin, cos(pi / r) and the quotient, a few ulps each) then still enclose the
// exact polygon circumscribing the disc (docs/math.md 10.7).
constexpr double kPolygonInflation = 1.0 + 1e-12;
std::string join(const std::vector<std::string>& parts) {
  std::string out;
  for (std::size_t i = 0; i < parts.size(); ++i) out += (i == 0 ? "" : ", ") + parts[i];
  return out;
}

std::string describe(const models::Model& model, const MatrixXd& basis) {
  if (basis.cols() == 0) {
    return "N = {0}: the trusted channels and the dynamics tell every state error apart from the attack, "
           "so Theorem R certifies full convergence";
  }
  const std::vector<std::string> names = augmented_state_names(model);
  std::vector<std::string> states, attacks;
  for (int i = 0; i < model.n(); ++i) {
    if (basis.row(i).norm() > 1e-9) states.push_back(names[static_cast<std::size_t>(i)] + "^");
  }
  for (int j = 0; j < model.q(); ++j) {
    if (basis.row(model.p() + j).norm() > 1e-9) attacks.push_back("theta" + std::to_string(j + 1));
  }
  return "N has dimension " + std::to_string(basis.cols()) + ": constant errors of " + join(states) +
         " with w~ = 0 and an error of the attack estimate (" + join(attacks) +
         ") that explains them (C x~ + Phi theta~ = 0); the measurement cannot tell them apart, "
         "so no gains make them converge";
}

}  // namespace

std::string to_string(RealizableRoute route) {
  switch (route) {
    case RealizableRoute::kPolytope: return "polytope";
    case RealizableRoute::kLinear: return "linear";
    case RealizableRoute::kSProcedure: return "s_procedure";
  }
  return "polytope";
}

std::vector<int> translation_invariant_states(const models::Model& model) {
  std::vector<int> states;
  if (model.kind == models::ModelKind::kCarLike) return {0, 1};  // f depends on phi and u only (D16)
  const bool delta_f_zero = model.assumption3.beta && *model.assumption3.beta == 0.0 && model.assumption3.eta &&
                            *model.assumption3.eta == 0.0;
  if (delta_f_zero) {  // (14) with beta = eta = 0: |Delta f|^2 <= 0
    for (int i = 0; i < model.n(); ++i) states.push_back(i);
  }
  return states;
}

namespace {

// The equations of N (D25), one block of rows each, each block scaled to norm 1 (a block that is
// exactly zero is kept as is): w~ = 0; (A - I) x~ = 0; x~_i = 0 off the invariant states;
// C x~ + Phi theta~ = 0. The scaling changes R's rows, not its null space.
MatrixXd scaled_neutral_equations(const models::Model& model) {
  const int n = model.n(), m = model.m(), q = model.q(), size = n + m + q;
  const std::vector<int> invariant = translation_invariant_states(model);
  const int fixed = n - static_cast<int>(invariant.size());
  MatrixXd filter = MatrixXd::Zero(m, size), dynamics = MatrixXd::Zero(n, size), pinned = MatrixXd::Zero(fixed, size),
           residual = MatrixXd::Zero(m, size);
  filter.block(0, n, m, m) = MatrixXd::Identity(m, m);
  dynamics.block(0, 0, n, n) = model.A - MatrixXd::Identity(n, n);
  int row = 0;
  for (int i = 0; i < n; ++i) {
    if (std::find(invariant.begin(), invariant.end(), i) == invariant.end()) pinned(row++, i) = 1.0;
  }
  residual.block(0, 0, m, n) = model.C;
  residual.block(0, n + m, m, q) = model.Phi;
  MatrixXd R(m + n + fixed + m, size);
  R << filter, dynamics, pinned, residual;
  row = 0;
  for (const Eigen::Index rows : {Eigen::Index{m}, Eigen::Index{n}, Eigen::Index{fixed}, Eigen::Index{m}}) {
    const double norm = R.middleRows(row, rows).norm();
    if (norm > 0) R.middleRows(row, rows) /= norm;
    row += static_cast<int>(rows);
  }
  return R;
}

}  // namespace

NeutralSubspace neutral_subspace(const models::Model& model) {
  const MatrixXd R = scaled_neutral_equations(model);
  const Eigen::Index size = R.cols();
  const Eigen::JacobiSVD<MatrixXd> svd(R, Eigen::ComputeFullV);
  const Eigen::VectorXd& sigma = svd.singularValues();
  const double largest = sigma.size() > 0 ? sigma(0) : 0.0;
  NeutralSubspace neutral;
  neutral.equations_norm = largest;
  Eigen::Index rank = 0;
  for (Eigen::Index i = 0; i < sigma.size(); ++i) {
    if (sigma(i) > kNonzeroRelative * largest) {
      ++rank;
      neutral.smallest_kept_singular_value = sigma(i);
    } else if (sigma(i) > kZeroRelative * largest) {
      neutral.trouble = "the dimension of N is not decided: the scaled equations of N (D25) have the singular value " +
                        std::to_string(sigma(i) / largest) + " relative to the largest, neither zero nor clearly not";
    }
  }
  neutral.complement = svd.matrixV().leftCols(rank);
  neutral.basis = svd.matrixV().rightCols(size - rank);
  neutral.equations_residual = neutral.basis.cols() > 0 ? (R * neutral.basis).norm() : 0.0;
  // N_b must solve the equations to rounding level, or it is not N (a few ulps times ||R||).
  const double rounding = 16.0 * static_cast<double>(size) * kUnitRoundoff * std::max(largest, 1.0);
  if (neutral.trouble.empty() && neutral.equations_residual > rounding) {
    neutral.trouble = "the computed basis of N does not solve its equations (D25) to rounding level (residual " +
                      std::to_string(neutral.equations_residual) + ")";
  }
  neutral.description = describe(model, neutral.basis);
  return neutral;
}

std::vector<MatrixXd> heading_linearization_vertices(const models::Model& model, int vertex_count) {
  if (model.kind != models::ModelKind::kCarLike || vertex_count < 3) {
    throw common::InternalError("verify/realizable: heading linearizations need a car_like model and >= 3 vertices");
  }
  // Delta f = dt v (cos phi - cos phi^, sin phi - sin phi^, 0) = D x~ with the heading column
  // d = dt v sinc(e/2) (-sin phi_m, cos phi_m), phi_m the mean heading (D28): |d| <= dt v_max.
  const double radius = kPolygonInflation * model.dt * model.vehicle.v_max / std::cos(kPi / vertex_count);
  std::vector<MatrixXd> vertices;
  for (int i = 0; i < vertex_count; ++i) {
    const double angle = 2.0 * kPi * i / vertex_count;
    MatrixXd D = MatrixXd::Zero(model.n(), model.n());
    D(0, 2) = radius * std::cos(angle);
    D(1, 2) = radius * std::sin(angle);
    vertices.push_back(D);
  }
  return vertices;
}

QuotientGeometry quotient_geometry(const models::Model& model, int vertex_count) {
  QuotientGeometry g;
  g.complement = neutral_subspace(model).complement;
  g.cycle_linearizations.push_back(MatrixXd::Zero(model.n(), model.n()));
  if (model.kind == models::ModelKind::kCarLike) {
    g.vertices = heading_linearization_vertices(model, vertex_count);
    g.cycle_linearizations.insert(g.cycle_linearizations.end(), g.vertices.begin(), g.vertices.end());
  } else {
    g.vertices.push_back(MatrixXd::Zero(model.n(), model.n()));
  }
  const int modes = sampling_mode_count(model);
  g.pattern_declared = modes > 1 && modes <= kMaxSamplingModes;
  if (modes <= kMaxSamplingModes) {
    g.periodic_schedule = sampling_pattern(model).periodic_schedule;
    for (const std::vector<bool>& sampled : g.periodic_schedule) g.periodic_models.push_back(masked_model(model, sampled));
  }
  return g;
}

std::vector<MatrixXd> quotient_vertex_matrices(const QuotientGeometry& geometry, const models::Model& model,
                                               const MatrixXd& correction_gain, const MatrixXd& attack_gain) {
  const MatrixXd& U = geometry.complement;
  std::vector<MatrixXd> quotients;
  for (const MatrixXd& D : geometry.vertices) {
    quotients.push_back(U.transpose() * joint_error_matrix(model, correction_gain, attack_gain, D) * U);
  }
  return quotients;
}

std::vector<MatrixXd> quotient_vertex_matrices(const models::Model& model, const MatrixXd& correction_gain,
                                               const MatrixXd& attack_gain, int vertex_count) {
  return quotient_vertex_matrices(quotient_geometry(model, vertex_count), model, correction_gain, attack_gain);
}

}  // namespace spoofguard::verify
