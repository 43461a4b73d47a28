#pragma once
// The numbers a synthesized record carries (synthesis.cpp under "paper" and "both",
// realizable_synthesis.cpp under "realizable"): the constants of (27) in its provenance, and the last
// guard before synth writes: the final rendering carries the numbers verify found, and must read back
// to exactly the gains and constants verify certified on the draft record; and the Q it carries.
#include <string>

#include "spoofguard/codegen/emitter.hpp"
#include "spoofguard/common/error.hpp"
#include "spoofguard/models/gains_record.hpp"
#include "spoofguard/synth/q_search.hpp"
#include "spoofguard/synth/synthesis.hpp"
#include "spoofguard/verify/lmi.hpp"

namespace spoofguard::synth::detail {

/// The constants of (27) a synthesized record carries, into its provenance.
inline void record_constants(codegen::SynthesisProvenance& provenance, const verify::LmiConstants& c) {
  provenance.epsilon1 = c.epsilon1;
  provenance.epsilon2 = c.epsilon2;
  provenance.nu = c.nu;
  provenance.rho = c.rho;
  provenance.beta = c.beta;
  provenance.eta = c.eta;
}

/// Q as the model file fixes it (r.q_fixed), or the diagonal Q the search finds for the attack
/// contraction target (r.q_search; whether it met the target is the caller's to judge).
inline void set_q(const models::Model& model, const models::AugmentedSystem& system, SynthesisReport& r) {
  if (model.synthesis.Q) {
    r.Q = *model.synthesis.Q;
    r.q_fixed = true;
  } else {
    r.q_search = search_q(system, model.synthesis.attack_contraction);
    r.Q = r.q_search->Q;
  }
}

/// Throws common::InternalError, naming `where`, unless the record of `final_output` reads back to the
/// K, L, Q and constants of `verified` (the draft record verify read).
inline void require_same_numbers(const models::Model& model, const models::GainsRecord& verified,
                                 const codegen::EmittedGains& final_output, const std::string& where) {
  const models::GainsRecord written =
      models::parse_gains_record(final_output.record_text, final_output.record_filename, model);
  const bool same = written.K == verified.K && written.L == verified.L && written.Q == verified.Q &&
                    written.epsilon1 == verified.epsilon1 && written.epsilon2 == verified.epsilon2 &&
                    written.nu == verified.nu && written.rho == verified.rho && written.beta == verified.beta &&
                    written.eta == verified.eta;
  if (!same) throw common::InternalError(where + ": the final record does not carry the verified numbers");
}

}  // namespace spoofguard::synth::detail
