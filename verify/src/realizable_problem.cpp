// The semidefinite program of Theorem R for fixed gains (docs/math.md 10.4, (D27)-(D29)), in
// the SDPA form documented in realizable.hpp.
#include <Eigen/Dense>
#include <vector>

#include "spoofguard/common/error.hpp"
#include "spoofguard/verify/identifiability.hpp"
#include "spoofguard/verify/realizable.hpp"

namespace spoofguard::verify {
namespace {

using Eigen::MatrixXd;

// E_k: the symmetric unit matrix of P's k-th upper-triangle entry (row by row).
std::vector<MatrixXd> symmetric_units(Eigen::Index d) {
  std::vector<MatrixXd> units;
  for (Eigen::Index i = 0; i < d; ++i) {
    for (Eigen::Index j = i; j < d; ++j) {
      MatrixXd E = MatrixXd::Zero(d, d);
      E(i, j) = E(j, i) = 1.0;
      units.push_back(E);
    }
  }
  return units;
}

bool uses_s_procedure(const RealizableProblem& problem) { return problem.route == RealizableRoute::kSProcedure; }

// T(P, epsilon1, epsilon2) of (D27) as the sum of its parts: the P part for a unit P = E, and the
// parts of epsilon1 and epsilon2 (their coefficients), each (d + n) square.
MatrixXd s_procedure_p_part(const RealizableProblem& problem, const MatrixXd& E) {
  const MatrixXd& J = problem.vertices.front();
  const MatrixXd& B = problem.input_map;
  const Eigen::Index d = J.rows(), n = B.cols();
  MatrixXd T(d + n, d + n);
  T.topLeftCorner(d, d) = J.transpose() * E * J - E;
  T.topRightCorner(d, n) = J.transpose() * E * B;
  T.bottomLeftCorner(n, d) = T.topRightCorner(d, n).transpose();
  T.bottomRightCorner(n, n) = B.transpose() * E * B;
  return T;
}

MatrixXd s_procedure_multiplier_part(const RealizableProblem& problem, bool epsilon2) {
  const MatrixXd U = problem.neutral.complement;
  const Eigen::Index d = U.cols(), n = problem.input_map.cols();
  const MatrixXd& B = problem.input_map;               // = U_x^T
  const MatrixXd U_z = U.topRows(U.rows() - problem.attack_count);  // the z~ = (x~, w~) rows
  const LmiConstants& k = problem.constants;
  // epsilon1 (rho |z~|^2 - z~^T Delta f) + epsilon2 (beta |z~|^2 + eta z~^T Delta f - |Delta f|^2), z~ = U_z eta
  const double weight = epsilon2 ? k.beta : k.rho;
  const double cross = epsilon2 ? k.eta / 2.0 : -0.5;
  MatrixXd T = MatrixXd::Zero(d + n, d + n);
  T.topLeftCorner(d, d) = weight * U_z.transpose() * U_z;
  T.topRightCorner(d, n) = cross * B;
  T.bottomLeftCorner(n, d) = cross * B.transpose();
  if (epsilon2) T.bottomRightCorner(n, n) = -MatrixXd::Identity(n, n);
  return T;
}

}  // namespace

int RealizableProblem::lyapunov_variable_count() const {
  const int d = quotient_dimension();
  return mode_count * d * (d + 1) / 2;
}

int RealizableProblem::variable_count() const {
  return lyapunov_variable_count() + (uses_s_procedure(*this) ? 2 : 0) + 1;
}

MatrixXd RealizableProblem::s_procedure_matrix(const MatrixXd& P, double epsilon1, double epsilon2) const {
  return s_procedure_p_part(*this, P) + epsilon1 * s_procedure_multiplier_part(*this, false) +
         epsilon2 * s_procedure_multiplier_part(*this, true);
}

SdpaProblem RealizableProblem::sdp() const {
  const Eigen::Index d = quotient_dimension();
  const std::vector<MatrixXd> units = symmetric_units(d);
  const Eigen::Index unit_count = static_cast<Eigen::Index>(units.size());
  const bool s_procedure = uses_s_procedure(*this);
  const Eigen::Index variables = variable_count(), t_index = variables - 1;
  const Eigen::Index p_count = lyapunov_variable_count();
  const Eigen::Index n = input_map.cols();
  const auto from = [&](std::size_t i) { return vertex_from.empty() ? 0 : vertex_from[i]; };
  const auto to = [&](std::size_t i) { return vertex_to.empty() ? 0 : vertex_to[i]; };
  SdpaProblem sdp;
  sdp.c = Eigen::VectorXd::Zero(variables);
  sdp.c(t_index) = -1.0;
  const std::size_t lmi_blocks = s_procedure ? 1 : vertices.size();
  for (std::size_t i = 0; i < lmi_blocks; ++i) sdp.block_sizes.push_back(s_procedure ? d + n : d);
  for (int g = 0; g < mode_count; ++g) {
    sdp.block_sizes.push_back(d);  // P_g >= 0
    sdp.block_sizes.push_back(d);  // I - P_g >= 0
  }
  if (s_procedure) sdp.block_sizes.push_back(-4);  // epsilon_j >= 0, multiplier_max - epsilon_j >= 0
  const std::size_t blocks = sdp.block_sizes.size();
  sdp.F.assign(static_cast<std::size_t>(variables + 1), std::vector<MatrixXd>(blocks));
  const auto p_block = [&](int g) { return lmi_blocks + 2 * static_cast<std::size_t>(g); };
  const std::size_t box_block = lmi_blocks + 2 * static_cast<std::size_t>(mode_count);
  // F_0
  for (int g = 0; g < mode_count; ++g) sdp.F[0][p_block(g) + 1] = -MatrixXd::Identity(d, d);
  if (s_procedure) {
    MatrixXd box = MatrixXd::Zero(4, 4);
    box(1, 1) = box(3, 3) = -kRealizableMultiplierMax;
    sdp.F[0][box_block] = box;
  }
  // P_g's entries: -(J^T E_k J) in each LMI block whose step ends in g, +E_k in each that starts
  // in g (so -(J^T E J - E) when both), E_k in P_g >= 0, -E_k in I - P_g >= 0.
  for (Eigen::Index v = 0; v < p_count; ++v) {
    const int g = static_cast<int>(v / unit_count);
    auto& F = sdp.F[static_cast<std::size_t>(v + 1)];
    const MatrixXd& E = units[static_cast<std::size_t>(v % unit_count)];
    for (std::size_t i = 0; i < lmi_blocks; ++i) {
      if (s_procedure) {
        F[i] = -s_procedure_p_part(*this, E);
        continue;
      }
      const MatrixXd& J = vertices[i];
      const bool ends = to(i) == g, starts = from(i) == g;
      if (!ends && !starts) continue;
      MatrixXd block = MatrixXd::Zero(d, d);
      if (ends) block -= J.transpose() * E * J;
      if (starts) block += E;
      F[i] = block;
    }
    F[p_block(g)] = E;
    F[p_block(g) + 1] = -E;
  }
  if (s_procedure) {
    for (int j = 0; j < 2; ++j) {
      auto& F = sdp.F[static_cast<std::size_t>(p_count + j + 1)];
      F[0] = -s_procedure_multiplier_part(*this, j == 1);
      MatrixXd box = MatrixXd::Zero(4, 4);
      box(2 * j, 2 * j) = 1.0;
      box(2 * j + 1, 2 * j + 1) = -1.0;
      F[box_block] = box;
    }
  }
  for (std::size_t i = 0; i < lmi_blocks; ++i) {
    sdp.F[static_cast<std::size_t>(t_index + 1)][i] = -MatrixXd::Identity(sdp.block_sizes[i], sdp.block_sizes[i]);
  }
  return sdp;
}

RealizableProblem realizable_problem(const models::Model& model, const MatrixXd& correction_gain,
                                     const MatrixXd& attack_gain, const LmiConstants& constants, int vertex_count) {
  RealizableProblem problem;
  problem.neutral = neutral_subspace(model);
  problem.attack_count = model.q();
  problem.constants = constants;
  const MatrixXd& U = problem.neutral.complement;
  std::vector<MatrixXd> linearizations{MatrixXd::Zero(model.n(), model.n())};
  if (model.kind == models::ModelKind::kCarLike) linearizations = heading_linearization_vertices(model, vertex_count);
  SamplingPattern pattern;  // every channel every step unless the declared pattern can be treated
  pattern.transitions.push_back({0, 0, std::vector<bool>(static_cast<std::size_t>(model.m()), true)});
  pattern.description = "every channel every step";
  if (sampling_mode_count(model) > kMaxSamplingModes) {
    problem.sampling_trouble = "the sampling pattern has more than " + std::to_string(kMaxSamplingModes) +
                               " modes (the product of the slow sources' periods in steps): not treated";
  } else {
    pattern = sampling_pattern(model);
  }
  problem.mode_count = pattern.mode_count;
  // the declared pattern, also when it is not treated (the report says which one was refused)
  problem.sampling_description = sampling_description(model);
  // vertex i of transition t: J_q(D_i, S_t) (10.9), transitions in the pattern's order (0 -> 0 first)
  for (const SamplingTransition& step : pattern.transitions) {
    for (const MatrixXd& D : linearizations) {
      problem.vertices.push_back(U.transpose() *
                                 sampled_joint_error_matrix(model, correction_gain, attack_gain, D, step.sampled) * U);
      problem.vertex_from.push_back(step.from);
      problem.vertex_to.push_back(step.to);
      problem.vertex_linearization.push_back(D);
      problem.vertex_sampled.push_back(step.sampled);
    }
  }
  problem.input_map = problem.neutral.complement.topRows(model.n()).transpose();  // B = U^T [I_n; 0; 0]
  if (model.kind == models::ModelKind::kCarLike) {
    problem.route = RealizableRoute::kPolytope;
  } else if (translation_invariant_states(model).size() == static_cast<std::size_t>(model.n())) {
    problem.route = RealizableRoute::kLinear;  // beta = eta = 0: Delta f = 0
  } else {
    problem.route = RealizableRoute::kSProcedure;
  }
  if (problem.route == RealizableRoute::kSProcedure && problem.mode_count > 1) {
    problem.sampling_trouble = "a slow source (sample_period > dt) on the s_procedure route is not treated: "
                               "Theorem R over a sampling pattern is checked on the polytope and linear routes";
  }
  if (problem.quotient_dimension() == 0) {
    throw common::InternalError("verify/realizable: the quotient by N is empty");
  }
  return problem;
}

}  // namespace spoofguard::verify
