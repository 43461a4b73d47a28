#pragma once
// Check 7 of spoofguard-verify: attack identifiability of the REALIZABLE observer the runtime runs
// (docs/identifiability.md; docs/math.md 9, "Certified is not the same as useful"). Theorem 2 certifies the
// printed (22); the realizable (22) couples the state and attack errors, and when every position
// channel is attacked a position offset and an attack of the same size are indistinguishable. This
// check says where an attack can hide (neutral directions of the joint error matrix J) and how much
// of a step attack ends in the state estimate x^ instead of the attack estimate theta^ (the leak).
#include <Eigen/Dense>
#include <complex>
#include <optional>
#include <string>
#include <vector>

#include "spoofguard/models/model.hpp"
#include "spoofguard/verify/verdict.hpp"

namespace spoofguard::verify {

/// The operating point J is linearized at and the step attacks are simulated on: a straight drive
/// at heading 0, speed v_max / 2, no steering (car_like). Delta f depends on the state error only
/// through the heading error (docs/math.md (D16)-(D17)), so its Jacobian at zero heading error has
/// nonzero entries only in the heading column: dt v (-sin phi, cos phi, 0).
struct IdentifiabilityOperatingPoint {
  Eigen::VectorXd x;   ///< state of the reference drive at the start (n)
  Eigen::Vector2d u;   ///< (v, delta)
};
IdentifiabilityOperatingPoint identifiability_operating_point(const models::Model& model);

/// J of the joint realizable error xi = (x~, w~, theta~) (docs/math.md (D22)), (n + m + q) square:
///   x~'     = (A + Df) x~ - M_x w~
///   w~'     = A_ft C x~ + (I - A_ft - M_w) w~ + A_ft Phi theta~
///   theta~' = theta~ - Gamma_w A_ft (C x~ + Phi theta~)
/// with M = correction_gain (p x m), Gamma_w = the last m columns of attack_gain (q x p) and
/// Df = the Jacobian of f at `point` (zero for a generic model: f unknown, the linear part only).
Eigen::MatrixXd joint_error_matrix(const models::Model& model, const Eigen::MatrixXd& correction_gain,
                                   const Eigen::MatrixXd& attack_gain, const Eigen::MatrixXd& f_jacobian);
/// Df at the operating point by central differences of models::nonlinearity (step 1e-6: exact to
/// ~1e-10 for the car-like f, whose second derivatives are at most dt v_max); zero for generic.
Eigen::MatrixXd nonlinearity_jacobian(const models::Model& model, const IdentifiabilityOperatingPoint& point);

/// An eigenvalue of J on or outside the unit circle, with its direction split into state, filter
/// and attack parts, and what it means in words.
struct NeutralDirection {
  std::complex<double> eigenvalue;
  Eigen::VectorXd state_part;   ///< x~ (n); for eigenvalue 1 scaled so that the attack part is -e_j
  Eigen::VectorXd filter_part;  ///< w~ (m)
  Eigen::VectorXd attack_part;  ///< theta~ (q)
  std::string description;      ///< e.g. "a 1 m attack on theta2 can end as a 1 m error in y^"
};

/// The leak from the spectral projector: P1 = the projector onto the generalized eigenspace of the
/// eigenvalue cluster at 1 along J's other invariant subspace. A step of 1 on channel j leaves the
/// joint error at xi0 = (0, 0, e_j); if every other eigenvalue is inside the unit circle and the
/// eigenvalue-1 part of xi0 is a fixed point, xi_k -> P1 xi0, and leak_j = |x-part of P1 xi0|.
/// Infinite when the error does not settle (another eigenvalue on or outside the circle, or a
/// Jordan block at 1 that xi0 excites: the attack then drives a drift of x^).
struct ProjectorLeak {
  std::vector<double> leak;           ///< per attack channel
  std::vector<Eigen::VectorXd> final_state_error;  ///< x-part of P1 xi0 per channel
  /// Algebraic, of the eigenvalue-1 cluster: the k eigenvalues nearest 1 for the largest k whose
  /// farthest is within 10 (eps ||J||_F)^(1/k) of 1 (a Jordan block of size k splits that far under
  /// rounding) and whose mean is within sqrt(eps ||J||_F) of 1 (a split block keeps its mean; a
  /// genuinely stable mode, e.g. 0.99995 beside an exact 1, moves it).
  int eigenvalue_one_multiplicity = 0;
  double eigenvalue_one_radius = 0;   ///< the cluster's farthest |lambda - 1| (0 when empty)
  bool settles = true;                ///< every other eigenvalue strictly inside the unit circle
};
ProjectorLeak projector_leak(const Eigen::MatrixXd& J, int n, int m, int q);

/// The budget of the simulated step runs, from the slowest stable mode of J (docs/verify.md, check 7,
/// (V9)): rho_s = the largest |lambda| of J outside the eigenvalue-1 cluster. A mode of modulus
/// rho_s has shrunk below kSettleResidual after ln(kSettleResidual) / ln(rho_s) steps; the budget is
/// twice that (a non-normal transient of J may first amplify by up to 1 / kSettleResidual), and at
/// least 10 (n + m + q) steps (a Jordan block at a small eigenvalue). `cap` bounds what is run.
struct LeakStepBudget {
  double slowest_modulus = 0;  ///< rho_s (0 when J has no eigenvalue outside the cluster)
  long long needed = 0;        ///< the steps (V9) asks for; -1 when rho_s >= 1 (the step never settles)
  int cap = 0;
  bool within_cap() const { return needed >= 0 && needed <= cap; }
  int steps() const { return within_cap() ? static_cast<int>(needed) : cap; }
};
inline constexpr double kSettleResidual = 1e-9;
/// The default cap of the step runs: rho_s up to 1 - 4.1e-5 (2 ln(1e9) / (1 - rho_s) <= 1e6).
inline constexpr int kMaxLeakSimulationSteps = 1000000;
LeakStepBudget leak_step_budget(const Eigen::MatrixXd& J, const ProjectorLeak& projector, int cap);

/// The leak measured by simulating the full nonlinear realizable observer (runtime::Observer, the
/// code the firmware runs) on a step attack of `amplitude` on each channel, from exact initial
/// estimates, on the straight drive of `point`; the leak is |x - x^| / amplitude after `max_steps`
/// steps, or earlier when the joint error has settled: its change per step is below
/// kSettleResidual amplitude (1 - slowest_modulus), so that the geometric tail of a mode of modulus
/// slowest_modulus is below kSettleResidual amplitude (pass J's rho_s; 0 asks for a change below
/// kSettleResidual amplitude). The leak is a
/// small-attack (linear) quantity: with a large step the heading transient's second-order terms
/// move the landing point on the neutral plane. Car-like models only (f known).
struct SimulatedLeak {
  std::vector<double> leak;
  std::vector<int> steps;       ///< steps run per channel
  std::vector<bool> settled;    ///< the change per step fell below the tolerance before max_steps
};
SimulatedLeak simulated_leak(const models::Model& model, const Eigen::MatrixXd& correction_gain,
                             const Eigen::MatrixXd& attack_gain, const IdentifiabilityOperatingPoint& point,
                             double amplitude, int max_steps = 20000, double slowest_modulus = 0);

/// The step of the simulated leak that is compared with the projector (small: second-order terms of
/// f, relative size ~ amplitude, stay below the tolerance), and the tolerance: |leak - simulated|
/// <= (kLeakAgreementTolerance + the rounding term of leak_rounding_tolerance) max(1, leak).
inline constexpr double kLeakStepAmplitude = 1e-4;
inline constexpr double kLeakAgreementTolerance = 1e-3;
/// The rounding of a simulated leak after `steps` steps of the drive of `point` (docs/verify.md,
/// (V10)): x and x^ grow to X = |x_0| + steps dt v, each step rounds them by up to eps X, and the
/// neutral direction keeps what rounding puts into it (a random walk): 16 eps sqrt(steps) X /
/// amplitude, relative to the step.
double leak_rounding_tolerance(const models::Model& model, const IdentifiabilityOperatingPoint& point, int steps,
                               double amplitude);
/// The largest rounding term (V10) admits: the rounding term is an estimate (a random-walk model
/// of the rounding), so it may widen the tolerance by at most this much; a run whose estimate
/// exceeds it cannot confirm the projector's leak, and the check is inconclusive.
inline constexpr double kMaxLeakRoundingTolerance = kLeakAgreementTolerance;

struct IdentifiabilityCheck {
  Verdict verdict = Verdict::kFail;   ///< fail: some leak exceeds leak_bound (or is infinite)
  std::string linearization;          ///< what J is linearized at, in words
  IdentifiabilityOperatingPoint point;
  double rho_joint = 0;               ///< spectral radius of J
  std::vector<std::complex<double>> eigenvalues;  ///< all of J's, by decreasing modulus
  std::vector<NeutralDirection> neutral_directions;
  ProjectorLeak projector;
  std::optional<SimulatedLeak> simulated;  ///< step kLeakStepAmplitude; absent for a generic model
  /// the same with a 1 (m) step: what a large attack really leaves (informative, not compared)
  std::optional<SimulatedLeak> simulated_unit_step;
  std::string simulated_skipped;           ///< why, when absent
  LeakStepBudget budget;              ///< of the simulated step runs (V9)
  /// |leak - leak_simulated| / max(1, leak) expected below this: kLeakAgreementTolerance plus the
  /// rounding of the longest run (V10)
  double agreement_tolerance = 0;
  double rounding_tolerance = 0;      ///< the rounding estimate of (V10) alone, uncapped
  double max_disagreement = 0;        ///< max over channels of |leak - leak_simulated| / max(1, leak)
  double leak_bound = 0;              ///< from the model file ([verify] leak_bound)
  std::vector<std::string> attack_names;  ///< "theta1".."thetaq"
  std::string reason;                 ///< the verdict in one sentence
};

/// Runs check 7 with the gains as held by the runtime (gains_as_held); each simulated step run
/// (car_like models) gets the budget (V9) of J's slowest stable mode, at most `max_simulation_steps`
/// steps. Inconclusive only when the evidence disagrees: the simulated and the projector's leak
/// differ beyond agreement_tolerance, or the budget needed exceeds the cap and a run has not settled.
IdentifiabilityCheck check_identifiability(const models::Model& model, const Eigen::MatrixXd& correction_gain,
                                           const Eigen::MatrixXd& attack_gain,
                                           int max_simulation_steps = kMaxLeakSimulationSteps);

/// The last two steps of check_identifiability, for evidence gathered elsewhere: max_disagreement
/// and agreement_tolerance from check.projector and check.simulated, then the verdict and reason
/// from them, check.budget and the leak bound.
void compare_simulated_leak(const models::Model& model, IdentifiabilityCheck& check);

/// Whether the simulated step run on `channel` ran the whole budget (V9) without settling first: its
/// slowest mode is then below kSettleResidual (times a transient of up to 1 / kSettleResidual) and
/// its last error is the leak, although `settled` reads false.
bool ran_budget(const IdentifiabilityCheck& check, std::size_t channel);
void decide_identifiability(IdentifiabilityCheck& check);

}  // namespace spoofguard::verify
