// minimize_leak(): the leak objective of spoofguard-synth (docs/synth.md, "Objectives").
#include "spoofguard/synth/leak_objective.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <nlopt.hpp>

#include "cobyla_settings.hpp"
#include "nlopt_guard.hpp"
#include "spoofguard/common/error.hpp"
#include "spoofguard/synth/margin_solver.hpp"
#include "spoofguard/verify/identifiability.hpp"
#include "spoofguard/common/number_text.hpp"

namespace spoofguard::synth {
namespace {

using detail::kUnsettledLeak;

std::vector<double> leak_with_jacobian(const models::Model& model, const MarginProblem& problem,
                                       const Eigen::VectorXd& x, const Eigen::MatrixXd& Q,
                                       const Eigen::MatrixXd& f_jacobian) {
  const std::vector<double> unsettled(static_cast<std::size_t>(model.q()), std::numeric_limits<double>::infinity());
  models::ObserverMatrices om;
  try {
    om = models::derive_observer_matrices(model, problem.K(x), problem.L(x), Q);
  } catch (const common::NumericalError&) {
    return unsettled;
  }
  return leak_of_gains(model, om.correction_gain, om.attack_gain, f_jacobian);
}

struct KBox {
  double lowest, highest;  // eigenvalues of K
};
KBox k_box(const MarginProblem& problem, const Eigen::VectorXd& x) {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> e(problem.K(x), Eigen::EigenvaluesOnly);
  return {e.eigenvalues()(0), e.eigenvalues()(e.eigenvalues().size() - 1)};
}

struct PaperLeakSearch {
  const models::Model& model;
  const MarginProblem& problem;
  const Eigen::MatrixXd& Q;
  Eigen::MatrixXd f_jacobian;
  double min_margin;
  LeakSolution best;
  int evaluations = 0;
  detail::CallbackGuard guard;  // what a callback throws reaches the caller (nlopt_guard.hpp)

  bool feasible(const Eigen::VectorXd& x, double margin) const {
    const KBox box = k_box(problem, x);
    return margin >= min_margin && box.lowest >= problem.normalization().k_min &&
           box.highest <= problem.normalization().k_max;
  }
  double objective(const Eigen::VectorXd& x) {
    ++evaluations;
    const double leak = largest_leak(leak_with_jacobian(model, problem, x, Q, f_jacobian));
    const double margin = lmi_margin(problem, x);
    if (std::isfinite(leak) && leak < best.max_leak && feasible(x, margin)) {
      best.x = x;
      best.max_leak = leak;
      best.margin = margin;
    }
    return std::isfinite(leak) ? std::min(leak, kUnsettledLeak) : kUnsettledLeak;
  }
};


}  // namespace

std::vector<double> leak_of_gains(const models::Model& model, const Eigen::MatrixXd& correction_gain,
                                  const Eigen::MatrixXd& attack_gain, const Eigen::MatrixXd& f_jacobian) {
  const Eigen::MatrixXd J = verify::joint_error_matrix(model, correction_gain, attack_gain, f_jacobian);
  return verify::projector_leak(J, model.n(), model.m(), model.q()).leak;
}

double largest_leak(const std::vector<double>& leak) {
  double worst = 0;
  for (double l : leak) worst = std::isfinite(l) ? std::max(worst, l) : std::numeric_limits<double>::infinity();
  return worst;
}

std::vector<double> leak_at(const models::Model& model, const MarginProblem& problem, const Eigen::VectorXd& x,
                            const Eigen::MatrixXd& Q) {
  const Eigen::MatrixXd Df = verify::nonlinearity_jacobian(model, verify::identifiability_operating_point(model));
  return leak_with_jacobian(model, problem, x, Q, Df);
}

double max_leak_at(const models::Model& model, const MarginProblem& problem, const Eigen::VectorXd& x,
                   const Eigen::MatrixXd& Q) {
  return largest_leak(leak_at(model, problem, x, Q));
}

LeakSolution minimize_leak(const models::Model& model, const MarginProblem& problem, const Eigen::VectorXd& start,
                           const Eigen::MatrixXd& Q, double min_margin, int max_evaluations) {
  if (start.size() != problem.size() || !(min_margin > 0) || max_evaluations < 1) {
    throw common::InternalError("synth/leak_objective: minimize_leak expects a start of problem.size(), min_margin > 0, a budget >= 1");
  }
  PaperLeakSearch search{model, problem, Q,
                verify::nonlinearity_jacobian(model, verify::identifiability_operating_point(model)), min_margin,
                LeakSolution{}, 0, {}};
  search.best.max_leak = std::numeric_limits<double>::infinity();
  const double start_margin = lmi_margin(problem, start);
  if (!search.feasible(start, start_margin)) {
    throw common::InternalError("synth/leak_objective: minimize_leak's start does not keep the margin " +
                                common::text::number(min_margin) + " with K in its box (margin " +
                                common::text::number(start_margin) + ")");
  }
  search.objective(start);
  if (!std::isfinite(search.best.max_leak)) {  // the start does not settle: keep it, report it
    search.best = LeakSolution{start, std::numeric_limits<double>::infinity(), start_margin, 1, "start does not settle"};
    return search.best;
  }

  const auto n = static_cast<unsigned>(problem.size());
  nlopt::opt opt(nlopt::LN_COBYLA, n);
  std::vector<double> lower(n, -HUGE_VAL), upper(n, HUGE_VAL), step(n);
  const Normalization& nz = problem.normalization();
  for (const Eigen::Index i : {problem.epsilon1_index(), problem.epsilon2_index()}) {
    if (i < 0) continue;
    lower[static_cast<std::size_t>(i)] = nz.multiplier_min;
    upper[static_cast<std::size_t>(i)] = nz.multiplier_max;
  }
  for (unsigned i = 0; i < n; ++i) step[i] = 0.05 * std::max(std::abs(start(i)), 0.05 * nz.k_max);
  opt.set_lower_bounds(lower);
  opt.set_upper_bounds(upper);
  detail::set_cobyla_budget(opt, step, max_evaluations);
  opt.set_min_objective(
      [](unsigned size, const double* x, double*, void* data) {
        auto* s = static_cast<PaperLeakSearch*>(data);
        return s->guard([&] { return s->objective(Eigen::Map<const Eigen::VectorXd>(x, size)); });
      },
      &search);
  // (27) keeps min_margin; K stays in its box (constraints <= 0).
  opt.add_inequality_constraint(
      [](unsigned size, const double* x, double*, void* data) {
        auto* s = static_cast<PaperLeakSearch*>(data);
        return s->guard([&] { return s->min_margin - lmi_margin(s->problem, Eigen::Map<const Eigen::VectorXd>(x, size)); });
      },
      &search, 0.0);
  opt.add_inequality_constraint(
      [](unsigned size, const double* x, double*, void* data) {
        auto* s = static_cast<PaperLeakSearch*>(data);
        return s->guard([&] {
          return s->problem.normalization().k_min - k_box(s->problem, Eigen::Map<const Eigen::VectorXd>(x, size)).lowest;
        });
      },
      &search, 0.0);
  opt.add_inequality_constraint(
      [](unsigned size, const double* x, double*, void* data) {
        auto* s = static_cast<PaperLeakSearch*>(data);
        return s->guard([&] {
          return k_box(s->problem, Eigen::Map<const Eigen::VectorXd>(x, size)).highest - s->problem.normalization().k_max;
        });
      },
      &search, 0.0);
  std::vector<double> x(start.data(), start.data() + start.size());
  double value = 0;
  // The best feasible point seen is kept whatever NLopt's result, a stop on rounding included.
  search.best.status = detail::cobyla_status(detail::optimize_guarded(opt, x, value, search.guard));
  search.best.evaluations = search.evaluations;
  return search.best;
}

}  // namespace spoofguard::synth
