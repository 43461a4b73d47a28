#pragma once
// The objectives under certificate "realizable" (docs/synth.md, "Objectives"; docs/math.md 10.8), from
// the structured search's point: the margin optimum over every entry of M's rows not dead-reckoned
// (K = I, L = M^T, Q as chosen), objective "margin" (the larger certified margin of the two),
// SynthesisOptions::sweep_margins and objective "leak". The margin of a design is Theorem R's,
// 1 - rate; the searches hold 1 - the quotient's spectral radius, which bounds it from above (D30).
// The leak is check 7's projector leak, as under the other certificates.
#include <Eigen/Dense>
#include <optional>
#include <string>

#include "realizable_synthesis.hpp"

namespace spoofguard::synth::detail {

/// The structured search's point (structured_design_space) and how it was found, in words.
struct StructuredPoint {
  Eigen::MatrixXd M;
  std::string search;
};

/// The record the objective writes, verified, from `structured`:
/// - the margin optimum: Nelder-Mead on the quotient's spectral radius over every entry from
///   `structured`; of the two, the margin objective's design (r.margin_optimal) is the one with the
///   larger certified Theorem R margin, each certified only when (D30) says it can win;
/// - objective "margin": that design's record;
/// - SynthesisOptions::sweep_margins: the leak-optimal designs at i/N of its search margin into
///   r.tradeoff, the last the design itself;
/// - objective "leak": the leak-optimal record that keeps min_margin.
/// nullopt when refused (r.outcome and its explanation set).
std::optional<RealizableRecord> realizable_objectives(const models::Model& model, const SynthesisOptions& options,
                                                      const Eigen::MatrixXd& attack_gain,
                                                      const StructuredPoint& structured, SynthesisReport& r);

}  // namespace spoofguard::synth::detail
