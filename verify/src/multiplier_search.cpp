// search_multipliers: epsilon1, epsilon2, nu that maximize the margin -lambda_max of (27) for fixed
// K, L, rho, beta, eta (docs/verify.md, "LMI (27)", multiplier search), then a free nu raised to half
// that margin. NLopt stays in this file.
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <exception>
#include <limits>
#include <nlopt.hpp>
#include <vector>

#include "spoofguard/verify/lmi.hpp"
#include "rounding_error.hpp"

namespace spoofguard::verify {
namespace {

constexpr double kLogLower = -8.0;  // free multipliers stay in [1e-8 min(1, lambda_min(K)), 1e8]
constexpr double kLogUpper = 8.0;   // (K normalized to max|K| in [0.5, 1) by search_multipliers)

enum Slot { kEpsilon1 = 0, kEpsilon2 = 1, kNu = 2 };

// The objective: lambda_max of (27) plus an estimate of the certificate's rounding bound tau, as a
// function of the free multipliers in log10 space. Minimizing lambda_max alone drifts to huge
// epsilon2 where the margin is below rounding and nothing can be certified; lambda_max + tau < 0 is
// what the certificate needs. M is affine in (c1, c2, c3, c4), so the constant part is assembled once
// and the c_i are added on the diagonals of the blocks (same arithmetic as assemble_lmi27).
class MultiplierObjective {
 public:
  MultiplierObjective(const models::AugmentedSystem& system, const Eigen::MatrixXd& K,
            const Eigen::MatrixXd& L, const LmiConstants& start, const FreeMultipliers& free,
            double log_lower)
      : system_(system), K_(K), L_(L), start_(start), p_(K.rows()), log_lower_(log_lower) {
    LmiConstants zero = start;
    zero.epsilon1 = zero.epsilon2 = zero.nu = 0;
    zero.rho = zero.beta = zero.eta = 0;
    base_ = assemble_lmi27(system, K, L, zero);
    if (free.epsilon1) slots_.push_back(kEpsilon1);
    if (free.epsilon2) slots_.push_back(kEpsilon2);
    if (free.nu) slots_.push_back(kNu);
  }

  int dimension() const { return static_cast<int>(slots_.size()); }
  double log_lower() const { return log_lower_; }

  LmiConstants constants_at(const std::vector<double>& x) const {
    LmiConstants k = start_;
    for (std::size_t i = 0; i < slots_.size(); ++i) {
      const double value = std::pow(10.0, std::clamp(x[i], log_lower_, kLogUpper));
      if (slots_[i] == kEpsilon1) k.epsilon1 = value;
      if (slots_[i] == kEpsilon2) k.epsilon2 = value;
      if (slots_[i] == kNu) k.nu = value;
    }
    return k;
  }

  double lambda_max(const LmiConstants& k) {
    ++evaluations_;
    const LmiCoefficients c = lmi_coefficients(k);
    work_ = base_;
    const Eigen::Index p = p_;
    work_.block(0, 0, p, p).diagonal().array() += c.c1;
    work_.block(0, p, p, p).diagonal().array() += c.c2;
    work_.block(p, 0, p, p).diagonal().array() += c.c3;
    work_.block(p, p, p, p).diagonal().array() += c.c4;
    solver_.compute(work_, Eigen::EigenvaluesOnly);
    if (solver_.info() != Eigen::Success) return std::numeric_limits<double>::max();
    const double value = solver_.eigenvalues()(work_.rows() - 1);
    return std::isfinite(value) ? value : std::numeric_limits<double>::max();
  }

  /// The formation bound and the factorization bound of the certificate at these constants (the
  /// eigenvalue bound, an a-posteriori residual, is far smaller and left out); work_ holds M(k).
  double tau_estimate(const LmiConstants& k) const {
    const double N = static_cast<double>(work_.rows());
    const double g = (N + 1) * kUnitRoundoff / (1.0 - (N + 1) * kUnitRoundoff);
    const double trace = (-work_.diagonal().array()).max(0.0).sum();
    return lmi27_formation_error_bound(system_, K_, L_, k) + g / (1.0 - g) * trace;
  }

  /// lambda_max + tau_estimate: negative where a certificate is possible.
  double score(const LmiConstants& k) {
    const double lambda = lambda_max(k);
    if (lambda == std::numeric_limits<double>::max()) return lambda;
    return lambda + tau_estimate(k);
  }

  double operator()(const std::vector<double>& x) {
    const LmiConstants k = constants_at(x);
    const double value = score(k);
    if (value < best_value_) {
      best_value_ = value;
      best_x_ = x;
    }
    return value;
  }

  static double callback(const std::vector<double>& x, std::vector<double>& gradient, void* data) {
    (void)gradient;  // derivative-free algorithms only
    return (*static_cast<MultiplierObjective*>(data))(x);
  }

  const std::vector<double>& best_x() const { return best_x_; }
  double best_value() const { return best_value_; }
  int evaluations() const { return evaluations_; }

 private:
  const models::AugmentedSystem& system_;
  const Eigen::MatrixXd& K_;
  const Eigen::MatrixXd& L_;
  LmiConstants start_;
  Eigen::Index p_;
  double log_lower_;
  std::vector<Slot> slots_;
  Eigen::MatrixXd base_;
  Eigen::MatrixXd work_;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver_;
  std::vector<double> best_x_;
  double best_value_ = std::numeric_limits<double>::infinity();
  int evaluations_ = 0;
};

// One NLopt run from x; every NLopt failure is caught here: the objective keeps the best point it
// has seen, which is what the search returns (nlopt::roundoff_limited and forced_stop still leave
// usable points behind).
void run(nlopt::algorithm algorithm, MultiplierObjective& objective, std::vector<double> x, int max_evaluations,
         double initial_step) {
  if (max_evaluations <= 0) return;
  try {
    const auto n = static_cast<unsigned>(objective.dimension());
    nlopt::opt opt(algorithm, n);
    opt.set_lower_bounds(std::vector<double>(n, objective.log_lower()));
    opt.set_upper_bounds(std::vector<double>(n, kLogUpper));
    opt.set_min_objective(&MultiplierObjective::callback, &objective);
    opt.set_maxeval(max_evaluations);
    if (initial_step > 0) {  // local: stop on a tiny step; the global pass uses its whole budget
      opt.set_xtol_abs(1e-10);
      opt.set_initial_step(std::vector<double>(n, initial_step));
    }
    double value = 0;
    opt.optimize(x, value);
  } catch (const std::exception&) {
    // nlopt::roundoff_limited, nlopt::forced_stop, std::invalid_argument, std::runtime_error,
    // std::bad_alloc: the best point seen so far stays in the objective.
  }
}

// Deterministic compass search from the best point (robust where lambda_max has a kink, which
// stalls the model-based local methods): try +-step on each coordinate, halve the step when none
// improves.
void compass(MultiplierObjective& objective, int max_evaluations) {
  std::vector<double> x = objective.best_x();
  double value = objective.best_value();
  double step = 0.5;
  const int stop = objective.evaluations() + max_evaluations;
  while (step > 1e-9 && objective.evaluations() < stop) {
    bool improved = false;
    for (std::size_t i = 0; i < x.size() && objective.evaluations() < stop; ++i) {
      for (const double sign : {-1.0, 1.0}) {
        std::vector<double> y = x;
        y[i] = std::clamp(y[i] + sign * step, objective.log_lower(), kLogUpper);
        if (y[i] == x[i]) continue;
        const double v = objective(y);
        if (v < value) {
          x = y;
          value = v;
          improved = true;
          break;
        }
      }
    }
    if (!improved) step /= 2;
  }
}

MultiplierSearch search_normalized(const models::AugmentedSystem& system, const Eigen::MatrixXd& K,
                                    const Eigen::MatrixXd& L, const LmiConstants& start,
                                    const FreeMultipliers& free) {
  // The multipliers must be able to go below lambda_min(K): the block -K + c1 I needs c1 < lambda_min(K).
  double log_lower = kLogLower;
  if (K.rows() > 0 && K.allFinite()) {
    const double k_min = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(0.5 * (K + K.transpose()),
                                                                         Eigen::EigenvaluesOnly)
                             .eigenvalues()
                             .minCoeff();
    if (k_min > 0 && k_min < 1) log_lower = std::max(-300.0, kLogLower + std::log10(k_min));
  }
  MultiplierObjective objective(system, K, L, start, free, log_lower);  // validates sizes and finiteness
  MultiplierSearch out;
  if (!free.any()) {
    out.constants = start;
    out.lambda_max = objective.lambda_max(start);
    out.evaluations = objective.evaluations();
    return out;
  }
  // Start point: the given values (clamped into the box; non-positive values start at 1).
  std::vector<double> x0;
  const auto start_log = [log_lower](double value) {
    return value > 0 ? std::clamp(std::log10(value), log_lower, kLogUpper) : 0.0;
  };
  if (free.epsilon1) x0.push_back(start_log(start.epsilon1));
  if (free.epsilon2) x0.push_back(start_log(start.epsilon2));
  if (free.nu) x0.push_back(start_log(start.nu));
  objective(x0);

  // Budget: each evaluation is a symmetric eigenvalue problem of order N = 3p, O(N^3).
  const double N = 3.0 * static_cast<double>(K.rows());
  const double affordable = 4e8 / (N * N * N);
  const int dimension = objective.dimension();
  const int global = static_cast<int>(std::clamp(affordable * 0.5, 30.0, 150.0 * dimension));
  const int local = static_cast<int>(std::clamp(affordable * 0.25, 30.0, 300.0));

  // Global pass (deterministic DIRECT-L over the whole log box), then rounds of local polishing
  // from the best point, derivative-free (lambda_max is not differentiable where eigenvalues
  // cross), until a round gains less than 1e-12.
  run(nlopt::GN_DIRECT_L, objective, x0, global, 0);
  for (int round = 0; round < 4; ++round) {
    const double before = objective.best_value();
    run(nlopt::LN_BOBYQA, objective, objective.best_x(), local, 0.5);
    run(nlopt::LN_NELDERMEAD, objective, objective.best_x(), local, 0.1);
    compass(objective, local);
    if (!(objective.best_value() < before - 1e-12)) break;
  }

  out.constants = objective.constants_at(objective.best_x());
  out.lambda_max = objective.lambda_max(out.constants);
  const double tau = objective.tau_estimate(out.constants);
  // nu only costs margin (it adds nu I to the first diagonal block), so the search drives it to its
  // lower bound, and alpha_min of (32), which divides by nu, explodes. Spend half the margin beyond
  // rounding on nu: M(nu + s) <= M(nu) + s I, so lambda_max rises by at most s; the value is
  // recomputed, not assumed.
  if (free.nu && out.lambda_max + tau < 0) {
    LmiConstants balanced = out.constants;
    balanced.nu += -(out.lambda_max + tau) / 2.0;
    const double lambda = objective.lambda_max(balanced);
    if (lambda + objective.tau_estimate(balanced) < 0) {
      out.constants = balanced;
      out.lambda_max = lambda;
    }
  }
  out.evaluations = objective.evaluations();
  return out;
}

}  // namespace

// (27) is homogeneous in (K, L, epsilon1, epsilon2, nu), but the search box [1e-8, 1e8] is absolute:
// gains scaled by 1e9 would need epsilon2 > lambda_max(K) > 1e8 and be reported violated. So K and L
// are scaled by a power of 2 (exact) to max|K| in [0.5, 1), the search runs there, and the
// multipliers and lambda_max are scaled back (again exactly, barring underflow).
MultiplierSearch search_multipliers(const models::AugmentedSystem& system, const Eigen::MatrixXd& K,
                                    const Eigen::MatrixXd& L, const LmiConstants& start,
                                    const FreeMultipliers& free) {
  const double largest = K.size() ? K.cwiseAbs().maxCoeff() : 0.0;
  int exponent = 0;
  if (std::isfinite(largest) && largest > 0) std::frexp(largest, &exponent);
  const double down = std::ldexp(1.0, -exponent), up = std::ldexp(1.0, exponent);
  LmiConstants scaled = start;
  if (!free.epsilon1) scaled.epsilon1 *= down;
  if (!free.epsilon2) scaled.epsilon2 *= down;
  if (!free.nu) scaled.nu *= down;
  MultiplierSearch out = search_normalized(system, down * K, down * L, scaled, free);
  out.constants.epsilon1 *= up;
  out.constants.epsilon2 *= up;
  out.constants.nu *= up;
  out.lambda_max *= up;
  return out;
}

}  // namespace spoofguard::verify
