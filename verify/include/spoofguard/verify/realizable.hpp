#pragma once
// Check `realizable` of spoofguard-verify: Theorem R of docs/math.md section 10, the certificate of
// the observer that runs (the realizable (22), (D12)). The joint error xi = (x~, w~, theta~) of
// (D22) has a structural neutral subspace N (D25) that is a fixed set for every choice of gains;
// the error dynamics pass exactly to the quotient by N (D26), and the check looks for a quadratic
// Lyapunov function of the quotient that decreases at a stated rate for every admissible Delta f:
//   - car_like: the polytope of heading linearizations (D28), whose vertices are the matrices
//     quotient_vertex_matrices returns;
//   - generic with beta = eta = 0 declared: Delta f = 0 by (14), one vertex (the linear part);
//   - generic otherwise: the S-procedure with the Assumption-3 constants (13)-(14) (D27).
// For fixed gains the condition is an LMI in the Lyapunov matrix P (and the multipliers): it is
// searched on its log-det barrier (Newton's method) and the point found is certified with
// certify_negative_definite (the rounding-proof certificate of (27)).
#include <Eigen/Dense>
#include <complex>
#include <string>
#include <vector>

#include "spoofguard/models/model.hpp"
#include "spoofguard/verify/lmi.hpp"
#include "spoofguard/verify/sampling_pattern.hpp"
#include "spoofguard/verify/sdpa_writer.hpp"
#include "spoofguard/verify/verdict.hpp"

namespace spoofguard::verify {

/// The states along which f is translation invariant, f(x + a e_i, u) = f(x, u) for every x, u, a:
/// car_like: x and y (f depends on the heading and the input only, docs/math.md (D16)); generic
/// with beta = eta = 0 declared: every state (Delta f = 0 by (14)); generic otherwise: none (f is
/// unknown). N may only contain state errors along these states, or Delta f would move it.
std::vector<int> translation_invariant_states(const models::Model& model);

/// N = { (x~, 0, theta~) : (A - I) x~ = 0, x~ along translation_invariant_states, C x~ + Phi theta~ = 0 }
/// (D25), in xi coordinates (n + m + q). It does not depend on the gains. Its rank is decided on the
/// equations with each block row scaled to norm 1 (docs/math.md 10.2), so large sensor entries or a
/// small A - I do not make a real direction look neutral.
struct NeutralSubspace {
  Eigen::MatrixXd basis;       ///< orthonormal columns spanning N ((n + m + q) x k)
  Eigen::MatrixXd complement;  ///< orthonormal columns spanning N's orthogonal complement (U of (D26))
  std::string description;     ///< N in words, e.g. "x~ = (a, b, 0), w~ = 0, theta~ = -(a, b): ..."
  /// Non-empty when the data do not decide N: a singular value of the scaled equations of (D25)
  /// between 1e-14 and 1e-6 relative to the largest, or a basis that does not solve them to
  /// rounding level. The check is then inconclusive with this reason.
  std::string trouble;
  double equations_norm = 0;                ///< the largest singular value of the scaled equations R
  double smallest_kept_singular_value = 0;  ///< R's smallest singular value counted as nonzero
  double equations_residual = 0;            ///< ||R N_b||_F as computed
  int dimension() const { return static_cast<int>(basis.cols()); }
};
NeutralSubspace neutral_subspace(const models::Model& model);

/// The heading-linearization polygon of (D28), car_like only: the mean-value form of Delta f is
/// D x~ with D zero except its heading column, whose position rows d lie in the disc
/// |d| <= dt v_max (any heading, any v in (0, v_max]); the returned matrices D_i (n x n) are the
/// vertices of the regular polygon with `vertex_count` corners circumscribing that disc.
/// Throws common::InternalError for a generic model or vertex_count < 3.
std::vector<Eigen::MatrixXd> heading_linearization_vertices(const models::Model& model, int vertex_count);

/// The default number of corners of the polygon (circumscribed radius 1 / cos(pi/8) = 1.082 the disc's).
inline constexpr int kHeadingPolygonVertices = 8;

/// The quotient vertex matrices J_q,i = U^T J(D_i) U of (D26) as a function of the gains as held
/// (correction_gain = M = K^-1 L^T, p x m; attack_gain = Phi_a^T Xi, q x p), with J(D) the joint
/// error matrix (D22) whose state block is A + D. car_like: one matrix per polygon vertex
/// (heading_linearization_vertices(model, vertex_count)); generic: the single matrix of the
/// linear part (D = 0). U = neutral_subspace(model).complement. This is the function a synthesis
/// builds on: the quotient is affine in (M, Gamma_w). Every channel sampled: the steps of a declared
/// sampling pattern are in RealizableProblem (realizable_problem) and periodic_quotient_radius.
std::vector<Eigen::MatrixXd> quotient_vertex_matrices(const models::Model& model,
                                                      const Eigen::MatrixXd& correction_gain,
                                                      const Eigen::MatrixXd& attack_gain,
                                                      int vertex_count = kHeadingPolygonVertices);

/// What quotient_vertex_matrices and periodic_quotient_radius need of the model alone, computed once
/// for many gains (a synthesis evaluates them thousands of times per search): U (neutral_subspace's
/// SVD), the polygon's vertices, and the sampling pattern's periodic schedule with its masked models.
/// The functions below give bit for bit the numbers of the model-only ones.
struct QuotientGeometry {
  Eigen::MatrixXd complement;                    ///< U = neutral_subspace(model).complement
  std::vector<Eigen::MatrixXd> vertices;         ///< the D_i of quotient_vertex_matrices
  std::vector<Eigen::MatrixXd> cycle_linearizations;  ///< D = 0, then the polygon's vertices (car_like)
  /// SamplingPattern::periodic_schedule; empty when the pattern has more than kMaxSamplingModes modes
  std::vector<std::vector<bool>> periodic_schedule;
  std::vector<models::Model> periodic_models;    ///< masked_model of each step of periodic_schedule
  bool pattern_declared = false;                 ///< 1 < sampling_mode_count <= kMaxSamplingModes
};
QuotientGeometry quotient_geometry(const models::Model& model, int vertex_count = kHeadingPolygonVertices);
/// quotient_vertex_matrices with the geometry of `model` computed once.
std::vector<Eigen::MatrixXd> quotient_vertex_matrices(const QuotientGeometry& geometry, const models::Model& model,
                                                      const Eigen::MatrixXd& correction_gain,
                                                      const Eigen::MatrixXd& attack_gain);
/// periodic_quotient_radius with the geometry computed once. Throws common::InternalError when the
/// schedule is empty (more than kMaxSamplingModes modes).
double periodic_quotient_radius(const QuotientGeometry& geometry, const Eigen::MatrixXd& correction_gain,
                                const Eigen::MatrixXd& attack_gain);

/// Which form of Theorem R the check uses for Delta f.
enum class RealizableRoute {
  kPolytope,     ///< car_like: the polygon of heading linearizations (D28)
  kLinear,       ///< generic, beta = eta = 0: Delta f = 0, one vertex
  kSProcedure,   ///< generic: (13)-(14) with multipliers epsilon1, epsilon2 (D27)
};
std::string to_string(RealizableRoute route);  ///< "polytope", "linear", "s_procedure"

/// The semidefinite program of Theorem R for fixed gains, in SDPA form (sdpa_writer.hpp):
/// variables y = (P's upper triangle row by row, for each mode of the sampling pattern in turn,
/// [epsilon1, epsilon2 for kSProcedure], t),
/// minimize -t subject to
///   per vertex i (kPolytope, kLinear):  -(J_q,i^T P_to J_q,i - P_from) - t I >= 0          (D28), (D31)
///   kSProcedure:                         -T(P, epsilon1, epsilon2) - t I >= 0               (D27)
///   P_g >= 0,  I - P_g >= 0 per mode,  and for kSProcedure 0 <= epsilon_j <= kRealizableMultiplierMax.
/// t > 0 at the optimum iff Theorem R holds for these gains at some rate below 1; a P with margin t
/// certifies the rate sqrt(1 - t / lambda_max(P)) (D29).
inline constexpr double kRealizableMultiplierMax = 1e3;
struct RealizableProblem {
  RealizableRoute route = RealizableRoute::kPolytope;
  NeutralSubspace neutral;
  std::vector<Eigen::MatrixXd> vertices;  ///< J_q,i (kSProcedure: the one linear part)
  /// The sampling pattern (docs/math.md 10.9): one Lyapunov matrix P_g per mode, and each entry of
  /// `vertices` is J_q(D, S) of one transition from mode vertex_from[i] to vertex_to[i] at one
  /// linearization; its block is J_q^T P_to J_q - P_from. Every channel at period 1: one mode, every
  /// vertex 0 -> 0 with every channel sampled, the program of (D28) itself.
  int mode_count = 1;
  std::vector<int> vertex_from, vertex_to;
  std::vector<Eigen::MatrixXd> vertex_linearization;  ///< the D of each vertex
  std::vector<std::vector<bool>> vertex_sampled;      ///< the channels its step samples
  std::string sampling_description;                  ///< SamplingPattern::description
  /// Non-empty when the check cannot treat the declared pattern (more than kMaxSamplingModes modes,
  /// or a slow source on the s_procedure route): the check is then inconclusive with this reason.
  std::string sampling_trouble;
  Eigen::MatrixXd input_map;              ///< B = U^T [I_n; 0; 0] (kSProcedure), (d x n)
  LmiConstants constants;                 ///< rho, beta, eta used by kSProcedure
  int attack_count = 0;                   ///< q
  int quotient_dimension() const { return static_cast<int>(neutral.complement.cols()); }
  int lyapunov_variable_count() const;    ///< mode_count d (d + 1) / 2: the P_g's upper triangles, mode by mode
  int variable_count() const;             ///< of y, t included
  SdpaProblem sdp() const;                ///< the program above
  /// T(P, epsilon1, epsilon2) of (D27), (d + n) square (kSProcedure)
  Eigen::MatrixXd s_procedure_matrix(const Eigen::MatrixXd& P, double epsilon1, double epsilon2) const;
};
RealizableProblem realizable_problem(const models::Model& model, const Eigen::MatrixXd& correction_gain,
                                     const Eigen::MatrixXd& attack_gain, const LmiConstants& constants,
                                     int vertex_count = kHeadingPolygonVertices);

/// An eigenvalue of a quotient matrix on or outside the unit circle: the gains cannot make the
/// realizable error converge to N (Theorem R cannot hold; the observer diverges locally along a
/// straight run at v_max, or at v = 0, where that linearization is held).
struct QuotientWitness {
  std::complex<double> eigenvalue;
  int vertex = -1;              ///< which J_q,i (or -1: the genuine linearization at `heading_column`)
  Eigen::VectorXd direction;    ///< the real part of its eigenvector mapped back to xi (n + m + q)
  std::string description;      ///< in words: which errors do not converge
};

struct RealizableCheck {
  Verdict verdict = Verdict::kInconclusive;  ///< pass: certified; fail: a witness; else inconclusive
  RealizableRoute route = RealizableRoute::kPolytope;
  int neutral_dimension = 0;
  std::string neutral_description;
  int quotient_dimension = 0;
  int vertex_count = 0;                      ///< blocks: polygon vertices times steps of the sampling pattern
  int mode_count = 1;                        ///< Lyapunov matrices, one per mode of the sampling pattern (10.9)
  std::string sampling_description;          ///< the pattern in words
  /// the largest spectral radius of the quotient over the genuine linearizations examined (the
  /// circle |d| = dt v_max sampled, and d = 0; generic: the linear part): >= 1 refuses the gains
  double quotient_spectral_radius = 0;
  /// the largest over the polygon's vertices; with a sampling pattern, over the steps 0 -> 0 (every
  /// source sampled) and the periodic pattern's product per step (periodic_quotient_radius)
  double vertex_spectral_radius = 0;
  std::vector<QuotientWitness> witnesses;
  /// the certificate: the matrix certified negative definite is each vertex's J^T P J - P + s I
  /// (or T + s I), s = margin; rate = sqrt(1 - margin / lambda_max(P)) rounded up
  double margin = 0;
  /// the best certified rate: (D29) at the margin's P, or (polytope and linear routes) the rate a
  /// Lyapunov matrix certifies by J_q,i^T P J_q,i - lambda^2 P < 0 at every vertex: the margin's P at
  /// its own generalized eigenvalue, then the P of a bisection on lambda (docs/verify.md "Rate")
  double rate = 1;
  /// true when every step of that bisection decided and its ends met: then `rate` is within 1e-3 of
  /// every lambda at which the SDP has a margin above 1e-9 (false on the s_procedure route)
  bool rate_accuracy_reached = false;
  int rate_bisection_steps = 0;              ///< feasibility solves of the bisection
  std::vector<std::string> rate_undecided;   ///< its steps that decided nothing, in words
  double rate_lambda = 1;                    ///< the lambda whose certificate gave `rate` (1: (D29) at the margin's P)
  Eigen::MatrixXd rate_lyapunov;             ///< its P (empty when rate_lambda = 1: then `lyapunov`); P_0 of a pattern
  std::vector<Eigen::MatrixXd> rate_mode_lyapunov;  ///< its P_g, one per mode
  /// lambda_min (as computed) and an upper bound on lambda_max of the P behind `rate`: the transient
  /// factor of Theorem R is sqrt(cond P), which may be large for a rate near the spectral radius
  double rate_lyapunov_lambda_min = 0, rate_lyapunov_lambda_max = 0;
  double rate_certificate_tau = 0;           ///< the largest tau of the certificates behind `rate`
  double lyapunov_lambda_max = 0;            ///< an upper bound on lambda_max(P), P the margin's
  double lyapunov_lambda_min = 0;            ///< lambda_min(P) as computed
  Eigen::MatrixXd lyapunov;                  ///< P (quotient coordinates), the margin's; P_0 of a pattern
  std::vector<Eigen::MatrixXd> mode_lyapunov;  ///< the margin's P_g, one per mode (one: `lyapunov`)
  NegativeDefiniteCertificate lyapunov_certificate;  ///< of -P: P > 0 certified
  double epsilon1 = 0, epsilon2 = 0;         ///< kSProcedure
  std::vector<NegativeDefiniteCertificate> certificates;  ///< one per certified block
  std::string solver_status;                 ///< how the barrier solver's solve of the margin ended, in its words
  int solver_iterations = 0;
  std::string reason;                        ///< the verdict in one sentence
};

/// Runs check `realizable` on the gains as held. `constants` supplies rho, beta, eta (the values
/// check 2 used: declared, or the tight ones for "auto"); only kSProcedure reads them.
RealizableCheck check_realizable(const models::Model& model, const Eigen::MatrixXd& correction_gain,
                                 const Eigen::MatrixXd& attack_gain, const LmiConstants& constants,
                                 int vertex_count = kHeadingPolygonVertices);

}  // namespace spoofguard::verify
