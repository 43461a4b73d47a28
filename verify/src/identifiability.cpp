#include "spoofguard/verify/identifiability.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "spoofguard/models/runtime_gains.hpp"
#include "spoofguard/runtime/observer.hpp"
#include "spoofguard/common/error.hpp"
#include "decay_steps.hpp"
#include "spoofguard/verify/detectability.hpp"
#include "spoofguard/common/number_text.hpp"

namespace spoofguard::verify {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// The eigenvalue-1 cluster of J (ProjectorLeak::eigenvalue_one_multiplicity): rounding of the
// eigensolver is a backward error delta = eps ||J||_F; a Jordan block of size k at 1 splits into k
// eigenvalues about delta^(1/k) from 1 whose mean stays within O(delta) of 1 (the mean of a cluster
// is as well conditioned as a simple eigenvalue). So the cluster is the k nearest eigenvalues for the
// largest k with the k-th within 10 delta^(1/k) and the mean within sqrt(delta) of 1.
struct UnitCluster {
  int size = 0;
  double radius = 0;
};
UnitCluster unit_cluster(const Eigen::VectorXcd& lambda, double j_norm) {
  const double delta = std::numeric_limits<double>::epsilon() * std::max(j_norm, 1.0);
  std::vector<std::complex<double>> nearest(lambda.data(), lambda.data() + lambda.size());
  std::sort(nearest.begin(), nearest.end(), [](const std::complex<double>& a, const std::complex<double>& b) {
    return std::abs(a - 1.0) < std::abs(b - 1.0);
  });
  UnitCluster cluster;
  std::complex<double> sum = 0;
  for (std::size_t k = 1; k <= nearest.size(); ++k) {
    const double d = std::abs(nearest[k - 1] - 1.0);
    sum += nearest[k - 1] - 1.0;
    if (d <= 10 * std::pow(delta, 1.0 / static_cast<double>(k)) &&
        std::abs(sum) / static_cast<double>(k) <= std::sqrt(delta)) {
      cluster.size = static_cast<int>(k);
      cluster.radius = d;
    }
  }
  return cluster;
}
// |lambda| >= 1 - this counts as on or outside the unit circle (as check 4).
using detail::kUnitCircleTolerance;
// How long the step runs show a step that the projector finds never settles (rho_s >= 1): the
// verdict is the projector's; the runs are illustration, and would otherwise run the whole cap. A
// fixed count, not one from the vehicle: no count makes such a run settle (docs/verify.md, (V9)).
constexpr int kUnsettledRunSteps = 20000;

std::string number_text(double x) { return common::text::number(x, 3); }

bool is_position(const models::Model& model, int state) {
  return model.kind == models::ModelKind::kCarLike && state < 2;
}

// "a 1 m attack on theta2 can end as a 1 m error in y^" for the direction with theta~ = -e_j.
std::string describe_neutral(const models::Model& model, const std::vector<std::string>& names, int channel,
                             const VectorXd& state_part) {
  const std::string attack_unit = model.kind == models::ModelKind::kCarLike ? " m" : "";
  std::string ends;
  for (Eigen::Index i = 0; i < state_part.size(); ++i) {
    if (std::abs(state_part(i)) <= 1e-9) continue;
    const std::string unit = is_position(model, static_cast<int>(i)) ? " m" : (model.kind == models::ModelKind::kCarLike ? " rad" : "");
    ends += std::string(ends.empty() ? "" : " and ") + "a " + number_text(std::abs(state_part(i))) + unit +
            " error in " + names[static_cast<std::size_t>(i)] + "^";
  }
  if (ends.empty()) ends = "no state error (the attack part alone is invisible)";
  return "a 1" + attack_unit + " attack on theta" + std::to_string(channel + 1) + " can end as " + ends +
         ": the measurement cannot tell the two apart (eigenvalue 1 for these gains)";
}

std::vector<NeutralDirection> eigenvalue_one_directions(const models::Model& model, const MatrixXd& J,
                                                        int multiplicity) {
  const int n = model.n(), m = model.m(), q = model.q();
  const Eigen::Index size = J.rows();
  const MatrixXd shifted = J - MatrixXd::Identity(size, size);
  const Eigen::JacobiSVD<MatrixXd> svd(shifted, Eigen::ComputeFullV);
  const VectorXd sigma = svd.singularValues();
  const double tol = 1e-8 * std::max(1.0, sigma(0));
  Eigen::Index geometric = 0;
  for (Eigen::Index i = 0; i < sigma.size(); ++i) geometric += sigma(i) <= tol ? 1 : 0;
  geometric = std::min<Eigen::Index>(geometric, multiplicity);
  std::vector<NeutralDirection> out;
  if (geometric == 0) return out;
  MatrixXd R = svd.matrixV().rightCols(geometric);
  const std::vector<std::string> names = augmented_state_names(model);
  // With as many directions as attack channels and an invertible attack part, the basis
  // -R (R_theta)^-1 has theta~ = -e_j in column j: "the step on channel j ends here".
  const MatrixXd R_theta = R.bottomRows(q);
  const bool per_channel = geometric == q && Eigen::FullPivLU<MatrixXd>(R_theta).isInvertible();
  if (per_channel) R = -R * R_theta.inverse();
  for (Eigen::Index c = 0; c < R.cols(); ++c) {
    NeutralDirection d;
    d.eigenvalue = 1.0;
    VectorXd v = R.col(c);
    if (!per_channel) {
      Eigen::Index at = 0;
      v.cwiseAbs().maxCoeff(&at);
      v /= v(at);
    }
    d.state_part = v.head(n);
    d.filter_part = v.segment(n, m);
    d.attack_part = v.tail(q);
    if (per_channel) {
      d.description = describe_neutral(model, names, static_cast<int>(c), d.state_part);
    } else {
      std::string parts;
      const auto list = [&parts](const VectorXd& v, const std::vector<std::string>& labels, const std::string& hat) {
        for (Eigen::Index i = 0; i < v.size(); ++i) {
          if (std::abs(v(i)) > 1e-9) {
            parts += (parts.empty() ? "" : ", ") + labels[static_cast<std::size_t>(i)] + hat + "~ = " + number_text(v(i));
          }
        }
      };
      std::vector<std::string> attack_labels;
      for (int j = 1; j <= q; ++j) attack_labels.push_back("theta" + std::to_string(j));
      list(d.state_part, names, "");
      list(d.attack_part, attack_labels, "");
      d.description = "the errors " + parts + " are invisible in the measurement and never decay (eigenvalue 1): an "
                      "attack along this direction ends in the state estimate";
    }
    out.push_back(std::move(d));
  }
  return out;
}

template <int M, int Q>
VectorXd run_step_attack(const models::Model& model, const models::ObserverMatrices& matrices,
                         const IdentifiabilityOperatingPoint& point, int channel, double amplitude, int max_steps,
                         double settle_change, int& steps_run, bool& settled) {
  constexpr int N = 3;
  const auto gains = models::make_runtime_gains<double, N, M, Q>(model, matrices);
  runtime::Observer<double, N, M, Q> observer(gains);
  using Obs = runtime::Observer<double, N, M, Q>;
  VectorXd x = point.x;
  typename Obs::StateVector x_hat{};
  typename Obs::OutputVector w{}, w_hat{};
  typename Obs::AttackVector theta_hat{};
  const VectorXd cx = model.C * x;
  for (int i = 0; i < N; ++i) x_hat[static_cast<std::size_t>(i)] = x(i);
  for (int i = 0; i < M; ++i) w[static_cast<std::size_t>(i)] = w_hat[static_cast<std::size_t>(i)] = cx(i);
  if (observer.set_state(x_hat, w, w_hat, theta_hat) != runtime::StepStatus::kOk) {
    throw common::NumericalError("simulated_leak: the runtime refused the gains (non-finite)");
  }
  VectorXd theta = VectorXd::Zero(Q);
  theta(channel) = amplitude;  // the step, from step 0 on
  const typename Obs::Input u{point.u(0), point.u(1)};
  VectorXd previous_error = VectorXd::Zero(N + M + Q);
  settled = false;
  steps_run = 0;
  for (int k = 0; k < max_steps; ++k) {
    const VectorXd y = model.C * x + model.Phi * theta;
    typename Obs::OutputVector y_runtime{};
    for (int i = 0; i < M; ++i) y_runtime[static_cast<std::size_t>(i)] = y(i);
    const runtime::StepStatus status = observer.step(y_runtime, u);
    if (status != runtime::StepStatus::kOk) {  // overflow: the error diverged
      return VectorXd::Constant(N + M + Q, std::numeric_limits<double>::infinity());
    }
    x = model.A * x + models::nonlinearity(model, x, point.u);
    ++steps_run;
    // Joint error (x~, w~, theta~); w is the observer's own filter state (data, (9)).
    VectorXd error(N + M + Q);
    for (int i = 0; i < N; ++i) error(i) = x(i) - observer.state_estimate()[static_cast<std::size_t>(i)];
    for (int i = 0; i < M; ++i) {
      error(N + i) = observer.filter_state()[static_cast<std::size_t>(i)] -
                     observer.filter_estimate()[static_cast<std::size_t>(i)];
    }
    for (int i = 0; i < Q; ++i) error(N + M + i) = theta(i) - observer.attack_estimate()[static_cast<std::size_t>(i)];
    if (!error.allFinite() || error.norm() > 1e6 * amplitude) return error / amplitude;
    if (k > 0 && (error - previous_error).norm() < settle_change) {
      settled = true;
      return error / amplitude;
    }
    previous_error = error;
  }
  return previous_error / amplitude;
}

template <int M>
VectorXd step_attack_for_q(const models::Model& model, const models::ObserverMatrices& matrices,
                           const IdentifiabilityOperatingPoint& point, int channel, double amplitude,
                           int max_steps, double settle_change, int& steps, bool& settled) {
  switch (model.q()) {
    case 1: return run_step_attack<M, 1>(model, matrices, point, channel, amplitude, max_steps, settle_change, steps, settled);
    case 2: return run_step_attack<M, 2>(model, matrices, point, channel, amplitude, max_steps, settle_change, steps, settled);
    case 3: return run_step_attack<M, 3>(model, matrices, point, channel, amplitude, max_steps, settle_change, steps, settled);
    default: throw common::InternalError("verify/identifiability: simulated_leak: the runtime is instantiated for q = 1..3 attack channels");
  }
}

}  // namespace

IdentifiabilityOperatingPoint identifiability_operating_point(const models::Model& model) {
  IdentifiabilityOperatingPoint point;
  point.x = VectorXd::Zero(model.n());
  point.u = Eigen::Vector2d(model.has_vehicle ? 0.5 * model.vehicle.v_max : 0.0, 0.0);
  return point;
}

Eigen::MatrixXd nonlinearity_jacobian(const models::Model& model, const IdentifiabilityOperatingPoint& point) {
  const int n = model.n();
  MatrixXd D = MatrixXd::Zero(n, n);
  if (model.kind != models::ModelKind::kCarLike) return D;
  constexpr double h = 1e-6;
  for (int j = 0; j < n; ++j) {
    VectorXd plus = point.x, minus = point.x;
    plus(j) += h;
    minus(j) -= h;
    D.col(j) = (models::nonlinearity(model, plus, point.u) - models::nonlinearity(model, minus, point.u)) / (2 * h);
  }
  return D;
}

Eigen::MatrixXd joint_error_matrix(const models::Model& model, const Eigen::MatrixXd& correction_gain,
                                   const Eigen::MatrixXd& attack_gain, const Eigen::MatrixXd& f_jacobian) {
  const int n = model.n(), m = model.m(), q = model.q();
  if (correction_gain.rows() != n + m || correction_gain.cols() != m || attack_gain.rows() != q ||
      attack_gain.cols() != n + m || f_jacobian.rows() != n || f_jacobian.cols() != n) {
    throw common::InternalError("verify/identifiability: joint_error_matrix: expected M p x m, Phi_a^T Xi q x p, Df n x n");
  }
  const models::AugmentedSystem sys = models::augment(model);
  const MatrixXd M_x = correction_gain.topRows(n), M_w = correction_gain.bottomRows(m);
  const MatrixXd gamma_w = attack_gain.rightCols(m);
  const MatrixXd I_m = MatrixXd::Identity(m, m);
  MatrixXd J = MatrixXd::Zero(n + m + q, n + m + q);
  J.block(0, 0, n, n) = model.A + f_jacobian;
  J.block(0, n, n, m) = -M_x;
  J.block(n, 0, m, n) = sys.A_ft * model.C;
  J.block(n, n, m, m) = I_m - sys.A_ft - M_w;
  J.block(n, n + m, m, q) = sys.A_ft * model.Phi;
  J.block(n + m, 0, q, n) = -gamma_w * sys.A_ft * model.C;
  J.block(n + m, n + m, q, q) = MatrixXd::Identity(q, q) - gamma_w * sys.A_ft * model.Phi;
  return J;
}

ProjectorLeak projector_leak(const Eigen::MatrixXd& J, int n, int m, int q) {
  const Eigen::Index size = J.rows();
  if (J.cols() != size || size != n + m + q) throw common::InternalError("verify/identifiability: projector_leak: J must be (n+m+q) square");
  ProjectorLeak out;
  const Eigen::VectorXcd lambda = Eigen::EigenSolver<MatrixXd>(J, false).eigenvalues();
  const UnitCluster cluster = unit_cluster(lambda, J.norm());
  out.eigenvalue_one_multiplicity = cluster.size;
  out.eigenvalue_one_radius = cluster.radius;
  for (Eigen::Index i = 0; i < lambda.size(); ++i) {
    const bool in_cluster = cluster.size > 0 && std::abs(lambda(i) - 1.0) <= cluster.radius;
    if (!in_cluster && std::abs(lambda(i)) >= 1.0 - kUnitCircleTolerance) out.settles = false;
  }
  const int a = out.eigenvalue_one_multiplicity;
  MatrixXd projector = MatrixXd::Zero(size, size);
  if (a > 0) {
    // Generalized eigenspace E1 = null((J - I)^a) and J's other invariant subspace range((J - I)^a):
    // complementary, so xi = E1 alpha + R beta uniquely and P1 xi = E1 alpha (the Riesz projector).
    MatrixXd B = MatrixXd::Identity(size, size);
    const MatrixXd shifted = J - MatrixXd::Identity(size, size);
    for (int k = 0; k < a; ++k) B = B * shifted;
    const Eigen::JacobiSVD<MatrixXd> svd(B, Eigen::ComputeFullU | Eigen::ComputeFullV);
    MatrixXd basis(size, size);
    basis << svd.matrixV().rightCols(a), svd.matrixU().leftCols(size - a);
    const MatrixXd coordinates = basis.fullPivLu().inverse();
    projector = svd.matrixV().rightCols(a) * coordinates.topRows(a);
  }
  const MatrixXd shifted = J - MatrixXd::Identity(size, size);
  for (int j = 0; j < q; ++j) {
    VectorXd xi0 = VectorXd::Zero(size);
    xi0(n + m + j) = 1.0;  // a unit step on channel j: theta jumps, theta^ has not moved yet
    const VectorXd final_error = projector * xi0;
    // A Jordan block at 1 excited by the step: (J - I) P1 xi0 != 0 and the error grows without bound.
    const bool fixed = (shifted * final_error).norm() <= 1e-7 * std::max(1.0, final_error.norm());
    out.final_state_error.push_back(final_error.head(n));
    out.leak.push_back(out.settles && fixed ? final_error.head(n).norm() : std::numeric_limits<double>::infinity());
  }
  return out;
}

SimulatedLeak simulated_leak(const models::Model& model, const Eigen::MatrixXd& correction_gain,
                             const Eigen::MatrixXd& attack_gain, const IdentifiabilityOperatingPoint& point,
                             double amplitude, int max_steps, double slowest_modulus) {
  if (!(amplitude > 0) || max_steps < 1 || !(slowest_modulus >= 0 && slowest_modulus < 1)) {
    throw common::InternalError("verify/identifiability: simulated_leak: expected amplitude > 0, max_steps >= 1, "
                                "0 <= slowest_modulus < 1");
  }
  if (model.kind != models::ModelKind::kCarLike || model.n() != 3) {
    throw common::InternalError("verify/identifiability: simulated_leak: car_like models only (f known)");
  }
  models::ObserverMatrices matrices;
  matrices.correction_gain = correction_gain;
  matrices.attack_gain = attack_gain;
  matrices.initial_state_map = MatrixXd::Zero(model.n(), model.m());  // unused: set_state starts it
  // The geometric tail of a mode of modulus rho_s after a change c per step is c rho_s / (1 - rho_s).
  const double settle_change = kSettleResidual * amplitude * (1.0 - slowest_modulus);
  SimulatedLeak out;
  for (int j = 0; j < model.q(); ++j) {
    int steps = 0;
    bool settled = false;
    VectorXd error;
    switch (model.m()) {
      case 1: error = step_attack_for_q<1>(model, matrices, point, j, amplitude, max_steps, settle_change, steps, settled); break;
      case 2: error = step_attack_for_q<2>(model, matrices, point, j, amplitude, max_steps, settle_change, steps, settled); break;
      case 3: error = step_attack_for_q<3>(model, matrices, point, j, amplitude, max_steps, settle_change, steps, settled); break;
      default: throw common::InternalError("verify/identifiability: simulated_leak: the runtime is instantiated for m = 1..3 outputs");
    }
    const bool finite = error.allFinite() && error.norm() <= 1e6;  // error is per unit of attack
    out.leak.push_back(finite ? error.head(model.n()).norm() : std::numeric_limits<double>::infinity());
    out.steps.push_back(steps);
    out.settled.push_back(settled);
  }
  return out;
}

namespace {

// The first attack channel whose simulated step run neither settled nor ran the budget (V9) asks
// for, or -1 (none, or not simulated).
int unsettled_channel(const IdentifiabilityCheck& check) {
  if (!check.simulated) return -1;
  for (std::size_t j = 0; j < check.simulated->settled.size(); ++j) {
    if (!check.simulated->settled[j] && !ran_budget(check, j)) return static_cast<int>(j);
  }
  return -1;
}

// The eigenvalues of J on or outside the unit circle other than the eigenvalue-1 cluster, with
// their eigenvectors (real part of the eigenvector scaled so that its largest entry is 1).
void add_modes_outside_the_unit_disc(const models::Model& model, const MatrixXd& J, IdentifiabilityCheck& check) {
  const Eigen::EigenSolver<MatrixXd> eig(J, true);
  for (Eigen::Index i = 0; i < eig.eigenvalues().size(); ++i) {
    const std::complex<double> l = eig.eigenvalues()(i);
    const bool in_cluster =
        check.projector.eigenvalue_one_multiplicity > 0 &&
        std::abs(l - 1.0) <= 1.001 * check.projector.eigenvalue_one_radius + 1e-15;  // a second decomposition
    if (in_cluster || std::abs(l) < 1.0 - kUnitCircleTolerance) continue;
    Eigen::VectorXcd v = eig.eigenvectors().col(i);
    Eigen::Index at = 0;
    v.cwiseAbs().maxCoeff(&at);
    v /= v(at);
    NeutralDirection d;
    d.eigenvalue = l;
    const VectorXd re = v.real();
    d.state_part = re.head(model.n());
    d.filter_part = re.segment(model.n(), model.m());
    d.attack_part = re.tail(model.q());
    d.description = std::string("|lambda| = ") + number_text(std::abs(l)) +
                    (std::abs(l) > 1.0 ? ": the joint error grows along this direction" : ": it never decays") +
                    (l.imag() != 0 ? " (complex pair; real part of the eigenvector shown)" : "");
    check.neutral_directions.push_back(std::move(d));
  }

}

}  // namespace

bool ran_budget(const IdentifiabilityCheck& check, std::size_t channel) {
  return check.simulated && channel < check.simulated->steps.size() && !check.simulated->settled[channel] &&
         check.budget.within_cap() && check.simulated->steps[channel] >= check.budget.needed;
}

// The verdict of check 7 from the leaks, their agreement with the simulation and its settling.
void decide_identifiability(IdentifiabilityCheck& check) {
  double worst = 0;
  std::size_t worst_channel = 0;
  for (std::size_t j = 0; j < check.projector.leak.size(); ++j) {
    if (!(check.projector.leak[j] <= worst)) {
      worst = check.projector.leak[j];
      worst_channel = j;
    }
  }
  const std::string worst_text = "largest leak " + number_text(worst) + " (" +
                                 (check.attack_names.empty() ? std::string("-") : check.attack_names[worst_channel]) +
                                 ") against the bound " + number_text(check.leak_bound);
  if (!std::isfinite(worst)) {
    check.verdict = Verdict::kFail;
    check.reason = "a step attack does not settle in the joint error (rho_joint = " + number_text(check.rho_joint) +
                   "): the attack drives an unbounded error";
  } else if (worst > check.leak_bound) {
    check.verdict = Verdict::kFail;
    check.reason = worst_text + ": that much of a step attack ends in the state estimate, not in theta^";
  } else if (check.simulated && check.rounding_tolerance > kMaxLeakRoundingTolerance) {
    check.verdict = Verdict::kInconclusive;
    check.reason = worst_text + ", but the rounding estimate (V10) of the simulated step run is " +
                   number_text(check.rounding_tolerance) + ", more than its maximum " +
                   number_text(kMaxLeakRoundingTolerance) + ": the run cannot confirm the projector's leak";
  } else if (check.simulated && check.max_disagreement > check.agreement_tolerance) {
    check.verdict = Verdict::kInconclusive;
    check.reason = worst_text + ", but the simulated leak differs by " + number_text(check.max_disagreement) +
                   " (tolerance " + number_text(check.agreement_tolerance) + "): J does not describe this observer";
  } else if (unsettled_channel(check) >= 0) {
    const auto j = static_cast<std::size_t>(unsettled_channel(check));
    check.verdict = Verdict::kInconclusive;
    check.reason = worst_text + ", but the simulated step run on " + check.attack_names[j] + " did not settle within " +
                   std::to_string(check.simulated->steps[j]) + " steps, and the slowest stable mode of J (|lambda| = " +
                   number_text(check.budget.slowest_modulus) + ") needs " + std::to_string(check.budget.needed) +
                   " steps (V9), more than the cap of " + std::to_string(check.budget.cap) +
                   ": its last error is not the leak";
  } else {
    check.verdict = Verdict::kPass;
    check.reason = worst_text + (check.simulated ? "; the simulated leak agrees within " +
                                                       number_text(check.agreement_tolerance) + " after at most " +
                                                       std::to_string(check.budget.steps()) + " steps (slowest stable |lambda| " +
                                                       number_text(check.budget.slowest_modulus) + ")"
                                                 : "; " + check.simulated_skipped);
  }
}

LeakStepBudget leak_step_budget(const Eigen::MatrixXd& J, const ProjectorLeak& projector, int cap) {
  LeakStepBudget budget;
  budget.cap = cap;
  const Eigen::VectorXcd lambda = Eigen::EigenSolver<MatrixXd>(J, false).eigenvalues();
  for (Eigen::Index i = 0; i < lambda.size(); ++i) {
    const bool in_cluster =
        projector.eigenvalue_one_multiplicity > 0 &&
        std::abs(lambda(i) - 1.0) <= 1.001 * projector.eigenvalue_one_radius + 1e-15;  // a second decomposition
    if (!in_cluster) budget.slowest_modulus = std::max(budget.slowest_modulus, std::abs(lambda(i)));
  }
  const double floor_steps = 10.0 * static_cast<double>(J.rows());  // a Jordan block at a small eigenvalue
  // (V9): rho_s^k <= kSettleResidual twice over.
  budget.needed = budget.slowest_modulus >= 1.0 - kUnitCircleTolerance
                      ? -1
                      : detail::steps_to_shrink_twice(kSettleResidual, budget.slowest_modulus, floor_steps);
  return budget;
}

double leak_rounding_tolerance(const models::Model& model, const IdentifiabilityOperatingPoint& point, int steps,
                               double amplitude) {
  const double travelled = static_cast<double>(steps) * model.dt * std::abs(point.u(0));
  const double scale = point.x.head(std::min<Eigen::Index>(2, point.x.size())).cwiseAbs().maxCoeff() + travelled + 1.0;
  return 16.0 * std::numeric_limits<double>::epsilon() * std::sqrt(static_cast<double>(steps)) * scale / amplitude;
}

void compare_simulated_leak(const models::Model& model, IdentifiabilityCheck& check) {
  check.max_disagreement = 0;
  check.agreement_tolerance = kLeakAgreementTolerance;
  check.rounding_tolerance = 0;
  if (!check.simulated) return;
  int longest = 0;
  for (int steps : check.simulated->steps) longest = std::max(longest, steps);
  check.rounding_tolerance = leak_rounding_tolerance(model, check.point, std::max(longest, 1), kLeakStepAmplitude);
  check.agreement_tolerance += std::min(check.rounding_tolerance, kMaxLeakRoundingTolerance);
  for (std::size_t j = 0; j < check.projector.leak.size() && j < check.simulated->leak.size(); ++j) {
    const double a = check.projector.leak[j];
    const double b = check.simulated->leak[j];
    const double gap = std::isfinite(a) && std::isfinite(b) ? std::abs(a - b) / std::max(1.0, a)
                       : (std::isfinite(a) == std::isfinite(b) ? 0.0 : std::numeric_limits<double>::infinity());
    check.max_disagreement = std::max(check.max_disagreement, gap);
  }
}

IdentifiabilityCheck check_identifiability(const models::Model& model, const Eigen::MatrixXd& correction_gain,
                                           const Eigen::MatrixXd& attack_gain, int max_simulation_steps) {
  if (max_simulation_steps < 1) throw common::InternalError("verify/identifiability: expected max_simulation_steps >= 1");
  IdentifiabilityCheck check;
  check.leak_bound = model.verify.leak_bound;
  check.agreement_tolerance = kLeakAgreementTolerance;
  for (int j = 1; j <= model.q(); ++j) check.attack_names.push_back("theta" + std::to_string(j));
  check.point = identifiability_operating_point(model);
  const MatrixXd Df = nonlinearity_jacobian(model, check.point);
  if (model.kind == models::ModelKind::kCarLike) {
    check.linearization = "Delta f linearized at zero heading error on a straight drive (heading 0, v = v_max/2 = " +
                          number_text(check.point.u(0)) +
                          " m/s, no steering): its Jacobian is dt v (-sin phi, cos phi, 0) in the heading column "
                          "only, so the position columns of J are exact";
  } else {
    check.linearization = "the linear part only (f of a generic model is unknown to spoofguard; Delta f omitted)";
  }
  const MatrixXd J = joint_error_matrix(model, correction_gain, attack_gain, Df);
  const Eigen::VectorXcd lambda = Eigen::EigenSolver<MatrixXd>(J, false).eigenvalues();
  for (Eigen::Index i = 0; i < lambda.size(); ++i) check.eigenvalues.push_back(lambda(i));
  std::sort(check.eigenvalues.begin(), check.eigenvalues.end(),
            [](const std::complex<double>& a, const std::complex<double>& b) { return std::abs(a) > std::abs(b); });
  check.rho_joint = check.eigenvalues.empty() ? 0.0 : std::abs(check.eigenvalues.front());

  check.projector = projector_leak(J, model.n(), model.m(), model.q());
  check.neutral_directions = eigenvalue_one_directions(model, J, check.projector.eigenvalue_one_multiplicity);
  add_modes_outside_the_unit_disc(model, J, check);

  check.budget = leak_step_budget(J, check.projector, max_simulation_steps);
  const bool runtime_sizes = model.m() <= 3 && model.q() <= 3;  // the runtime instantiations simulated_leak has
  if (model.kind == models::ModelKind::kCarLike && runtime_sizes) {
    // A step that never settles (rho_s >= 1) is decided by the projector (infinite leak); the runs
    // then only show it, for as long as the cap allows.
    const double slowest = check.budget.needed >= 0 ? check.budget.slowest_modulus : 0.0;
    const int steps = check.budget.needed >= 0 ? check.budget.steps() : std::min(check.budget.cap, kUnsettledRunSteps);
    check.simulated = simulated_leak(model, correction_gain, attack_gain, check.point, kLeakStepAmplitude, steps, slowest);
    check.simulated_unit_step = simulated_leak(model, correction_gain, attack_gain, check.point, 1.0, steps, slowest);
    compare_simulated_leak(model, check);
  } else if (model.kind == models::ModelKind::kCarLike) {
    check.simulated_skipped = "not simulated: the runtime is instantiated here for at most 3 outputs and 3 attack "
                              "channels (the projector leak is still computed)";
  } else {
    check.simulated_skipped = "not simulated: f of a generic model is unknown to spoofguard";
  }

  decide_identifiability(check);
  return check;
}

}  // namespace spoofguard::verify
