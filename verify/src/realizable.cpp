// Check `realizable` (docs/verify.md, "Theorem R"; docs/math.md 10): the refusal witnesses, the
// search of the Lyapunov matrix on the SDP's barrier (barrier_sdp.hpp), the certificate of the point
// found, and the rate.
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <string>
#include <vector>

#include "barrier_sdp.hpp"
#include "decay_steps.hpp"
#include "realizable_rounding.hpp"
#include "spoofguard/common/math_constants.hpp"
#include "spoofguard/common/number_text.hpp"
#include "spoofguard/verify/detectability.hpp"
#include "spoofguard/verify/identifiability.hpp"
#include "spoofguard/verify/realizable.hpp"
#include "spoofguard/verify/sampling_pattern.hpp"
#include "rounding_error.hpp"

namespace spoofguard::verify {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

using common::kPi;
using detail::kUnitCircleTolerance;
constexpr int kCircleSamples = 64;             // genuine linearizations |d| = dt v_max examined for witnesses
// The certified shift s is this fraction of -lambda_max of the block found (the rest absorbs rounding).
constexpr double kShiftFraction = 0.99;

std::string text(double x) { return common::text::number(x, 3); }

// The genuine linearizations whose quotient is examined for a witness: the circle |d| = dt v_max
// (v = v_max, a small heading error, every mean heading) and d = 0 (car_like); the linear part (generic).
std::vector<MatrixXd> genuine_linearizations(const models::Model& model) {
  std::vector<MatrixXd> out{MatrixXd::Zero(model.n(), model.n())};
  if (model.kind != models::ModelKind::kCarLike) return out;
  const double radius = model.dt * model.vehicle.v_max;
  for (int i = 0; i < kCircleSamples; ++i) {
    MatrixXd D = MatrixXd::Zero(model.n(), model.n());
    D(0, 2) = radius * std::cos(2.0 * kPi * i / kCircleSamples);
    D(1, 2) = radius * std::sin(2.0 * kPi * i / kCircleSamples);
    out.push_back(D);
  }
  return out;
}

std::string describe_witness(const models::Model& model, const VectorXd& xi, std::complex<double> lambda) {
  const int n = model.n(), m = model.m(), q = model.q();
  const std::vector<std::string> names = augmented_state_names(model);
  std::string parts;
  const double largest = xi.cwiseAbs().maxCoeff();
  for (int i = 0; i < n + m + q; ++i) {
    if (std::abs(xi(i)) < 0.3 * largest) continue;
    const std::string name = i < n + m ? names[static_cast<std::size_t>(i)] : "theta" + std::to_string(i - n - m + 1);
    parts += (parts.empty() ? "" : ", ") + name + "~";
  }
  const VectorXd x = xi.head(n), w = xi.segment(n, m), theta = xi.tail(q);
  const double seen = (model.C * x + model.Phi * theta).norm() + w.norm();
  std::string out = "the quotient keeps the eigenvalue " + text(lambda.real()) +
                    (std::abs(lambda.imag()) > 1e-12 ? (lambda.imag() > 0 ? " + " : " - ") + text(std::abs(lambda.imag())) + "i" : "") +
                    " (|lambda| = " + text(std::abs(lambda)) + "): the error along " + parts + " does not converge";
  if (std::abs(lambda - 1.0) < 1e-6 && seen < 1e-6 * xi.norm()) {
    out += "; no measurement sees it (C x~ + Phi theta~ = 0, w~ = 0) and it is not in N, so it is not observable";
  }
  return out;
}

// The witness of the largest |lambda| over the genuine linearizations; spectral radius returned.
double find_witness(const models::Model& model, const RealizableProblem& problem, const MatrixXd& M,
                    const MatrixXd& Gamma, RealizableCheck& check) {
  const MatrixXd& U = problem.neutral.complement;
  double radius = 0;
  QuotientWitness worst;
  for (const MatrixXd& D : genuine_linearizations(model)) {
    const MatrixXd Jq = U.transpose() * joint_error_matrix(model, M, Gamma, D) * U;
    const Eigen::EigenSolver<MatrixXd> eigen(Jq, true);
    for (Eigen::Index i = 0; i < Jq.rows(); ++i) {
      const std::complex<double> lambda = eigen.eigenvalues()(i);
      if (std::abs(lambda) <= radius + 1e-12) continue;  // ties: the first (d = 0) linearization's
      radius = std::abs(lambda);
      worst.eigenvalue = lambda;
      worst.direction = U * eigen.eigenvectors().col(i).real();
      if (worst.direction.norm() < 1e-12) worst.direction = U * eigen.eigenvectors().col(i).imag();
      worst.direction.normalize();
    }
  }
  bool over_period = false;
  const SamplingPattern pattern = problem.mode_count > 1 ? sampling_pattern(model) : SamplingPattern{};
  const double steps = static_cast<double>(pattern.periodic_schedule.size());
  for (const MatrixXd& D : problem.mode_count > 1 ? genuine_linearizations(model) : std::vector<MatrixXd>{}) {
    // the periodic pattern at a held D (10.9): its product over one period, per step
    MatrixXd product = MatrixXd::Identity(U.cols(), U.cols());
    for (const std::vector<bool>& sampled : pattern.periodic_schedule) {
      product = U.transpose() * sampled_joint_error_matrix(model, M, Gamma, D, sampled) * U * product;
    }
    const Eigen::EigenSolver<MatrixXd> eigen(product, true);
    for (Eigen::Index i = 0; i < product.rows(); ++i) {
      const std::complex<double> mu = eigen.eigenvalues()(i);
      const double per_step = std::pow(std::abs(mu), 1.0 / steps);
      if (per_step <= radius + 1e-12) continue;
      radius = per_step;
      over_period = true;
      worst.eigenvalue = mu;
      worst.direction = U * eigen.eigenvectors().col(i).real();
      if (worst.direction.norm() < 1e-12) worst.direction = U * eigen.eigenvectors().col(i).imag();
      worst.direction.normalize();
    }
  }
  if (radius >= 1.0 - kUnitCircleTolerance) {
    worst.description = describe_witness(model, worst.direction, worst.eigenvalue);
    if (over_period) {
      worst.description = "under the declared sampling pattern (" + pattern.description + "), over one period of " +
                          text(steps) + " steps, " + worst.description + " (per step |lambda|^(1/" + text(steps) +
                          ") = " + text(radius) + ")";
    }
    check.witnesses.push_back(worst);
  }
  return radius;
}

// The blocks to certify at (P, epsilon): J_i^T P J_i - P per vertex, or T(P, epsilon) (D27), and the
// same built from absolute values (for the rounding bound of forming them).
// The Lyapunov matrices P_g, one per mode of the sampling pattern (one when every channel is
// sampled every step).
using Lyapunov = std::vector<MatrixXd>;

int from_mode(const RealizableProblem& problem, std::size_t i) { return problem.vertex_from.empty() ? 0 : problem.vertex_from[i]; }
int to_mode(const RealizableProblem& problem, std::size_t i) { return problem.vertex_to.empty() ? 0 : problem.vertex_to[i]; }

std::vector<MatrixXd> lyapunov_blocks(const RealizableProblem& problem, const Lyapunov& Ps, double e1, double e2,
                                      bool absolute) {
  std::vector<MatrixXd> blocks;
  const MatrixXd& P = Ps.front();
  if (problem.route == RealizableRoute::kSProcedure) {
    if (!absolute) return {problem.s_procedure_matrix(P, e1, e2)};
    // |J|^T |P| |J| + |P| + (e1 |rho| + e2 beta) |U_z|^T |U_z|,  |J|^T |P| |B| + |c| |B|,  |B|^T |P| |B| + e2 I
    const MatrixXd J = problem.vertices.front().cwiseAbs(), B = problem.input_map.cwiseAbs();
    const MatrixXd& U = problem.neutral.complement;
    const MatrixXd U_z = U.topRows(U.rows() - problem.attack_count).cwiseAbs();
    const MatrixXd Pa = P.cwiseAbs();
    const LmiConstants& c = problem.constants;
    const double cross = std::abs(c.eta * e2 - e1) / 2.0;
    const Eigen::Index dq = J.rows(), n = B.cols();
    MatrixXd T(dq + n, dq + n);
    T.topLeftCorner(dq, dq) = J.transpose() * Pa * J + Pa + (e1 * std::abs(c.rho) + e2 * c.beta) * U_z.transpose() * U_z;
    T.topRightCorner(dq, n) = J.transpose() * Pa * B + cross * B;
    T.bottomLeftCorner(n, dq) = T.topRightCorner(dq, n).transpose();
    T.bottomRightCorner(n, n) = B.transpose() * Pa * B + e2 * MatrixXd::Identity(n, n);
    return {T};
  }
  for (std::size_t i = 0; i < problem.vertices.size(); ++i) {
    // J^T P_to J - P_from (D31); one mode: J^T P J - P (D28)
    const MatrixXd& J = problem.vertices[i];
    const MatrixXd& P_from = Ps[static_cast<std::size_t>(from_mode(problem, i))];
    const MatrixXd& P_to = Ps[static_cast<std::size_t>(to_mode(problem, i))];
    if (absolute) {
      blocks.push_back(J.cwiseAbs().transpose() * P_to.cwiseAbs() * J.cwiseAbs() + P_from.cwiseAbs());
    } else {
      blocks.push_back(J.transpose() * P_to * J - P_from);
    }
  }
  return blocks;
}

// What the quotient's computed basis and J's own formation add to each block (docs/math.md 10.7):
// with delta_i >= ||J_q,i - exact||, ||G^T P G - exact|| <= (2 ||G|| + delta) delta ||P|| for
// G = J_q (polytope) or G = [J_q B] (S-procedure, plus the terms of U_z and the cross term). With a
// sampling pattern P is the P_to of the vertex's step; -P_from is exact (10.9).
std::vector<double> quotient_error(const RealizableProblem& problem, const detail::QuotientRounding& rounding,
                                   const Lyapunov& Ps, double e1, double e2) {
  const double p_norm = Ps.front().norm(), eps = rounding.basis_distance;
  std::vector<double> out;
  if (problem.route == RealizableRoute::kSProcedure) {
    const double delta = rounding.vertex_error.front() + eps;  // B = U_x^T is exact in U
    const double g = rounding.vertex_norm.front() + problem.input_map.norm();
    const MatrixXd& U = problem.neutral.complement;
    const double u_z = U.topRows(U.rows() - problem.attack_count).norm();
    const LmiConstants& c = problem.constants;
    const double cross = std::abs(c.eta * e2 - e1) / 2.0;
    out.push_back((2.0 * g + delta) * delta * p_norm + (e1 * std::abs(c.rho) + e2 * c.beta) * (2.0 * u_z + eps) * eps +
                  2.0 * cross * eps);
    return out;
  }
  for (std::size_t i = 0; i < rounding.vertex_error.size(); ++i) {
    const double delta = rounding.vertex_error[i];
    out.push_back((2.0 * rounding.vertex_norm[i] + delta) * delta * Ps[static_cast<std::size_t>(to_mode(problem, i))].norm());
  }
  return out;
}

VectorXd starting_point(const RealizableProblem& problem, const SdpaProblem& sdp) {
  const Eigen::Index d = problem.quotient_dimension();
  VectorXd y = VectorXd::Zero(sdp.c.size());
  Eigen::Index k = 0;
  for (int g = 0; g < problem.mode_count; ++g) {
    for (Eigen::Index i = 0; i < d; ++i) {
      for (Eigen::Index j = i; j < d; ++j, ++k) y(k) = i == j ? 0.5 : 0.0;  // P_g = I / 2
    }
  }
  if (problem.route == RealizableRoute::kSProcedure) {
    y(k++) = 1.0;   // epsilon1
    y(k++) = 10.0;  // epsilon2
  }
  // t strictly below the smallest eigenvalue of every LMI block at t = 0
  double t = std::numeric_limits<double>::infinity();
  const std::size_t lmi_blocks = sdp.block_sizes.size() - 2 * static_cast<std::size_t>(problem.mode_count) -
                                 (problem.route == RealizableRoute::kSProcedure ? 1 : 0);
  for (std::size_t b = 0; b < lmi_blocks; ++b) {
    const MatrixXd S = sdp.slack(static_cast<int>(b), y);
    t = std::min(t, Eigen::SelfAdjointEigenSolver<MatrixXd>(S, Eigen::EigenvaluesOnly).eigenvalues()(0));
  }
  y(k) = t - 1.0;
  return y;
}

// The problem and its rounding with the vertices scaled by `scale` = 1 / lambda: a margin s > 0 of
// (J_q / lambda)^T P (J_q / lambda) - P certifies V(eta+) <= lambda^2 (1 - s / p) V(eta).
struct ScaledProblem {
  RealizableProblem problem;
  detail::QuotientRounding rounding;
};

ScaledProblem scaled(const RealizableProblem& original, const detail::QuotientRounding& original_rounding,
                     double scale) {
  ScaledProblem out{original, original_rounding};
  for (std::size_t i = 0; i < out.problem.vertices.size(); ++i) {
    // the scaling rounds each entry once (u |J_q| / lambda); nothing when scale = 1
    const double scaled_rounding = scale == 1.0 ? 0.0 : kUnitRoundoff * scale * out.problem.vertices[i].norm();
    out.problem.vertices[i] *= scale;
    out.rounding.vertex_error[i] = out.rounding.vertex_error[i] * scale + scaled_rounding;
    out.rounding.vertex_norm[i] *= scale;
  }
  return out;
}

// A point of the SDP of Theorem R: P (and the multipliers), and what the solver said.
struct Candidate {
  Lyapunov P;
  double e1 = 0, e2 = 0;
  std::string solver_status;
  int solver_iterations = 0;
  bool target_reached = false;      // the feasibility target of BarrierOptions
  bool target_unreachable = false;  // its optimum above the target (a centred stage's bound)
};

Candidate solve(const RealizableProblem& problem, const detail::BarrierOptions& options) {
  const SdpaProblem sdp = problem.sdp();
  const detail::BarrierSolution solution = detail::solve_barrier_sdp(sdp, starting_point(problem, sdp), options);
  Candidate out;
  out.solver_status = solution.status;
  out.solver_iterations = solution.iterations;
  out.target_reached = solution.target_reached;
  out.target_unreachable = solution.target_unreachable;
  const Eigen::Index d = problem.quotient_dimension();
  Eigen::Index k = 0;
  for (int g = 0; g < problem.mode_count; ++g) {
    MatrixXd P(d, d);
    for (Eigen::Index i = 0; i < d; ++i) {
      for (Eigen::Index j = i; j < d; ++j, ++k) P(i, j) = P(j, i) = solution.y(k);
    }
    out.P.push_back(P);
  }
  if (problem.route == RealizableRoute::kSProcedure) out.e1 = solution.y(k), out.e2 = solution.y(k + 1);
  return out;
}

// The certificate of Theorem R at a candidate, for the (scaled) problem: P > 0 (-P certified negative
// definite) and each block shifted by s and certified negative definite with its formation bound
// (docs/math.md 10.7).
struct Attempt {
  bool found = false, certified = false;
  double shift = 0, rate = 1, lambda_min = 0, lambda_max = 0, e1 = 0, e2 = 0;  // lambda_*: over every P_g
  Lyapunov P;
  NegativeDefiniteCertificate positive_definite;  // of -P_g, the first not certified (else the last)
  std::vector<NegativeDefiniteCertificate> certificates;
  double worst_tau() const {
    double tau = 0;
    for (const NegativeDefiniteCertificate& c : certificates) tau = std::max(tau, c.tau);
    return tau;
  }
};

Attempt certify(const ScaledProblem& scaled_problem, double scale, const Lyapunov& P, double e1, double e2,
                double shift_fraction) {
  const RealizableProblem& problem = scaled_problem.problem;
  Attempt out;
  out.P = P;
  out.e1 = e1;
  out.e2 = e2;
  const Eigen::Index d = problem.quotient_dimension();
  out.lambda_min = std::numeric_limits<double>::infinity();
  for (const MatrixXd& P_g : P) {
    const Eigen::SelfAdjointEigenSolver<MatrixXd> p_eigen(P_g, Eigen::EigenvaluesOnly);
    out.lambda_min = std::min(out.lambda_min, p_eigen.eigenvalues()(0));
    out.lambda_max = std::max(out.lambda_max, p_eigen.eigenvalues()(d - 1) * (1.0 + gamma(4.0 * static_cast<double>(d))) +
                                                  gamma(4.0 * static_cast<double>(d)) * P_g.norm());
  }
  const std::vector<MatrixXd> blocks = lyapunov_blocks(problem, P, e1, e2, false);
  const std::vector<MatrixXd> absolute = lyapunov_blocks(problem, P, e1, e2, true);
  double largest = -std::numeric_limits<double>::infinity();
  for (const MatrixXd& T : blocks) {
    largest = std::max(largest, Eigen::SelfAdjointEigenSolver<MatrixXd>(T, Eigen::EigenvaluesOnly).eigenvalues().maxCoeff());
  }
  out.shift = -largest;
  if (!(largest < 0) || !(out.lambda_min > 0)) return out;
  out.found = true;
  out.shift = shift_fraction * -largest;
  // P is a matrix as stored, exactly symmetric (filled from y's upper triangle) and the same in the
  // exact quotient's coordinates up to the orthogonal Q of (R1), which keeps definiteness; -P is
  // formed exactly (a negation), so the formation bound is 0.
  out.certified = true;
  for (const MatrixXd& P_g : P) {
    out.positive_definite = certify_negative_definite(-P_g, 0.0);
    out.certified = out.positive_definite.definiteness == Definiteness::kCertified;
    if (!out.certified) break;
  }
  const std::vector<double> basis = quotient_error(problem, scaled_problem.rounding, P, e1, e2);
  for (std::size_t i = 0; i < blocks.size(); ++i) {
    // Symmetrized (J^T P J is symmetric only to rounding): one more rounding, counted in n_terms.
    const MatrixXd S = 0.5 * (blocks[i] + blocks[i].transpose());
    const MatrixXd shifted = S + out.shift * MatrixXd::Identity(S.rows(), S.cols());
    const double n_terms = 2.0 * static_cast<double>(blocks[i].rows()) + 7.0;
    const double formation =
        gamma(n_terms) * (absolute[i].norm() + out.shift * std::sqrt(static_cast<double>(blocks[i].rows()))) + basis[i];
    out.certificates.push_back(certify_negative_definite(shifted, formation));
    out.certified = out.certified && out.certificates.back().definiteness == Definiteness::kCertified;
  }
  // (D29) at lambda = 1 / scale, rounded up (the sqrt, the quotient, the product: gamma_8)
  if (out.certified) out.rate = std::sqrt(std::max(0.0, 1.0 - out.shift / out.lambda_max)) / scale * (1.0 + gamma(8.0));
  return out;
}

// The rate (polytope and linear routes; docs/verify.md "Rate", docs/math.md 10.4). The smallest
// rate a given P certifies is r(P) = max_i sqrt(lambda_max(P^-1 J_q,i^T P J_q,i)), a generalized
// eigenvalue (as computed: the certificate decides). It is certified just above, at a lambda whose
// decrease margin (1 - r^2 / lambda^2) lambda_min(P) clears the certificate's rounding bound tau
// (with shift 0: J_q^T P J_q - lambda^2 P < 0 itself, rate lambda). No quadratic certificate beats
// the vertices' spectral radius, so when r(P) of the margin's P is within kRateAccuracy of it
// nothing more is solved; else a bisection on lambda, each step only a feasibility solve of the
// same SDP with the vertices divided by lambda (a margin of at least kFeasibleMargin), whose P's own
// r(P) is then certified the same way. A step decides when its point is certified (the upper end
// falls) or when the solver proves that no point has that margin (the lower end rises: the margin
// only grows with lambda). When every step decided, the rate is within kRateAccuracy of every lambda
// at which the SDP has a margin above kFeasibleMargin (`rate_accuracy_reached`); a step that did not
// decide still raises the lower end, so that the bisection goes on, and is reported.
constexpr double kRateAccuracy = 1e-3;
constexpr double kFeasibleMargin = 1e-9;
constexpr int kMaxBisectionSteps = 12;  // 2^-10 < kRateAccuracy: the accuracy is reached first
constexpr int kOwnRateTries = 3;        // lambdas tried per P, the last at the largest allowed

double own_rate(const RealizableProblem& problem, const Lyapunov& P) {
  std::vector<Eigen::LLT<MatrixXd>> factors;
  for (const MatrixXd& P_g : P) {
    factors.emplace_back(P_g);
    if (factors.back().info() != Eigen::Success) return std::numeric_limits<double>::infinity();
  }
  double worst = 0;
  for (std::size_t i = 0; i < problem.vertices.size(); ++i) {
    // lambda_max(P_from^-1 J^T P_to J) = lambda_max(L^-1 J^T P_to J L^-T), P_from = L L^T
    const MatrixXd& J = problem.vertices[i];
    const Eigen::LLT<MatrixXd>& llt = factors[static_cast<std::size_t>(from_mode(problem, i))];
    const MatrixXd X = llt.matrixL().solve(J.transpose() * P[static_cast<std::size_t>(to_mode(problem, i))] * J);
    const MatrixXd S = llt.matrixL().solve(X.transpose());
    worst = std::max(worst, Eigen::SelfAdjointEigenSolver<MatrixXd>(0.5 * (S + S.transpose()), Eigen::EigenvaluesOnly)
                                .eigenvalues()
                                .maxCoeff());
  }
  return std::isfinite(worst) ? std::sqrt(worst) : std::numeric_limits<double>::infinity();
}

// Keeps a certified rate attempt when it beats check.rate, with what stands behind it.
void keep_if_better(const Attempt& a, double lambda, RealizableCheck& check) {
  if (!(a.rate < check.rate)) return;
  check.rate = a.rate;
  check.rate_lambda = lambda;
  check.rate_lyapunov = a.P.front();
  check.rate_mode_lyapunov = a.P;
  check.rate_lyapunov_lambda_min = a.lambda_min;
  check.rate_lyapunov_lambda_max = a.lambda_max;
  check.rate_certificate_tau = a.worst_tau();
}

// Certifies P at its own rate (no lambda above `largest`); keeps it when it beats check.rate.
// Returns the certified rate (infinity when nothing was certified). The last try is `largest`
// itself: in the bisection, the lambda at which the solver found the margin kFeasibleMargin.
double certify_own_rate(const RealizableProblem& problem, const detail::QuotientRounding& rounding, const Lyapunov& P,
                        double largest, RealizableCheck& check) {
  const double own = own_rate(problem, P);
  double lambda_min = std::numeric_limits<double>::infinity();
  for (const MatrixXd& P_g : P) {
    lambda_min = std::min(lambda_min, Eigen::SelfAdjointEigenSolver<MatrixXd>(P_g, Eigen::EigenvaluesOnly).eigenvalues()(0));
  }
  double lambda = own * (1.0 + 1e-6);
  for (int trial = 0; trial < kOwnRateTries; ++trial) {
    lambda = trial + 1 == kOwnRateTries ? largest : std::min(lambda, largest);
    if (!(lambda > 0 && lambda < 1.0)) break;
    const double scale = 1.0 / lambda;  // the certificate is about the vertices times this double
    const Attempt a = certify(scaled(problem, rounding, scale), scale, P, 0.0, 0.0, 0.0);
    if (a.certified) {
      keep_if_better(a, lambda, check);
      return a.rate;
    }
    if (lambda == largest) break;
    // the margin at lambda is at least (1 - own^2 / lambda^2) lambda_min(P): aim at 8 tau; when the
    // blocks were not even negative definite as computed (no tau), go to `largest`
    const double wanted = 8.0 * std::max(a.worst_tau(), kUnitRoundoff) / lambda_min;
    lambda = a.found && wanted < 0.5 ? std::max(lambda * (1.0 + 1e-6), own / std::sqrt(1.0 - wanted)) : largest;
  }
  return std::numeric_limits<double>::infinity();
}

void improve_rate(const RealizableProblem& problem, const detail::QuotientRounding& rounding, const Lyapunov& P,
                  RealizableCheck& check) {
  certify_own_rate(problem, rounding, P, 1.0, check);
  double lo = check.vertex_spectral_radius, hi = std::min(1.0, check.rate);
  detail::BarrierOptions feasibility;
  feasibility.objective_target = -kFeasibleMargin;  // c^T y = -t
  for (int step = 0; step < kMaxBisectionSteps && hi - lo > kRateAccuracy; ++step) {
    const double lambda = 0.5 * (lo + hi);
    const Candidate c = solve(scaled(problem, rounding, 1.0 / lambda).problem, feasibility);
    ++check.rate_bisection_steps;
    if (c.target_reached) {
      const double certified = certify_own_rate(problem, rounding, c.P, lambda, check);
      if (std::isfinite(certified)) {
        hi = std::min(hi, certified);
        continue;
      }
      check.rate_undecided.push_back("lambda " + text(lambda) + ": the point with margin " + text(kFeasibleMargin) +
                                     " is not certified");
    } else if (!c.target_unreachable) {
      check.rate_undecided.push_back("lambda " + text(lambda) + ": the barrier solver decided nothing (" +
                                     c.solver_status + ")");
    }
    lo = lambda;
  }
  check.rate_accuracy_reached = check.rate_undecided.empty() && hi - lo <= kRateAccuracy;
}

// The verdict at the margin's point: its certificate, then the rate.
void decide(const RealizableProblem& problem, const detail::QuotientRounding& rounding, const Candidate& candidate,
            RealizableCheck& check) {
  const Attempt first = certify(scaled(problem, rounding, 1.0), 1.0, candidate.P, candidate.e1, candidate.e2, kShiftFraction);
  check.solver_status = candidate.solver_status;
  check.solver_iterations = candidate.solver_iterations;
  check.lyapunov = first.P.front();
  check.mode_lyapunov = first.P;
  check.lyapunov_lambda_min = first.lambda_min;
  check.lyapunov_lambda_max = first.lambda_max;
  check.lyapunov_certificate = first.positive_definite;
  check.epsilon1 = first.e1;
  check.epsilon2 = first.e2;
  check.certificates = first.certificates;
  check.margin = first.shift;
  const std::string solver = "barrier solver: " + candidate.solver_status;
  if (!first.found) {
    check.verdict = Verdict::kInconclusive;
    check.reason = "the quotient's spectral radius is " + text(check.quotient_spectral_radius) +
                   " < 1 on the linearizations examined, but no Lyapunov function of Theorem R was found "
                   "(largest eigenvalue of the decrease condition " + text(-first.shift) + ", " + solver + ")";
    return;
  }
  if (!first.certified) {
    check.verdict = Verdict::kInconclusive;
    check.reason = "a Lyapunov function of Theorem R was found, but " +
                   (first.positive_definite.definiteness != Definiteness::kCertified
                        ? "its P is not certified positive definite (lambda_min(P) " + text(first.lambda_min) + " as computed)"
                        : "its margin " + text(first.shift) + " does not survive the rounding bound of the certificate") +
                   " (" + solver + ")";
    return;
  }
  check.rate = first.rate;
  check.rate_lambda = 1.0;
  check.rate_lyapunov_lambda_min = first.lambda_min;
  check.rate_lyapunov_lambda_max = first.lambda_max;
  check.rate_certificate_tau = first.worst_tau();
  if (problem.route != RealizableRoute::kSProcedure) improve_rate(problem, rounding, first.P, check);
  check.verdict = check.rate < 1.0 ? Verdict::kPass : Verdict::kInconclusive;
  if (check.verdict != Verdict::kPass) {
    check.reason = "the certified rate rounds to 1";
    return;
  }
  check.reason = "Theorem R holds (" + to_string(problem.route) + "): the realizable error converges to N at rate " +
                 text(check.rate) + " per step, certified with margin " + text(first.shift);
  if (problem.mode_count > 1) {
    check.reason += "; over the declared sampling pattern (" + problem.sampling_description + ", " +
                    std::to_string(problem.mode_count) +
                    " Lyapunov matrices): every sequence in which no source is missing for more than its period "
                    "minus one steps in a row, not random dropouts beyond that";
  }
  if (problem.route != RealizableRoute::kSProcedure && !check.rate_accuracy_reached) {
    check.reason += "; the rate's accuracy is not stated (" +
                    (check.rate_undecided.empty() ? std::string("the bisection did not close") : check.rate_undecided.front()) +
                    ")";
  }
}

}  // namespace

RealizableCheck check_realizable(const models::Model& model, const MatrixXd& correction_gain,
                                 const MatrixXd& attack_gain, const LmiConstants& constants, int vertex_count) {
  const RealizableProblem problem = realizable_problem(model, correction_gain, attack_gain, constants, vertex_count);
  RealizableCheck check;
  check.route = problem.route;
  check.neutral_dimension = problem.neutral.dimension();
  check.neutral_description = problem.neutral.description;
  check.quotient_dimension = problem.quotient_dimension();
  check.vertex_count = static_cast<int>(problem.vertices.size());
  check.mode_count = problem.mode_count;
  check.sampling_description = problem.sampling_description;
  if (!problem.sampling_trouble.empty()) {
    check.reason = problem.sampling_trouble;
    return check;
  }
  for (std::size_t i = 0; i < problem.vertices.size(); ++i) {
    // a lower bound on every certified rate: a vertex's own step repeated (one mode: every vertex;
    // a pattern: the steps 0 -> 0), and the periodic pattern's product per step (10.9)
    if (from_mode(problem, i) != to_mode(problem, i)) continue;
    const Eigen::VectorXcd lambda = Eigen::EigenSolver<MatrixXd>(problem.vertices[i], false).eigenvalues();
    check.vertex_spectral_radius = std::max(check.vertex_spectral_radius, lambda.cwiseAbs().maxCoeff());
  }
  if (problem.mode_count > 1) {
    check.vertex_spectral_radius = std::max(check.vertex_spectral_radius,
                                            periodic_quotient_radius(model, correction_gain, attack_gain, vertex_count));
  }
  if (!problem.neutral.trouble.empty()) {
    check.reason = problem.neutral.trouble;
    return check;
  }
  const detail::QuotientRounding rounding = detail::quotient_rounding(model, problem, correction_gain, attack_gain);
  if (!rounding.trouble.empty() || !std::isfinite(rounding.basis_distance)) {
    check.reason = rounding.trouble.empty() ? "the basis of N's complement cannot be bounded against the exact one"
                                            : rounding.trouble;
    return check;
  }
  check.quotient_spectral_radius = find_witness(model, problem, correction_gain, attack_gain, check);
  if (!check.witnesses.empty()) {
    check.verdict = Verdict::kFail;
    check.reason = "the realizable observer does not converge to N: " + check.witnesses.front().description;
    return check;
  }

  decide(problem, rounding, solve(problem, detail::BarrierOptions{}), check);
  return check;
}

}  // namespace spoofguard::verify
