#pragma once
// spoofguard-synth with [synthesis] certificate = "realizable" (docs/synth.md, "Certificates"):
// gains certified by Theorem R (docs/math.md 10) for the observer that runs, with (27) dropped.
#include "spoofguard/models/model.hpp"
#include "spoofguard/synth/synthesis.hpp"

namespace spoofguard::synth::detail {

/// The correction gain M = K^-1 L^T (K = I, L = M^T) is searched with the rows of the
/// [synthesis] dead_reckoning states fixed to zero (and, with trusted channels, the corrected states
/// and the trusted filters reading only those) and Q as the model fixes it (else the Q search's):
/// Theorem R is bilinear in (P, M), so the search is local, from the dead-reckoning structure, on
/// the largest spectral radius of the quotient vertex matrices (verify::quotient_vertex_matrices,
/// NLopt's Nelder-Mead); the point found is then decided by verify's convex certificate (check
/// `realizable`, certificate "realizable") on exactly the record written. Fills r.K, r.L, r.Q,
/// r.realizable, r.verification, r.emitted and the outcome.
void synthesize_realizable(const models::Model& model, const SynthesisOptions& options, SynthesisReport& r);

}  // namespace spoofguard::synth::detail
