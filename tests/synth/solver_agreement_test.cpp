// The solvers of the margin problem against CSDP, an independent SDP solver run on synth's SDPA
// export (docs/synth.md, "Solvers" and "--export-sdpa"), on random generic models
// (random_generic_models.hpp: n = 2..8, stable, near-one and unstable A, some with an undetectable
// mode). Where CSDP's answer is clear of zero (status 0 and |t_csdp| > 1e-4 k_max):
//   * feasible (t_csdp > 0): Ipopt's point has a positive margin, and with nu = margin/2 verify's
//     rounding-proof check of (27) certifies it; an independent dense (27) (assembled here from the
//     model's A, C, A_f, dt, per docs/math.md (27)) has lambda_max < 0 there;
//   * infeasible (t_csdp < 0): Ipopt's margin is negative;
//   * Ipopt's margin is within the two solvers' gaps of CSDP's;
//   * NLopt's margin is within the gap asked for of CSDP's, and its bound on the optimum is valid.
// An undetectable mode forces infeasibility (docs/math.md 7.2): CSDP must never call one feasible.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <chrono>
#include <cmath>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "csdp_runner.hpp"
#include "dense_lmi27.hpp"
#include "random_generic_models.hpp"
#include "spoofguard/models/model.hpp"
#include "spoofguard/synth/margin_problem.hpp"
#include "spoofguard/synth/margin_solver.hpp"
#include "spoofguard/synth/sdpa_export.hpp"
#include "spoofguard/verify/lmi.hpp"
#include "sanitizers.hpp"

namespace spoofguard::synth {
namespace {

using test_support::CsdpResult;
using test_support::dense_lmi27;
using test_support::lambda_max;
using test_support::GenericInstance;

constexpr std::uint64_t kSeed = 20240611;
// Release: 60 instances, every size. Under AddressSanitizer (a Debug build: Eigen at -O0 is
// slower by far) the first 60 instances with p <= 8 only, same generator and seed.
constexpr int kInstances = 60;
#if defined(SPOOFGUARD_ADDRESS_SANITIZER)
constexpr int kMaxP = 8;
#else
constexpr int kMaxP = 16;
#endif
// NLopt needs an eigendecomposition per evaluation and many evaluations (up to 20 s for p = 12):
// it is compared on the instances with p <= 8. Under the sanitizers the comparison looks for
// memory and undefined-behaviour errors, not for agreement statistics (release has those): the
// first 16 clear instances (feasible and infeasible ones, checked below) exercise the NLopt adapter
// at a quarter of the time (the whole subset took 218 s there, the largest test).
constexpr int kNloptMaxP = 8;
#if defined(SPOOFGUARD_ADDRESS_SANITIZER)
constexpr int kNloptMaxCompared = 16;
#else
constexpr int kNloptMaxCompared = kInstances;
#endif
constexpr double kClearance = 1e-4;  // |t_csdp| > kClearance k_max counts as clear

enum class CsdpVerdict { kFeasible, kInfeasible, kUnclear };

struct Instance {
  GenericInstance generated;
  models::Model model;
  MarginProblem problem;
  std::string sdpa;
  CsdpResult csdp;
  CsdpVerdict verdict = CsdpVerdict::kUnclear;
};

MarginProblem problem_of(const models::Model& model) {
  verify::LmiConstants constants;
  constants.rho = *model.assumption3.rho;
  constants.beta = *model.assumption3.beta;
  constants.eta = *model.assumption3.eta;
  const verify::FreeMultipliers free{!model.lmi.epsilon1, !model.lmi.epsilon2, !model.lmi.nu};
  return MarginProblem(models::augment(model), constants, free, Normalization{});
}

Instance make_instance(int index) {
  GenericInstance g = test_support::random_generic_model(kSeed, index);
  models::Model model = models::parse_model(g.toml, g.label + ".toml");
  MarginProblem problem = problem_of(model);
  std::string sdpa = sdpa_text(problem, g.label);
  Instance instance{std::move(g), std::move(model), std::move(problem), std::move(sdpa), {}, CsdpVerdict::kUnclear};
  instance.csdp = test_support::run_csdp_on_text(instance.sdpa);
  const double t = instance.csdp.margin(), k_max = instance.problem.normalization().k_max;
  if (instance.csdp.status == 0 && std::abs(t) > kClearance * k_max) {
    instance.verdict = t > 0 ? CsdpVerdict::kFeasible : CsdpVerdict::kInfeasible;
  }
  return instance;
}

// The instances of the stream (all sizes) with at most `max_p` augmented states, with CSDP's
// answers; each is built and solved by CSDP once per process.
std::vector<const Instance*> instances(int max_p) {
  static std::map<int, Instance> cache;
  std::vector<const Instance*> out;
  for (int i = 0; i < kInstances; ++i) {
    const GenericInstance g = test_support::random_generic_model(kSeed, i);
    if (g.n + g.m > max_p) continue;
    auto it = cache.find(i);
    if (it == cache.end()) it = cache.emplace(i, make_instance(i)).first;
    out.push_back(&it->second);
  }
  return out;
}

std::string describe(const Instance& in) {
  std::ostringstream s;
  s << in.generated.label << " (n " << in.generated.n << ", m " << in.generated.m << ", q " << in.generated.q
    << ", " << to_string(in.generated.radius_class) << " radius " << in.generated.spectral_radius
    << (in.generated.undetectable ? ", undetectable" : "") << ", a " << in.generated.a << ", rho "
    << in.generated.rho << ", beta " << in.generated.beta << ", eta " << in.generated.eta
    << "): csdp status " << in.csdp.status << ", t_csdp " << in.csdp.margin();
  return s.str();
}

// How far CSDP's t may be from the optimum t*: its duality gap |pobj - dobj| plus its dual
// infeasibility (its y may violate the LMI by ||A^T y - Z - C||_F = dual_infeasibility (1 + ||F_0||_F)).
double csdp_error(const Instance& in) {
  const Normalization& nz = in.problem.normalization();
  double f0 = in.problem.lmi(Eigen::VectorXd::Zero(in.problem.size())).squaredNorm() +  // ||F_0||_F^2
              static_cast<double>(in.problem.p()) * (nz.k_min * nz.k_min + nz.k_max * nz.k_max);
  for (const Eigen::Index e : {in.problem.epsilon1_index(), in.problem.epsilon2_index()}) {
    if (e >= 0) f0 += nz.multiplier_min * nz.multiplier_min + nz.multiplier_max * nz.multiplier_max;
  }
  return std::abs(in.csdp.primal_objective - in.csdp.dual_objective) +
         in.csdp.dual_infeasibility * (1.0 + std::sqrt(f0));
}

// The stopping gap both solvers are asked for: max(relative_gap |t|, absolute_gap k_max) with the
// default SolverOptions (docs/synth.md, "Solvers").
double solver_gap(const Instance& in, double t) {
  const SolverOptions options;
  return std::max(options.relative_gap * std::abs(t), options.absolute_gap * in.problem.normalization().k_max);
}

// |t_ipopt - t_csdp| may be as large as: Ipopt's stopping gap (the optimum exceeds its t by at most
// mu theta k_max on the central path, and its margin lies in between), plus CSDP's error; twice the
// sum allows for Ipopt's inexact centering.
double agreement_tolerance(const Instance& in, double t_ipopt) {
  return 2.0 * (solver_gap(in, t_ipopt) + csdp_error(in)) + 1e-12;
}

double elapsed(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

TEST(SolverAgreement, IpoptAgreesWithCsdpAndItsPointsAreCertified) {
  const auto started = std::chrono::steady_clock::now();
  const std::vector<const Instance*> all = instances(kMaxP);
  const double setup_seconds = elapsed(started);
  int feasible = 0, infeasible = 0, unclear = 0, certified = 0, undetectable = 0;
  double max_disagreement = 0, max_relative_disagreement = 0, max_primal_disagreement = 0, csdp_seconds = 0,
         ipopt_seconds = 0;
  std::string worst;
  for (const Instance* instance : all) {
    const Instance& in = *instance;
    SCOPED_TRACE(describe(in));
    csdp_seconds += in.csdp.seconds;
    if (in.generated.undetectable) {
      ++undetectable;
      EXPECT_NE(in.verdict, CsdpVerdict::kFeasible) << "an undetectable mode makes (27) infeasible (math.md 7.2)";
    }
    if (in.verdict == CsdpVerdict::kUnclear) {
      ++unclear;
      continue;
    }
    const MarginSolution ipopt = solve_margin(in.problem, Solver::kIpopt);
    ipopt_seconds += ipopt.seconds;
    EXPECT_EQ(ipopt.status, SolveStatus::kConverged) << ipopt.solver_status;
    const double t_csdp = in.csdp.margin();
    const double disagreement = std::abs(ipopt.margin - t_csdp);
    EXPECT_LE(disagreement, agreement_tolerance(in, ipopt.margin)) << "t_ipopt " << ipopt.margin;
    if (disagreement > max_disagreement) {
      max_disagreement = disagreement;
      worst = in.generated.label;
    }
    max_relative_disagreement = std::max(max_relative_disagreement, disagreement / std::abs(t_csdp));
    // Weak duality with CSDP's primal X: every feasible (x, t) has t <= -pobj + |(x, t)| |A(X) - c|,
    // and |A(X) - c| <= primal_infeasibility (1 + |c|), |c| = 1. Ipopt's point is feasible.
    Eigen::VectorXd y(ipopt.x.size() + 1);
    y << ipopt.x, ipopt.margin;
    EXPECT_LE(ipopt.margin, -in.csdp.primal_objective + 2.0 * in.csdp.primal_infeasibility * y.norm() + 1e-12);
    max_primal_disagreement = std::max(max_primal_disagreement, std::abs(ipopt.margin + in.csdp.primal_objective));
    if (in.verdict == CsdpVerdict::kInfeasible) {
      ++infeasible;
      EXPECT_LT(ipopt.margin, 0.0);
      continue;
    }
    ++feasible;
    ASSERT_GT(ipopt.margin, 0.0);
    // synth's rule: a free nu takes half the margin; then verify must certify (27).
    const Eigen::MatrixXd K = in.problem.K(ipopt.x), L = in.problem.L(ipopt.x);
    verify::LmiConstants constants = in.problem.constants(ipopt.x);
    ASSERT_FALSE(in.model.lmi.nu.has_value());
    constants.nu = ipopt.margin / 2.0;
    const verify::LmiCheck check =
        verify::check_lmi(in.problem.system(), K, L, constants, verify::LmiConstantSources{});
    EXPECT_EQ(check.verdict, verify::Verdict::kPass) << "lambda_max " << check.certificate.lambda_max << ", tau "
                                                     << check.certificate.tau;
    if (check.verdict == verify::Verdict::kPass) {
      ++certified;
      // The certified point, recomputed densely from the model: (27) must hold there too.
      const double lambda = lambda_max(dense_lmi27(in.model, K, L, constants));
      EXPECT_LT(lambda, 0.0);
      // M + nu E11 <= M + (margin/2) I and M <= -margin I give lambda_max <= -margin/2 (+ rounding).
      EXPECT_LE(lambda, -ipopt.margin / 2.0 + 1e-9 * (1.0 + ipopt.margin));
    }
  }
  std::cout << "[ summary  ] " << all.size() << " instances with p <= " << kMaxP << " (" << undetectable
            << " with an undetectable mode): " << feasible << " feasible, " << infeasible << " infeasible, "
            << unclear << " unclear (CSDP status != 0 or |t| <= " << kClearance << " k_max); " << certified
            << " Ipopt points certified; max |t_ipopt - t_csdp| = " << max_disagreement << " (" << worst
            << "), max relative " << max_relative_disagreement << ", max |t_ipopt + pobj_csdp| = "
            << max_primal_disagreement << "; CSDP " << csdp_seconds << " s (setup "
            << setup_seconds << " s), Ipopt " << ipopt_seconds << " s\n";
  RecordProperty("instances", static_cast<int>(all.size()));
  RecordProperty("feasible", feasible);
  RecordProperty("infeasible", infeasible);
  RecordProperty("unclear", unclear);
  RecordProperty("max_disagreement", std::to_string(max_disagreement));
  RecordProperty("max_primal_disagreement", std::to_string(max_primal_disagreement));
#if !defined(SPOOFGUARD_ADDRESS_SANITIZER)
  EXPECT_GE(static_cast<int>(all.size()), 50);
#endif
  // The generator must give both answers, or the test shows nothing.
  EXPECT_GE(feasible, static_cast<int>(all.size()) / 5);
  EXPECT_GE(infeasible, static_cast<int>(all.size()) / 5);
  EXPECT_EQ(certified, feasible);
}

// NLopt stops when its margin is within the gap asked for (SolverOptions: max(relative_gap |t|,
// absolute_gap k_max)) of its own upper bound on the optimum, or when that bound is negative
// (docs/synth.md, "NLopt: the smallest eigenvalue"). Both are checked against CSDP:
//   * the bound: t* >= t_csdp - csdp_error, so a valid bound is >= that;
//   * the margin: t* - t_nlopt <= the gap, so t_csdp - t_nlopt <= gap + csdp_error on the feasible
//     instances (its point has K inside the box, so it cannot beat the optimum either);
//   * infeasible instances: a negative bound and a negative margin, as CSDP and Ipopt say.
TEST(SolverAgreement, NloptReachesCsdpsMarginWithinTheGapAskedFor) {
  const std::vector<const Instance*> subset = instances(kNloptMaxP);
  int compared = 0, compared_infeasible = 0, outside_box = 0, nlopt_evaluations = 0;
  double nlopt_seconds = 0, ipopt_seconds = 0, max_shortfall = 0;
  std::string worst;
  for (const Instance* instance : subset) {
    const Instance& in = *instance;
    if (in.verdict == CsdpVerdict::kUnclear) continue;
    if (compared == kNloptMaxCompared) break;
    SCOPED_TRACE(describe(in));
    const MarginSolution ipopt = solve_margin(in.problem, Solver::kIpopt);
    const MarginSolution nlopt = solve_margin(in.problem, Solver::kNlopt);
    ipopt_seconds += ipopt.seconds;
    nlopt_seconds += nlopt.seconds;
    nlopt_evaluations += nlopt.iterations;
    ++compared;
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> k_eig(in.problem.K(nlopt.x), Eigen::EigenvaluesOnly);
    const Normalization& nz = in.problem.normalization();
    if (!(k_eig.eigenvalues().minCoeff() > nz.k_min && k_eig.eigenvalues().maxCoeff() < nz.k_max)) ++outside_box;
    const double t_csdp = in.csdp.margin();
    EXPECT_EQ(nlopt.status, SolveStatus::kConverged) << nlopt.solver_status << ", t_nlopt " << nlopt.margin
                                                     << ", bound " << nlopt.margin_upper_estimate;
    EXPECT_GE(nlopt.margin_upper_estimate, t_csdp - csdp_error(in)) << "t_nlopt " << nlopt.margin;
    if (in.verdict == CsdpVerdict::kInfeasible) {
      ++compared_infeasible;
      EXPECT_LT(nlopt.margin_upper_estimate, 0.0) << "t_nlopt " << nlopt.margin;
      EXPECT_LT(nlopt.margin, 0.0) << "t_ipopt " << ipopt.margin;
      EXPECT_LT(ipopt.margin, 0.0);
      continue;
    }
    EXPECT_GT(nlopt.margin, 0.0) << "t_ipopt " << ipopt.margin;
    EXPECT_LE(t_csdp - nlopt.margin, solver_gap(in, nlopt.margin) + csdp_error(in))
        << "t_nlopt " << nlopt.margin << " (" << nlopt.solver_status << "), bound " << nlopt.margin_upper_estimate;
    EXPECT_LE(nlopt.margin, t_csdp + agreement_tolerance(in, ipopt.margin));
    const double shortfall = (t_csdp - nlopt.margin) / t_csdp;
    if (shortfall > max_shortfall) {
      max_shortfall = shortfall;
      worst = in.generated.label;
    }
  }
  std::cout << "[ summary  ] NLopt on the " << compared << " clear instances with p <= " << kNloptMaxP
            << ": largest relative shortfall (t_csdp - t_nlopt) / t_csdp on the feasible ones " << max_shortfall
            << " (" << worst << "); NLopt's K outside the box on " << outside_box << "; NLopt " << nlopt_seconds
            << " s (" << nlopt_evaluations << " evaluations), Ipopt " << ipopt_seconds << " s\n";
  RecordProperty("nlopt_max_shortfall", std::to_string(max_shortfall));
  RecordProperty("nlopt_seconds", std::to_string(nlopt_seconds));
  EXPECT_GE(compared, 10);
  // Both answers, or the subset shows only half of the adapter.
  EXPECT_GE(compared_infeasible, 1);
  EXPECT_GE(compared - compared_infeasible, 1);
}

}  // namespace
}  // namespace spoofguard::synth
