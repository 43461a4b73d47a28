#pragma once
// spoofguard-synth with [synthesis] certificate = "realizable" (docs/synth.md, "Certificates"):
// gains certified by Theorem R (docs/math.md 10) for the observer that runs, with (27) dropped.
#include <Eigen/Dense>
#include <string>
#include <utility>
#include <vector>

#include "spoofguard/models/model.hpp"
#include "spoofguard/synth/synthesis.hpp"
#include "spoofguard/verify/realizable.hpp"

namespace spoofguard::synth::detail {

/// The correction gain M = K^-1 L^T (K = I, L = M^T) is searched with the rows of the
/// [synthesis] dead_reckoning states fixed to zero (and, with trusted channels, the corrected states
/// and the trusted filters reading only those) and Q as the model fixes it (else the Q search's):
/// Theorem R is bilinear in (P, M), so the search is local, from the dead-reckoning structure, on
/// the largest spectral radius of the quotient vertex matrices (verify::quotient_vertex_matrices,
/// NLopt's Nelder-Mead), and continues over every entry (realizable_objectives.hpp); the point
/// written is decided by verify's convex certificate (check `realizable`, certificate "realizable")
/// on exactly the record written. Fills r.K, r.L, r.Q, r.constants, r.realizable, r.verification,
/// r.emitted and the outcome.
void synthesize_realizable(const models::Model& model, const SynthesisOptions& options, SynthesisReport& r);

/// Which entries of M (p x m) a search under Theorem R may move, as a vector x of their values.
struct RealizableDesignSpace {
  int p = 0, m = 0;
  std::vector<std::pair<int, int>> entries;
  Eigen::MatrixXd matrix(const std::vector<double>& x) const;  ///< M with x in `entries`, 0 elsewhere
  std::vector<double> coordinates(const Eigen::MatrixXd& M) const;  ///< M's values at `entries`
};
/// The first search's space, the structured one: every entry of the rows not dead-reckoned, except
/// that with trusted channels (rows of Phi zero) the corrected states' rows and the trusted filters'
/// rows read the trusted channels only (an attack then never reaches a corrected state: leak 0).
/// Without trusted channels it is every_entry_design_space.
RealizableDesignSpace structured_design_space(const models::Model& model);
/// Every entry of the rows not dead-reckoned: the space of the margin optimum, the leak objective and
/// the sweep, where entries that read attacked channels may buy margin with leak.
RealizableDesignSpace every_entry_design_space(const models::Model& model);

/// The search's measure of a design: the largest spectral radius of the quotient vertex matrices
/// (D26)-(D28), and `with_center` also of the quotient at D = 0 (the polygon's center, which every
/// certificate covers too). No certified rate is below it (J_q^T P J_q <= lambda^2 P bounds every
/// eigenvalue of J_q by lambda), so 1 - it bounds the Theorem R margin 1 - rate from above
/// (docs/math.md 10.8). Under a declared sampling pattern also the periodic pattern's product per
/// step (verify::periodic_quotient_radius, docs/math.md 10.9), a lower bound on the rate as well.
/// `geometry` is verify::quotient_geometry(model), computed once per search: an evaluation then needs
/// no SVD, sampling pattern or model copy of its own.
double quotient_radius(const models::Model& model, const verify::QuotientGeometry& geometry, const Eigen::MatrixXd& M,
                       const Eigen::MatrixXd& attack_gain, bool with_center = false);

/// The dead-reckoning structure's start (each corrected state pulled towards its measurement by a
/// quarter of C^+, the filter rows 0.2 (I - A_ft)), in `space`'s coordinates.
std::vector<double> structured_start(const models::Model& model, const RealizableDesignSpace& space);

struct RadiusSearch {
  std::vector<double> x;  ///< the best point (coordinates of the space searched)
  double radius = 0;      ///< quotient_radius there
  int evaluations = 0;
};
/// Nelder-Mead on quotient_radius over `space` from `start` (the margin objective's searches).
RadiusSearch minimize_quotient_radius(const models::Model& model, const RealizableDesignSpace& space,
                                      const Eigen::MatrixXd& attack_gain, std::vector<double> start);

/// The record of M (K = I, L = M^T, r.Q, and the constants of (27) verify's multiplier search gives
/// these gains), rendered, read back by verify's reader and verified with the certificate
/// "realizable"; `objective` goes into the provenance (header and record). `verified` is verify's
/// report on that record, `draft` the rendering it read. Nothing of r changes: a run may verify two
/// records and write one.
struct RealizableRecord {
  Eigen::MatrixXd M;
  verify::LmiConstants constants;
  std::string search;  ///< which search found M, in words (the summary and the provenance quote it)
  codegen::EmittedGains draft;
  verify::VerificationReport verified;
  bool certified() const { return verified.verdict == verify::Verdict::kPass; }
  /// 1 - rate of check realizable on the record (docs/math.md 10.8); 0 when it did not pass
  double theorem_r_margin() const;
};
RealizableRecord verify_realizable_record(const models::Model& model, const SynthesisOptions& options,
                                          const Eigen::MatrixXd& M, const std::string& objective,
                                          const SynthesisReport& r);
/// The record's gains (K = I, L = M^T), constants and verification into r, written or refused.
void report_realizable_record(const RealizableRecord& record, SynthesisReport& r);
/// Why verify did not certify a record under certificate "realizable": check realizable's reason,
/// or which other check it requires (structure, assumption3, identifiability) failed.
std::string realizable_refusal_reason(const verify::VerificationReport& verified);
/// The final rendering of a certified record (its provenance says certified, Theorem R holds, and
/// `objective`); throws common::InternalError unless it reads back to the numbers verify certified.
codegen::EmittedGains certified_realizable_output(const models::Model& model, const SynthesisOptions& options,
                                                  const RealizableRecord& record, const std::string& objective,
                                                  const SynthesisReport& r);

}  // namespace spoofguard::synth::detail
