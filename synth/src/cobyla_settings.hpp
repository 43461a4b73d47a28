#pragma once
// The settings and the words of synth's COBYLA leak searches (leak_objective.cpp under "paper" and
// "both", realizable_objectives.cpp under "realizable"): one stopping rule, one way to report it.
#include <nlopt.hpp>
#include <optional>
#include <string>
#include <vector>

namespace spoofguard::synth::detail {

// A leak that does not settle is given this value inside COBYLA (it needs finite numbers); it is far
// above any leak of a settling design, so the search moves away from it.
inline constexpr double kUnsettledLeak = 1e3;

/// Initial step per variable, the evaluation budget, and stops at rounding level (relative step
/// 1e-10, objective change 1e-10): the budget, not the tolerances, ends a search that still gains.
inline void set_cobyla_budget(nlopt::opt& opt, const std::vector<double>& step, int budget) {
  opt.set_initial_step(step);
  opt.set_maxeval(budget);
  opt.set_xtol_rel(1e-10);
  opt.set_ftol_abs(1e-10);
}

/// NLopt's result in the report's words; nullopt: NLopt stopped on rounding (optimize_guarded).
inline std::string cobyla_status(const std::optional<nlopt::result>& result) {
  if (!result) return "stopped at rounding level (NLopt roundoff-limited)";
  return *result == nlopt::MAXEVAL_REACHED ? "evaluation budget used"
                                           : "converged (NLopt COBYLA " + std::to_string(static_cast<int>(*result)) + ")";
}

}  // namespace spoofguard::synth::detail
