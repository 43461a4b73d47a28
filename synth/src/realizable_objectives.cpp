// The objectives under certificate "realizable" (realizable_objectives.hpp; docs/synth.md,
// "Objectives"; docs/math.md 10.8).
#include "realizable_objectives.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <functional>
#include <limits>
#include <nlopt.hpp>
#include <string>
#include <utility>
#include <vector>

#include "cobyla_settings.hpp"
#include "nlopt_guard.hpp"
#include "spoofguard/common/error.hpp"
#include "spoofguard/common/number_text.hpp"
#include "spoofguard/synth/leak_objective.hpp"
#include "spoofguard/verify/identifiability.hpp"
#include "spoofguard/verify/realizable.hpp"

namespace spoofguard::synth::detail {
namespace {

using Eigen::MatrixXd;
using common::text::number;
// A design that leaks nothing computes a leak at rounding level (~1e-16): below this, leaks are not
// told apart, and the larger search margin is the better design.
constexpr double kNegligibleLeak = 1e-12;
// COBYLA restarts per start, while one gains at least this fraction of the leak.
constexpr int kRestarts = 10;
constexpr double kRestartGain = 1e-3;
// Objective leak: at most this many searches, each decided by verify on the record (as under "paper").
constexpr int kLeakRounds = 6;

// The designs over every entry of M, their search margin and their leak.
struct Designs {
  const models::Model& model;
  RealizableDesignSpace space;
  const MatrixXd& attack_gain;
  MatrixXd f_jacobian;  // check 7's linearization of Delta f
  verify::QuotientGeometry geometry;  // of the model, once for every search_margin

  Designs(const models::Model& m, const MatrixXd& gain)
      : model(m),
        space(every_entry_design_space(m)),
        attack_gain(gain),
        f_jacobian(verify::nonlinearity_jacobian(m, verify::identifiability_operating_point(m))),
        geometry(verify::quotient_geometry(m)) {}
  // 1 - the quotient's spectral radius at the polygon's vertices and center: no certified rate is
  // below it (docs/math.md 10.8).
  double search_margin(const std::vector<double>& x) const {
    return 1.0 - quotient_radius(model, geometry, space.matrix(x), attack_gain, true);
  }
  std::vector<double> leak(const std::vector<double>& x) const {
    return leak_of_gains(model, space.matrix(x), attack_gain, f_jacobian);
  }
};

// The better of two designs: the smaller largest leak; between two negligible leaks, the larger
// search margin (the other is dominated: it leaks no less, to rounding, and keeps less margin).
bool better_design(double leak, double margin, double than_leak, double than_margin) {
  if (leak <= kNegligibleLeak && than_leak <= kNegligibleLeak) return margin > than_margin;
  return leak < than_leak;
}

// COBYLA's state: minimize the largest leak subject to search_margin >= target; the best feasible
// point seen is kept (as minimize_leak does under "paper").
struct LeakSearch {
  LeakSearch(const Designs& d, double margin_target) : designs(d), target(margin_target) {}
  const Designs& designs;
  double target;
  std::vector<double> best_x;
  double best_leak = std::numeric_limits<double>::infinity();
  double best_margin = 0;
  int evaluations = 0;
  std::vector<double> cached_x;  // COBYLA asks the constraint at the point whose objective it just asked
  double cached_margin = 0;
  CallbackGuard guard;  // what a callback throws reaches the caller (nlopt_guard.hpp)

  double margin(const std::vector<double>& x) {
    if (x != cached_x) {
      cached_x = x;
      cached_margin = designs.search_margin(x);
    }
    return cached_margin;
  }
  double objective(const std::vector<double>& x) {
    ++evaluations;
    const double leak = largest_leak(designs.leak(x));
    const double at = margin(x);
    // The first feasible point is kept even when it does not settle (a result exists whenever a
    // start is feasible); a settling one replaces it.
    if (at >= target && (best_x.empty() || better_design(leak, at, best_leak, best_margin))) {
      best_x = x;
      best_leak = leak;
      best_margin = at;
    }
    return std::isfinite(leak) ? std::min(leak, kUnsettledLeak) : kUnsettledLeak;
  }
};

std::vector<double> point_of(const double* x, unsigned size) { return std::vector<double>(x, x + size); }

// One COBYLA run from `start`; NLopt's result in words.
std::string run_cobyla(LeakSearch& search, std::vector<double> start, int budget) {
  const auto size = static_cast<unsigned>(start.size());
  nlopt::opt opt(nlopt::LN_COBYLA, size);
  std::vector<double> step(size);
  for (unsigned i = 0; i < size; ++i) step[i] = std::max(0.05 * std::abs(start[i]), 0.01);
  set_cobyla_budget(opt, step, budget);
  opt.set_min_objective(
      [](unsigned n, const double* x, double*, void* data) {
        auto* s = static_cast<LeakSearch*>(data);
        return s->guard([&] { return s->objective(point_of(x, n)); });
      },
      &search);
  opt.add_inequality_constraint(  // the search margin keeps the target (constraint <= 0)
      [](unsigned n, const double* x, double*, void* data) {
        auto* s = static_cast<LeakSearch*>(data);
        return s->guard([&] { return s->target - s->margin(point_of(x, n)); });
      },
      &search, 0.0);
  double value = 0;
  return cobyla_status(optimize_guarded(opt, start, value, search.guard));  // the best feasible point is kept
}

// `search`'s best point into `best` when it is the better design.
void keep_better(const LeakSearch& search, const std::string& status, LeakSolution& best) {
  if (search.best_x.empty()) return;
  if (best.x.size() != 0 && !better_design(search.best_leak, search.best_margin, best.max_leak, best.margin)) return;
  best.x = Eigen::Map<const Eigen::VectorXd>(search.best_x.data(), static_cast<Eigen::Index>(search.best_x.size()));
  best.max_leak = search.best_leak;
  best.margin = search.best_margin;
  best.status = status;
}

// The smallest largest leak with search margin >= target. Every start's own point is evaluated
// first: when one leaks nothing, nothing is left to gain and no COBYLA runs (the negligible leak with
// the largest search margin is kept). Otherwise, from each start in turn, a COBYLA run and restarts
// from its own best point with a fresh trust region (COBYLA shrinks its region quickly on the
// nonsmooth largest leak) while they gain. An infeasible start still seeds COBYLA. x is empty when
// no feasible point was seen.
LeakSolution minimize_realizable_leak(const Designs& designs, const std::vector<std::vector<double>>& starts,
                                      double target, int budget) {
  LeakSolution best;
  best.max_leak = std::numeric_limits<double>::infinity();
  best.status = "no start searched";
  std::vector<LeakSearch> searches;
  searches.reserve(starts.size());
  for (const std::vector<double>& start : starts) {
    searches.emplace_back(designs, target);
    searches.back().objective(start);
    keep_better(searches.back(), "a start leaks nothing", best);
  }
  for (std::size_t i = 0; i < starts.size() && !(best.x.size() != 0 && best.max_leak <= kNegligibleLeak); ++i) {
    LeakSearch& search = searches[i];
    std::string status = run_cobyla(search, starts[i], budget);
    for (int restart = 0; restart < kRestarts && search.best_leak > kNegligibleLeak && !search.best_x.empty();
         ++restart) {
      const double before = search.best_leak;
      status = run_cobyla(search, search.best_x, budget);
      if (!(search.best_leak < before * (1 - kRestartGain))) break;
    }
    keep_better(search, status, best);
  }
  best.evaluations = 0;
  for (const LeakSearch& search : searches) best.evaluations += search.evaluations;
  return best;
}

// The blend start: the point x(a) = (1 - a) structured + a optimum with the smallest a whose search
// margin keeps the target (bisection on a; a = 1 is the optimum, which keeps it). The structured end
// leaks nothing where the model has trusted channels and the optimum has the margin, so the blend is
// a feasible start that leaks little.
std::vector<double> blend_start(const Designs& designs, const std::vector<double>& structured,
                                const std::vector<double>& optimum, double target) {
  const auto at = [&](double a) {
    std::vector<double> x(structured.size());
    for (std::size_t i = 0; i < x.size(); ++i) x[i] = (1 - a) * structured[i] + a * optimum[i];
    return x;
  };
  double low = 0, high = 1;
  if (designs.search_margin(at(low)) >= target) return at(low);
  for (int step = 0; step < 30; ++step) {
    const double mid = (low + high) / 2;
    (designs.search_margin(at(mid)) >= target ? high : low) = mid;
  }
  return at(high);
}

std::vector<double> coordinates_of(const LeakSolution& s) {
  return std::vector<double>(s.x.data(), s.x.data() + s.x.size());
}

// A design point under Theorem R: its search margin and leak; not certified yet (NaN).
DesignPoint realizable_design_point(const Designs& designs, const std::vector<double>& x) {
  DesignPoint point;
  point.theorem = "R";
  point.margin = designs.search_margin(x);
  point.leak = designs.leak(x);
  point.max_leak = largest_leak(point.leak);
  return point;
}

void set_certificate(DesignPoint& point, bool certified, double theorem_r_margin) {
  point.certified = certified;
  point.certified_margin = certified ? theorem_r_margin : 0.0;
}

// check realizable on M as held (the record's M: K = I, L = M^T read back exactly); its reason.
std::string certify_by_check(const Designs& designs, const MatrixXd& M, const verify::LmiConstants& constants,
                             DesignPoint& point) {
  const verify::RealizableCheck check = verify::check_realizable(designs.model, M, designs.attack_gain, constants);
  set_certificate(point, check.verdict == verify::Verdict::kPass, 1.0 - check.rate);
  return check.reason;
}

// A design of the margin objective: the structured search's point or the optimum over every entry.
struct Candidate {
  MatrixXd M;
  std::string search;  // how it was found
  DesignPoint point;   // search margin 1 - rho, leak, and the certificate once checked
  std::string reason;  // check realizable's verdict in words, once checked
};

Candidate candidate(const Designs& designs, const MatrixXd& M, std::string search) {
  return Candidate{M, std::move(search), realizable_design_point(designs, designs.space.coordinates(M)), ""};
}

// Of the two designs, the one with the larger certified Theorem R margin; `certify(i)` certifies
// candidate i and returns its certified margin (0 when it fails). By (D30) a design's certified
// margin is at most its search margin 1 - rho, so the one with the larger search margin is certified
// first and the other only when its search margin exceeds that certified margin (else it cannot win).
std::size_t better_certified(const std::array<Candidate, 2>& candidates,
                             const std::function<double(std::size_t)>& certify) {
  const std::size_t first = candidates[1].point.margin > candidates[0].point.margin ? 1 : 0, second = 1 - first;
  const double first_margin = certify(first);
  if (candidates[0].M == candidates[1].M || !(candidates[second].point.margin > first_margin)) return first;
  return certify(second) > first_margin ? second : first;
}

void refuse(SynthesisReport& r, std::string summary, std::string explanation) {
  r.outcome = SynthesisOutcome::kInfeasible;
  r.objective_refused = true;  // the objective's refusal: gains that certify exist (no advice)
  r.summary = std::move(summary);
  r.explanation = std::move(explanation);
}

// SynthesisOptions::sweep_margins: the leak-optimal design at the search margins i/N of
// r.margin_optimal's (i = 1..N, the last the margin objective's design itself), each certified by check
// realizable, into r.tradeoff. From the largest margin down, each search starts from the point of the
// next larger margin (feasible for the smaller one), from the blend of `structured` and `optimum` that
// keeps the margin, and from `structured`, and keeps the best feasible point, so the leak never rises
// (beyond kNegligibleLeak) as the margin required falls. Certified on M as held in double, like the
// margin optimum's certificate for the default min_margin (the record written is verified in the scalar
// asked for).
void sweep_realizable_margins(const Designs& designs, const SynthesisOptions& options, const MatrixXd& structured,
                              const MatrixXd& optimum, SynthesisReport& r) {
  const int count = options.sweep_margins;
  const double largest = r.margin_optimal->margin;
  std::vector<DesignPoint> points(static_cast<std::size_t>(count));
  points.back() = *r.margin_optimal;
  const std::vector<double> structured_end = designs.space.coordinates(structured);
  const std::vector<double> optimum_end = designs.space.coordinates(optimum);
  std::vector<double> above = optimum_end;
  for (int i = count - 1; i >= 1; --i) {
    const double target = largest * i / count;
    const LeakSolution s =
        minimize_realizable_leak(designs, {above, blend_start(designs, structured_end, optimum_end, target), structured_end},
                                 target, options.leak_evaluations);
    above = coordinates_of(s);  // feasible: the start `above` was
    DesignPoint& point = points[static_cast<std::size_t>(i - 1)];
    point = realizable_design_point(designs, above);
    certify_by_check(designs, designs.space.matrix(above), r.constants, point);
  }
  r.tradeoff = std::move(points);
}

// Objective leak under Theorem R: the smallest largest leak whose record as written verify
// certifies with Theorem R margin 1 - rate >= min_margin ([synthesis] min_margin, else half the
// margin objective's certified margin). COBYLA from the blend, `structured` and the margin design
// with the search margin >= a target that starts at min_margin and is raised (at most the margin
// design's) until the record keeps min_margin. nullopt when refused (r.outcome kInfeasible,
// explained; the last record's verification in r.verification).
std::optional<RealizableRecord> realizable_leak_record(const models::Model& model, const SynthesisOptions& options,
                                                       const Designs& designs, const MatrixXd& structured,
                                                       const Candidate& best, SynthesisReport& r) {
  if (!model.synthesis.min_margin && !best.point.certified) {
    refuse(r, "objective leak: no default min_margin: the margin objective's design (1 - rho = " +
                  number(best.point.margin) + ") is not certified by Theorem R: " + best.reason,
           "The default min_margin is half the certified Theorem R margin 1 - rate of the margin objective's design; "
           "declare [synthesis] min_margin to search without it.");
    r.objective_refused = false;  // no design is certified at all: what to change is worth advising
    return std::nullopt;
  }
  r.min_margin = model.synthesis.min_margin.value_or(best.point.certified_margin / 2);
  if (!(r.min_margin > 0 && r.min_margin <= best.point.margin)) {
    refuse(r, "objective leak: [synthesis] min_margin = " + number(r.min_margin) +
                  " is above the largest Theorem R margin found, 1 - rho(quotient) = " + number(best.point.margin) +
                  " (no certified rate is below the quotient's spectral radius)",
           "The search is local (Nelder-Mead over every entry of M not dead-reckoned, from the structured search's "
           "point); lower min_margin, or remove it (default: half the margin objective's certified margin 1 - rate).");
    return std::nullopt;
  }
  const std::vector<double> structured_end = designs.space.coordinates(structured);
  const std::vector<double> best_end = designs.space.coordinates(best.M);
  double target = r.min_margin;
  int evaluations = 0;
  for (int round = 1;; ++round) {
    r.leak_search = minimize_realizable_leak(
        designs, {blend_start(designs, structured_end, best_end, target), structured_end, best_end}, target,
        options.leak_evaluations);
    if (r.leak_search->x.size() == 0) {  // the blend start keeps the target by construction
      throw common::InternalError("synth/realizable_objectives: no start of the leak search keeps its target");
    }
    evaluations += r.leak_search->evaluations;
    r.leak_search->evaluations = evaluations;  // over every round
    const MatrixXd M = designs.space.matrix(coordinates_of(*r.leak_search));
    RealizableRecord record = verify_realizable_record(model, options, M, "leak", r);
    record.search = "the leak search: largest leak " + number(r.leak_search->max_leak) + " at search target 1 - rho >= " +
                    number(target) + " (" + r.leak_search->status + ")";
    r.leak_optimal = realizable_design_point(designs, coordinates_of(*r.leak_search));
    set_certificate(*r.leak_optimal, record.certified(), record.theorem_r_margin());
    if (record.certified() && record.theorem_r_margin() >= r.min_margin) return record;
    if (round == kLeakRounds || target >= best.point.margin) {
      const std::string why = record.certified()
                                  ? "The certified rate of check realizable lies above the quotient's spectral radius "
                                    "the search holds; lower min_margin."
                                  : "verify did not certify the last record: " + realizable_refusal_reason(record.verified);
      report_realizable_record(record, r);
      refuse(r, "objective leak: no leak-optimal gains keep the Theorem R margin min_margin = " + number(r.min_margin) +
                    " (best certified 1 - rate = " + number(r.leak_optimal->certified_margin) +
                    " at search target 1 - rho = " + number(target) + ", " + std::to_string(round) + " searches)",
             why);
      return std::nullopt;
    }
    // Raise the target by the shortfall (with room: the rate sits a little above the radius).
    target = std::min(best.point.margin, target + 1.25 * (r.min_margin - record.theorem_r_margin()));
  }
}

// The margin objective's design by full verification of each record that can win; its record.
std::optional<RealizableRecord> margin_record(const models::Model& model, const SynthesisOptions& options,
                                              std::array<Candidate, 2>& candidates, std::size_t& chosen,
                                              const SynthesisReport& r) {
  std::array<std::optional<RealizableRecord>, 2> records;
  chosen = better_certified(candidates, [&](std::size_t i) {
    records[i] = verify_realizable_record(model, options, candidates[i].M, "margin", r);
    records[i]->search = candidates[i].search;
    set_certificate(candidates[i].point, records[i]->certified(), records[i]->theorem_r_margin());
    return records[i]->theorem_r_margin();
  });
  return std::move(records[chosen]);
}

}  // namespace

std::optional<RealizableRecord> realizable_objectives(const models::Model& model, const SynthesisOptions& options,
                                                      const MatrixXd& attack_gain, const StructuredPoint& structured,
                                                      SynthesisReport& r) {
  const Designs designs(model, attack_gain);
  const RadiusSearch wide =
      minimize_quotient_radius(model, designs.space, attack_gain, designs.space.coordinates(structured.M));
  std::array<Candidate, 2> candidates = {
      candidate(designs, structured.M, structured.search),
      candidate(designs, designs.space.matrix(wide.x),
                "the search over every entry from the structured point: quotient spectral radius " +
                    number(wide.radius) + " after " + std::to_string(wide.evaluations) + " evaluations")};
  const bool leak = r.objective == models::SynthesisObjective::kLeak;
  std::size_t chosen = 0;
  std::optional<RealizableRecord> record;
  if (!leak) {
    record = margin_record(model, options, candidates, chosen, r);
  } else if (options.sweep_margins > 0 || !model.synthesis.min_margin) {
    // The sweep's last point and the default min_margin need the design certified.
    chosen = better_certified(candidates, [&](std::size_t i) {
      candidates[i].reason = certify_by_check(designs, candidates[i].M, r.constants, candidates[i].point);
      return candidates[i].point.certified ? candidates[i].point.certified_margin : 0.0;
    });
  } else {
    chosen = candidates[1].point.margin > candidates[0].point.margin ? 1 : 0;  // not certified: "not checked"
  }
  r.margin_optimal = candidates[chosen].point;
  if (options.sweep_margins > 0) sweep_realizable_margins(designs, options, structured.M, candidates[chosen].M, r);
  if (!leak) return record;
  return realizable_leak_record(model, options, designs, structured.M, candidates[chosen], r);
}

}  // namespace spoofguard::synth::detail
