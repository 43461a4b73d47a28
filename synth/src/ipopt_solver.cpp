// The Ipopt backend of the margin problem (docs/synth.md, "Ipopt: a barrier method"). For a
// barrier weight mu, Ipopt minimizes the smooth, strictly convex
//   phi_mu(x, t) = -t / k_max - mu [ log det S1 + log det S2 + log det S3
//                                    + sum_e log(e - e_min) + log(e_max - e) ]
//   S1 = -(M(x) + t I),  S2 = K(x) - k_min I,  S3 = k_max I - K(x)
// with the exact gradient and Hessian (d log det S = tr(S^-1 dS), d^2 = -tr(S^-1 dS S^-1 dS)).
// Outside the domain (an S not positive definite) the evaluation fails and Ipopt shortens the
// step, so every iterate is strictly feasible. mu falls tenfold per stage, each stage
// warm-started from the last; on the central path the optimum exceeds t by at most
// mu theta k_max (theta: the summed block sizes), which is the stopping rule.
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <limits>
#include <ostream>
#include <string>
#include <vector>

#include <IpIpoptApplication.hpp>
#include <IpJournalist.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

#include "solver_common.hpp"

namespace spoofguard::synth::detail {
namespace {

using Ipopt::Index;
using Ipopt::Number;

// Ipopt's journal into a std::ostream (its console journal stays silent).
class StreamJournal : public Ipopt::Journal {
 public:
  explicit StreamJournal(std::ostream& out) : Ipopt::Journal("spoofguard-log", Ipopt::J_ITERSUMMARY), out_(out) {}

 protected:
  void PrintImpl(Ipopt::EJournalCategory, Ipopt::EJournalLevel, const char* str) override { out_ << str; }
  void PrintfImpl(Ipopt::EJournalCategory, Ipopt::EJournalLevel, const char* format, va_list ap) override {
    char buffer[1024];
    std::vsnprintf(buffer, sizeof buffer, format, ap);
    out_ << buffer;
  }
  void FlushBufferImpl() override { out_.flush(); }

 private:
  std::ostream& out_;
};

struct Factor {
  Eigen::LLT<Eigen::MatrixXd> llt;
  bool ok = false;
  double log_det = 0;
};

Factor factor(const Eigen::MatrixXd& S) {
  Factor f;
  f.llt.compute(S);
  if (f.llt.info() != Eigen::Success) return f;
  const auto d = f.llt.matrixLLT().diagonal();
  if (!(d.array() > 0).all() || !d.allFinite()) return f;
  f.log_det = 2.0 * d.array().log().sum();
  f.ok = std::isfinite(f.log_det);
  return f;
}

class BarrierNlp : public Ipopt::TNLP {
 public:
  BarrierNlp(const MarginProblem& problem, Eigen::VectorXd z0, double mu)
      : problem_(problem), scale_(problem.normalization().k_max), z0_(std::move(z0)), mu_(mu), z_(z0_),
        status_(Ipopt::INTERNAL_ERROR) {}

  const Eigen::VectorXd& solution() const { return z_; }
  Ipopt::SolverReturn status() const { return status_; }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag, IndexStyleEnum& style) override {
    n = static_cast<Index>(z0_.size());
    m = 0;
    nnz_jac_g = 0;
    nnz_h_lag = n * (n + 1) / 2;
    style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index, Number*, Number*) override {
    // The box is part of the barrier: Ipopt sees an unconstrained problem.
    for (Index i = 0; i < n; ++i) {
      x_l[i] = -2e19;
      x_u[i] = 2e19;
    }
    return true;
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool, Number*, Number*, Index, bool, Number*) override {
    if (init_x) {
      for (Index i = 0; i < n; ++i) x[i] = z0_(i) / scale_;
    }
    return true;
  }

  bool eval_f(Index n, const Number* z, bool, Number& value) override {
    if (!evaluate(n, z)) return false;
    value = value_;
    return true;
  }

  bool eval_grad_f(Index n, const Number* z, bool, Number* gradient) override {
    if (!evaluate(n, z)) return false;
    const Normalization& nz = problem_.normalization();
    const Eigen::Index size = problem_.size();
    Eigen::VectorXd g = mu_ * (problem_.lmi_adjoint(W1_) - problem_.k_adjoint(W2_) + problem_.k_adjoint(W3_));
    for (const Eigen::Index e : {problem_.epsilon1_index(), problem_.epsilon2_index()}) {
      if (e >= 0) g(e) -= mu_ * (1.0 / (x_(e) - nz.multiplier_min) - 1.0 / (nz.multiplier_max - x_(e)));
    }
    for (Eigen::Index i = 0; i < size; ++i) gradient[i] = scale_ * g(i);
    gradient[size] = scale_ * (-1.0 / nz.k_max + mu_ * W1_.trace());
    return true;
  }

  bool eval_g(Index, const Number*, bool, Index, Number*) override { return true; }
  bool eval_jac_g(Index, const Number*, bool, Index, Index, Index*, Index*, Number*) override { return true; }

  bool eval_h(Index n, const Number* z, bool, Number obj_factor, Index, const Number*, bool, Index,
              Index* row, Index* col, Number* values) override {
    if (values == nullptr) {  // structure: the dense lower triangle, row by row
      Index k = 0;
      for (Index i = 0; i < n; ++i) {
        for (Index j = 0; j <= i; ++j, ++k) {
          row[k] = i;
          col[k] = j;
        }
      }
      return true;
    }
    if (!evaluate(n, z)) return false;
    const Normalization& nz = problem_.normalization();
    const Eigen::Index size = problem_.size();
    Eigen::MatrixXd H(n, n);
    H.topLeftCorner(size, size) =
        problem_.lmi_quadratic_form(W1_) + problem_.k_quadratic_form(W2_) + problem_.k_quadratic_form(W3_);
    for (const Eigen::Index e : {problem_.epsilon1_index(), problem_.epsilon2_index()}) {
      if (e >= 0) {
        const double a = x_(e) - nz.multiplier_min, b = nz.multiplier_max - x_(e);
        H(e, e) += 1.0 / (a * a) + 1.0 / (b * b);
      }
    }
    const Eigen::MatrixXd W1_squared = W1_ * W1_;
    H.col(size).head(size) = problem_.lmi_adjoint(W1_squared);
    H.row(size).head(size) = H.col(size).head(size).transpose();
    H(size, size) = W1_squared.trace();
    const double scale = obj_factor * mu_ * scale_ * scale_;
    Index k = 0;
    for (Index i = 0; i < n; ++i) {
      for (Index j = 0; j <= i; ++j, ++k) values[k] = scale * H(i, j);
    }
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn status, Index n, const Number* z, const Number*, const Number*,
                         Index, const Number*, const Number*, Number, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    status_ = status;
    const Eigen::VectorXd candidate = scale_ * Eigen::Map<const Eigen::VectorXd>(z, n);
    // Keep the returned point only if it is strictly feasible (Ipopt returns the last iterate).
    if (evaluate(n, z)) {
      z_ = candidate;
    } else {
      z_ = z0_;
    }
  }

 private:
  // Factorizes the blocks at z (cached); false outside the domain of the barrier.
  bool evaluate(Index n, const Number* z) {
    const Eigen::VectorXd zz = scale_ * Eigen::Map<const Eigen::VectorXd>(z, n);
    if (valid_ && zz.size() == cached_.size() && zz == cached_) return domain_ok_;
    cached_ = zz;
    valid_ = true;
    domain_ok_ = false;
    const Eigen::Index size = problem_.size();
    x_ = zz.head(size);
    const double t = zz(size);
    if (!x_.allFinite() || !std::isfinite(t)) return false;
    const Normalization& nz = problem_.normalization();
    double log_sum = 0;
    for (const Eigen::Index e : {problem_.epsilon1_index(), problem_.epsilon2_index()}) {
      if (e < 0) continue;
      const double a = x_(e) - nz.multiplier_min, b = nz.multiplier_max - x_(e);
      if (!(a > 0 && b > 0)) return false;
      log_sum += std::log(a) + std::log(b);
    }
    const Eigen::Index N = problem_.lmi_rows(), p = problem_.p();
    const Eigen::MatrixXd S1 = -(symmetric(problem_.lmi(x_)) + t * Eigen::MatrixXd::Identity(N, N));
    const Eigen::MatrixXd K = problem_.K(x_);
    const Factor f1 = factor(S1);
    if (!f1.ok) return false;
    const Factor f2 = factor(K - nz.k_min * Eigen::MatrixXd::Identity(p, p));
    if (!f2.ok) return false;
    const Factor f3 = factor(nz.k_max * Eigen::MatrixXd::Identity(p, p) - K);
    if (!f3.ok) return false;
    W1_ = symmetric(f1.llt.solve(Eigen::MatrixXd::Identity(N, N)));
    W2_ = symmetric(f2.llt.solve(Eigen::MatrixXd::Identity(p, p)));
    W3_ = symmetric(f3.llt.solve(Eigen::MatrixXd::Identity(p, p)));
    value_ = -t / nz.k_max - mu_ * (f1.log_det + f2.log_det + f3.log_det + log_sum);
    domain_ok_ = std::isfinite(value_) && W1_.allFinite() && W2_.allFinite() && W3_.allFinite();
    return domain_ok_;
  }

  const MarginProblem& problem_;
  // Ipopt works on z / k_max: its tolerances are absolute, the problem is homogeneous in k_max.
  double scale_;
  Eigen::VectorXd z0_;
  double mu_;
  Eigen::VectorXd z_;
  Ipopt::SolverReturn status_;
  Eigen::VectorXd cached_, x_;
  bool valid_ = false, domain_ok_ = false;
  double value_ = 0;
  Eigen::MatrixXd W1_, W2_, W3_;
};

constexpr int kMaxIpoptStages = 60;  // mu from 0.1 to 1e-20 is 20 stages; the rest for uncentred ones

std::string ipopt_status_text(Ipopt::ApplicationReturnStatus status) {
  switch (status) {
    case Ipopt::Solve_Succeeded: return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level: return "Solved_To_Acceptable_Level";
    case Ipopt::Search_Direction_Becomes_Too_Small: return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Maximum_Iterations_Exceeded: return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed: return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation: return "Error_In_Step_Computation";
    case Ipopt::Invalid_Number_Detected: return "Invalid_Number_Detected";
    case Ipopt::Diverging_Iterates: return "Diverging_Iterates";
    case Ipopt::Not_Enough_Degrees_Of_Freedom: return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition: return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option: return "Invalid_Option";
    case Ipopt::Internal_Error: return "Internal_Error";
    default: break;
  }
  return "Ipopt status " + std::to_string(static_cast<int>(status));
}

}  // namespace

MarginSolution solve_with_ipopt(const MarginProblem& problem, const SolverOptions& options) {
  const auto started = std::chrono::steady_clock::now();
  MarginSolution solution;
  solution.solver = Solver::kIpopt;
  const double k_max = problem.normalization().k_max;
  const double theta = barrier_parameter(problem);

  Eigen::VectorXd x = problem.start();
  Eigen::VectorXd z(problem.size() + 1);
  z.head(problem.size()) = x;
  z(problem.size()) = lmi_margin(problem, x) - k_max;  // strictly feasible t

  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = new Ipopt::IpoptApplication();
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("hessian_approximation", "exact");
  app->Options()->SetStringValue("nlp_scaling_method", "none");
  app->Options()->SetNumericValue("tol", 1e-9);
  app->Options()->SetNumericValue("acceptable_tol", 1e-6);
  app->Options()->SetIntegerValue("max_iter", 200);
  if (options.log != nullptr) {
    Ipopt::SmartPtr<Ipopt::Journal> journal = new StreamJournal(*options.log);
    journal->SetAllPrintLevels(Ipopt::J_ITERSUMMARY);
    app->Jnlst()->AddJournal(journal);
  }
  if (app->Initialize() != Ipopt::Solve_Succeeded) {
    solution.status = SolveStatus::kNumericalTrouble;
    solution.solver_status = "Ipopt failed to initialize";
    solution.x = x;
    solution.margin = lmi_margin(problem, x);
    solution.margin_upper_estimate = std::numeric_limits<double>::quiet_NaN();
    return solution;
  }

  double mu = 0.1;
  bool done = false;
  while (!done) {
    Ipopt::SmartPtr<BarrierNlp> nlp = new BarrierNlp(problem, z, mu);
    const int remaining = options.max_iterations - solution.iterations;
    app->Options()->SetIntegerValue("max_iter", std::max(1, std::min(200, remaining)));
    const Ipopt::ApplicationReturnStatus status = app->OptimizeTNLP(nlp);
    solution.solver_status = ipopt_status_text(status);
    {
      const Ipopt::SmartPtr<Ipopt::SolveStatistics> statistics = app->Statistics();
      if (Ipopt::IsValid(statistics)) solution.iterations += statistics->IterationCount();
    }
    ++solution.stages;
    z = nlp->solution();
    const double t = z(problem.size());
    const double gap = mu * theta * k_max;
    if (options.log != nullptr) {
      *options.log << "spoofguard-synth: ipopt stage " << solution.stages << ": mu = " << mu
                   << ", t = " << t << ", gap <= " << gap << " (" << solution.solver_status << ")\n";
    }
    // Centred: the stage's minimizer was reached (a too-small search direction means it was, to
    // rounding). A stage stopped by its iteration cap is not centred and is continued at the same mu.
    const bool solved = status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level ||
                        status == Ipopt::Search_Direction_Becomes_Too_Small;
    // The central-path estimate means something only for a stage that was centred.
    solution.margin_upper_estimate = solved ? t + gap : std::numeric_limits<double>::quiet_NaN();
    if (!solved && status != Ipopt::Maximum_Iterations_Exceeded) {
      solution.status = SolveStatus::kNumericalTrouble;
      done = true;
    } else if (solved && gap <= std::max(options.relative_gap * std::abs(t), options.absolute_gap * k_max)) {
      solution.status = SolveStatus::kConverged;
      done = true;
    } else if (solution.iterations >= options.max_iterations || solution.stages >= kMaxIpoptStages) {
      solution.status = SolveStatus::kIterationLimit;
      done = true;
    }
    if (solved) mu *= 0.1;
  }
  solution.x = z.head(problem.size());
  solution.margin = lmi_margin(problem, solution.x);
  if (!(solution.margin_upper_estimate >= solution.margin)) {
    solution.margin_upper_estimate = std::numeric_limits<double>::quiet_NaN();  // not an estimate from above
  }
  solution.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return solution;
}

}  // namespace spoofguard::synth::detail
