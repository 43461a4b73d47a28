#pragma once
// The leak objective of spoofguard-synth (docs/synth.md, "Objectives"; docs/identifiability.md):
//     minimize  max_j leak_j(K, L)   subject to  -lambda_max(M(x)) >= min_margin,
//                                                k_min I <= K(x) <= k_max I,
// over the same variables x = (K, L, free epsilons) as the margin problem, with Q fixed (the one
// synth chose). leak_j is verify's projector leak of a unit step on attack channel j into the
// state estimate of the realizable observer. Gains that satisfy (27) must correct x^ from the
// measurement and so leak; this finds the gains that leak least for a given certified margin.
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "spoofguard/models/model.hpp"
#include "spoofguard/synth/margin_problem.hpp"

namespace spoofguard::synth {

/// Per-channel leak of the gains as held (correction_gain = M = K^-1 L^T, attack_gain = Phi_a^T Xi): verify's
/// projector leak of check 7 on J linearized with `f_jacobian` (verify::nonlinearity_jacobian at
/// verify::identifiability_operating_point, as check 7 does); +inf on a channel whose error does not
/// settle. Both certificates' leak objectives measure this, so their leaks are comparable.
std::vector<double> leak_of_gains(const models::Model& model, const Eigen::MatrixXd& correction_gain,
                                  const Eigen::MatrixXd& attack_gain, const Eigen::MatrixXd& f_jacobian);
/// The largest entry of a leak vector (+inf when any is not finite).
double largest_leak(const std::vector<double>& leak);

/// Per-channel leak of the gains at x with this Q (verify::projector_leak on J linearized as check 7
/// does); +inf on a channel whose error does not settle or when the observer matrices cannot be formed.
std::vector<double> leak_at(const models::Model& model, const MarginProblem& problem, const Eigen::VectorXd& x,
                            const Eigen::MatrixXd& Q);
/// The largest entry of leak_at.
double max_leak_at(const models::Model& model, const MarginProblem& problem, const Eigen::VectorXd& x,
                   const Eigen::MatrixXd& Q);

struct LeakSolution {
  Eigen::VectorXd x;        ///< the best feasible point seen (the start when nothing better was found)
  double max_leak = 0;      ///< at x
  double margin = 0;        ///< -lambda_max(M(x)) (free nu at 0), >= min_margin
  int evaluations = 0;
  std::string status;       ///< NLopt's result, in words
};

/// Minimizes the largest leak from `start`, which must be feasible (margin >= min_margin and K in its
/// box; common::InternalError otherwise: synth passes the margin-optimal point), with NLopt's COBYLA (derivative-free: the leak is not smooth
/// where channels cross) and a budget of `max_evaluations`. The best feasible point is kept, so the
/// result never leaks more than the start.
LeakSolution minimize_leak(const models::Model& model, const MarginProblem& problem, const Eigen::VectorXd& start,
                           const Eigen::MatrixXd& Q, double min_margin, int max_evaluations = 6000);

}  // namespace spoofguard::synth
