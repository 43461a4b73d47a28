#pragma once
// The gains emitter: from a model and candidate gains K, L, Q it derives the matrices the runtime
// needs (models::derive_observer_matrices: K^-1 L^T of (21), Xi of (24), Phi_a^T Xi of (22), C^+)
// and renders
//   - a C++17 header <model name>_gains.hpp that defines one constexpr runtime::Gains object per
//     scalar type (spoofguard::gains::<model name>::kGains<Scalar>), and
//   - a JSON gains record <model name>_gains.json with the same numbers (and K, L, Q, so that
//     verify::load_gains_record and the simulator can read it back).
// The emitter does NOT verify the gains (Theorem 2): spoofguard-verify does, spoofguard-synth searches.
#include <Eigen/Dense>
#include <filesystem>
#include <string>

#include "spoofguard/models/model.hpp"
#include "spoofguard/verify/gains_record.hpp"

namespace spoofguard::synth {

/// "spoofguard-emit <project version>", written into every header and record.
std::string generator_string();

/// Where the candidate gains came from (a gains record's path and the SHA-256 of its bytes);
/// quoted in the provenance of both outputs. Either may be empty (gains built in memory).
struct GainsProvenance {
  std::filesystem::path gains_file;
  std::string gains_sha256;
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
/// Throws models::InputError (model name not a usable C++ identifier, K/L/Q of the wrong shape,
/// a model without outputs or attack channels) and models::NumericalError (K or
/// Phi_a Phi_a^T + Q singular, not positive definite or ill-conditioned, a non-finite result, or a
/// value outside the range of float, which the header must also compile for).
EmittedGains render_gains(const models::Model& model, const Eigen::MatrixXd& K,
                          const Eigen::MatrixXd& L, const Eigen::MatrixXd& Q,
                          const GainsProvenance& provenance);
/// Same, from a gains record read by verify::load_gains_record (its path and SHA-256 as provenance).
EmittedGains render_gains(const models::Model& model, const verify::GainsRecord& record);

struct WrittenFiles {
  std::filesystem::path header;
  std::filesystem::path record;
};

/// Writes the header and the record into `out_dir` (created if missing), each atomically: a
/// temporary file in the same directory, flushed to disk, then renamed over the target. Both
/// temporaries are complete before either is renamed. Throws models::InputError naming the
/// directory or file when it cannot write; no temporary is left behind.
/// With `header_only`, only the header is written (`record` is then empty).
WrittenFiles write_emitted(const EmittedGains& emitted, const std::filesystem::path& out_dir,
                           bool header_only = false);

/// A double as a C++ floating literal that round-trips exactly: "%.17g", with ".0" appended when
/// the result would read as an integer ("10" -> "10.0", "-0" -> "-0.0"; "1e-05" stays, being a
/// floating literal already). Throws models::NumericalError for NaN or infinity.
std::string format_literal(double value);

}  // namespace spoofguard::synth
