#pragma once
// The gains emitter: from a model and candidate gains K, L, Q it derives the matrices the runtime
// needs (models::derive_observer_matrices: K^-1 L^T of (21), Xi of (24), Phi_a^T Xi of (22), C^+)
// and renders
//   - a C++17 header <model name>_gains.hpp that defines one constexpr runtime::Gains object per
//     scalar type (spoofguard::gains::<model name>::kGains<Scalar>), and
//   - a JSON gains record <model name>_gains.json with the same numbers (and K, L, Q, so that
//     models::load_gains_record and the simulator can read it back).
// The emitter does NOT verify the gains (Theorem 2): spoofguard-verify does, spoofguard-synth searches
// and, when it has verified them, passes what it found as a SynthesisProvenance: the outputs then
// say "spoofguard-synth", carry the constants, margin and alpha_min, and say CERTIFIED or NOT.
#include <Eigen/Dense>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>

#include "spoofguard/models/model.hpp"
#include "spoofguard/models/gains_record.hpp"

namespace spoofguard::codegen {

/// "spoofguard-emit <project version>", written into every header and record spoofguard-emit makes.
std::string generator_string();
/// "spoofguard-synth <project version>", written instead when GainsProvenance::synthesis is set.
std::string synth_generator_string();

/// What spoofguard-synth found and checked for the gains it writes. Every number appears in the
/// header's provenance comment and, at top level, in the record (17 significant digits / the
/// shortest text that reads back to the same double), so that (27) can be recomputed from the
/// record alone.
struct SynthesisProvenance {
  std::string solver;                // "ipopt" or "nlopt"
  std::string scalar;                // "double" or "float": the scalar the gains were certified for
  bool certified = false;            // every verify check passed on exactly the written record
  std::string not_certified_reason;  // one line, when !certified
  // Which certificates hold on the written record, one by one (the header's constexpr
  // kCertifiedByTheorem2, kAlphaConditionHolds and the kCertificates text):
  bool theorem2_holds = false;         // (27) certified, with Assumption-3 constants verify accepts
  bool alpha_condition_holds = false;  // (32)
  bool theorem_r_holds = false;        // check realizable: Theorem R for the realizable (22), docs/math.md 10
  double margin = 0;                 // t: -lambda_max of (27) for the written gains and constants
  double alpha_min = 0;              // (32)
  // margin and alpha_min may be NaN or infinite (not measured yet, (32) unbounded): the record
  // then says null and the header "not finite (nan)". Every other number must be finite.
  double epsilon1 = 0, epsilon2 = 0, nu = 0, rho = 0, beta = 0, eta = 0;
  std::string constant_sources;      // e.g. "rho auto, beta auto, eta auto, epsilon1 searched, ..."
  std::string normalization;         // e.g. "1e-3 I <= K <= 1 I"
  // Which theorems certify the gains, e.g. "Theorem 2 ((27), (32)) and Theorem R (docs/math.md 10)";
  // empty: Theorem 2 (the header and record then say nothing more, as before Theorem R existed).
  std::string certified_by;
  // Which objective chose the gains and the margin certified for it, e.g. "leak: the smallest largest
  // leak with the Theorem R margin 1 - rate >= min_margin 0.3: ..."; empty: nothing said.
  std::string objective;
};

/// Where the candidate gains came from (a gains record's path and the SHA-256 of its bytes);
/// quoted in the provenance of both outputs. Either may be empty (gains built in memory).
/// `synthesis` is set by spoofguard-synth only; spoofguard-emit leaves it empty and its outputs
/// are exactly as they were before synthesis provenance existed (no kCertified, no Scalar).
struct GainsProvenance {
  GainsProvenance() = default;
  // Not an aggregate, so that {file, sha256} stays warning-free (-Wmissing-field-initializers).
  GainsProvenance(std::filesystem::path file, std::string sha256,
                  std::optional<SynthesisProvenance> synthesis_provenance = std::nullopt)
      : gains_file(std::move(file)),
        gains_sha256(std::move(sha256)),
        synthesis(std::move(synthesis_provenance)) {}

  std::filesystem::path gains_file;
  std::string gains_sha256;
  std::optional<SynthesisProvenance> synthesis;
};

/// Both rendered files, in memory. Nothing has touched the file system yet.
struct EmittedGains {
  std::string model_name;
  std::string header_filename;  ///< "<model name>_gains.hpp"
  std::string header_text;
  std::string record_filename;  ///< "<model name>_gains.json"
  std::string record_text;
};

/// Derives the observer matrices and renders the header and the record (no I/O).
/// Throws common::InputError (model name not a usable C++ identifier, K/L/Q of the wrong shape,
/// a model without outputs or attack channels) and common::NumericalError (K or
/// Phi_a Phi_a^T + Q singular, not positive definite or ill-conditioned, a non-finite result, or a
/// value outside the range of float, which the header must also compile for).
///
/// With provenance.synthesis, the header starts "// Generated by spoofguard-synth <version>",
/// has "// NOT CERTIFIED: <reason>" as its second line when !certified, lists every item of the
/// SynthesisProvenance, and declares `inline constexpr bool kCertified` and `using Scalar = float;`
/// (or double); kGains<Scalar> stays a template, so both instantiations compile. The record gains
/// the top-level "certified", "solver", "scalar", "epsilon1", "epsilon2", "nu", "rho", "beta",
/// "eta", "t", "alpha_min", and provenance.{generator = synth_generator_string(), certified, ...}.
/// Throws common::InputError (key "synthesis.solver" / "synthesis.scalar") for a solver other than
/// ipopt/nlopt or a scalar other than double/float, and common::NumericalError for a non-finite
/// constant (rho, beta, eta) or a multiplier (epsilon1, epsilon2, nu) that is not finite and > 0
/// (the record would not read back through models::parse_gains_record). A non-finite margin or
/// alpha_min is written as null in the record.
EmittedGains render_gains(const models::Model& model, const Eigen::MatrixXd& K,
                          const Eigen::MatrixXd& L, const Eigen::MatrixXd& Q,
                          const GainsProvenance& provenance);
/// Same, from a gains record read by models::load_gains_record (its path and SHA-256 as provenance).
EmittedGains render_gains(const models::Model& model, const models::GainsRecord& record);

struct WrittenFiles {
  std::filesystem::path header;
  std::filesystem::path record;
};

/// Writes the header and the record into `out_dir` (created if missing), each atomically: a
/// temporary file in the same directory, flushed to disk, then renamed over the target. Both
/// temporaries are complete before either is renamed. Throws common::InputError naming the
/// directory or file when it cannot write; no temporary is left behind.
/// With `header_only`, only the header is written (`record` is then empty).
WrittenFiles write_emitted(const EmittedGains& emitted, const std::filesystem::path& out_dir,
                           bool header_only = false);

/// A double as a C++ floating literal that round-trips exactly: "%.17g", with ".0" appended when
/// the result would read as an integer ("10" -> "10.0", "-0" -> "-0.0"; "1e-05" stays, being a
/// floating literal already). Throws common::NumericalError for NaN or infinity.
std::string format_literal(double value);

}  // namespace spoofguard::codegen
