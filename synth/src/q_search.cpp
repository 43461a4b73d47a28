// The Q search (docs/synth.md, "Q"): NLopt LN_COBYLA on log diag(Q).
#include "spoofguard/synth/q_search.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <nlopt.hpp>
#include <vector>

#include "spoofguard/common/error.hpp"

namespace spoofguard::synth {
namespace {

double sigma_max(const Eigen::MatrixXd& X) {
  if (X.size() == 0) return 0.0;
  return Eigen::JacobiSVD<Eigen::MatrixXd>(X).singularValues()(0);
}

Eigen::MatrixXd diagonal_q(const double* log_q, Eigen::Index p) {
  Eigen::VectorXd d(p);
  for (Eigen::Index i = 0; i < p; ++i) d(i) = std::exp(log_q[i]);
  return d.asDiagonal();
}

struct QSearchState {
  const models::AugmentedSystem& system;
  double target;
  int evaluations = 0;
};

// Objective: log of the alpha factor (scale-free); constraint: contraction - target <= 0.
double objective(unsigned n, const double* x, double*, void* data) {
  auto* s = static_cast<QSearchState*>(data);
  ++s->evaluations;
  return std::log(alpha_factor(s->system, diagonal_q(x, n)));
}
double contraction_excess(unsigned n, const double* x, double*, void* data) {
  auto* s = static_cast<QSearchState*>(data);
  return attack_contraction(s->system, diagonal_q(x, n)) - s->target;
}
double contraction_only(unsigned n, const double* x, double*, void* data) {
  auto* s = static_cast<QSearchState*>(data);
  ++s->evaluations;
  return attack_contraction(s->system, diagonal_q(x, n));
}

void optimize(nlopt::opt& opt, std::vector<double>& x) {
  double value = 0;
  try {
    opt.optimize(x, value);
  } catch (const nlopt::roundoff_limited&) {
    // x holds the best point found: usable.
  } catch (const std::runtime_error&) {
    // NLopt's generic failure: x is still a point of the box; the caller checks it.
  }
}

}  // namespace

double attack_contraction(const models::AugmentedSystem& system, const Eigen::MatrixXd& Q) {
  const Eigen::MatrixXd& Phi_a = system.Phi_a;
  const Eigen::MatrixXd S = Phi_a * Phi_a.transpose() + 0.5 * (Q + Q.transpose());
  const Eigen::LLT<Eigen::MatrixXd> llt(S);
  if (llt.info() != Eigen::Success) {
    throw common::NumericalError("attack contraction: Phi_a Phi_a^T + Q is not positive definite");
  }
  const Eigen::Index q = Phi_a.cols();
  // I - Phi_a^T Xi Phi_a is symmetric: its spectral radius is its largest |eigenvalue|.
  const Eigen::MatrixXd T = Eigen::MatrixXd::Identity(q, q) - 2.0 * Phi_a.transpose() * llt.solve(Phi_a);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (T + T.transpose()), Eigen::EigenvaluesOnly);
  return eig.eigenvalues().cwiseAbs().maxCoeff();
}

double alpha_factor(const models::AugmentedSystem& system, const Eigen::MatrixXd& Q) {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (Q + Q.transpose()), Eigen::EigenvaluesOnly);
  const double q_min = eig.eigenvalues().minCoeff(), q_max = eig.eigenvalues().maxCoeff();
  if (!(q_min > 0)) return std::numeric_limits<double>::infinity();
  const double s = sigma_max(system.Phi_a);
  return std::pow(s * s + q_max, 2) / (4.0 * q_min);
}

QSearch search_q(const models::AugmentedSystem& system, double target) {
  if (!(target >= 0.0 && target < 1.0)) {
    throw common::InternalError("synth/q_search: search_q needs an attack contraction target in [0, 1) (the model file's is checked when read)");
  }
  const Eigen::Index p = system.Aa.rows();
  QSearch result;
  result.target = target;
  const double s = sigma_max(system.Phi_a);
  // With Phi_a = 0 no Q helps (rho_theta = 1); sigma^2 I is then replaced by I.
  const double q0 = s > 0 ? s * s : 1.0;
  auto finish = [&](const Eigen::MatrixXd& Q) {
    result.Q = Q;
    result.contraction = attack_contraction(system, Q);
    result.alpha_factor = alpha_factor(system, Q);
    result.target_met = result.contraction <= target;
  };
  finish(q0 * Eigen::MatrixXd::Identity(p, p));
  if (result.target_met) {
    result.unconstrained_optimum = true;
    result.method = "sigma_max^2 I (unconstrained optimum of the alpha factor)";
    return result;
  }

  QSearchState search{system, target};
  const auto n = static_cast<unsigned>(p);
  const std::vector<double> lower(n, std::log(q0) - 30.0), upper(n, std::log(q0) + 30.0);
  std::vector<double> x(n, std::log(q0));
  auto constrained = [&](std::vector<double>& start) {
    nlopt::opt opt(nlopt::LN_COBYLA, n);
    opt.set_lower_bounds(lower);
    opt.set_upper_bounds(upper);
    opt.set_min_objective(objective, &search);
    opt.add_inequality_constraint(contraction_excess, &search, 1e-12);
    opt.set_xtol_rel(1e-10);
    opt.set_maxeval(20000);
    opt.set_initial_step(1.0);
    optimize(opt, start);
  };
  constrained(x);
  if (attack_contraction(system, diagonal_q(x.data(), p)) > target) {
    // Find a point that meets the target first (minimize rho_theta alone), then start from it.
    std::vector<double> y(n, std::log(q0));
    nlopt::opt opt(nlopt::LN_COBYLA, n);
    opt.set_lower_bounds(lower);
    opt.set_upper_bounds(upper);
    opt.set_min_objective(contraction_only, &search);
    opt.set_stopval(0.5 * target);
    opt.set_xtol_rel(1e-10);
    opt.set_maxeval(20000);
    opt.set_initial_step(1.0);
    optimize(opt, y);
    if (attack_contraction(system, diagonal_q(y.data(), p)) <= target) {
      x = y;
      constrained(x);
      if (attack_contraction(system, diagonal_q(x.data(), p)) > target) x = y;
    } else {
      x = y;  // the best contraction found; the target is not met
    }
  }
  result.evaluations = search.evaluations;
  result.method = "NLopt LN_COBYLA on log diag(Q)";
  finish(diagonal_q(x.data(), p));
  return result;
}

}  // namespace spoofguard::synth
