#pragma once
// Gains records (JSON): candidate K, L, Q from anyone, e.g. models/gains/paper_gains.json:
//   {"model": "car_like_paper", "K": [[...]], "L": [[...]], "Q": [[...]]}  (row-major nested arrays)
// Optional numbers "epsilon1", "epsilon2", "nu", "rho", "beta", "eta" (written by synth) are the
// constants the gains were designed with; verify uses the multipliers when the model says "search".
// Other fields (derived matrices, provenance written by spoofguard-emit or spoofguard-synth, synth's
// "t", "alpha_min", "certified", "solver", "scalar") are allowed and ignored here: verify
// recomputes what they claim.
#include <Eigen/Dense>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "spoofguard/models/model.hpp"

namespace spoofguard::models {

struct GainsRecord {
  std::string model_name;
  Eigen::MatrixXd K;  // p x p
  Eigen::MatrixXd L;  // m x p
  Eigen::MatrixXd Q;  // p x p
  std::optional<double> epsilon1, epsilon2, nu;  // S-procedure multipliers of (35), if recorded
  std::optional<double> rho, beta, eta;          // Assumption-3 constants, if recorded
  std::filesystem::path source;
  std::string source_sha256;
};

/// Reads a gains record and checks it against `model`: "model" equals model.name, K and Q are
/// p x p, L is m x p, every entry finite, each optional constant a finite number (epsilon1, epsilon2 >= 0, nu > 0),
/// no key twice in an object. Throws common::InputError naming file, key, expectation.
/// Equivalent to parse_gains_record(<the file's bytes>, file.string(), model) with source = file.
GainsRecord load_gains_record(const std::filesystem::path& file, const models::Model& model);

/// The same checks on a record held in memory (e.g. the text spoofguard-synth is about to write):
/// `file_label` names it in error messages and becomes `source`; source_sha256 is the SHA-256 of
/// `json_text`, so it equals the hash of the file once the text is written unchanged.
GainsRecord parse_gains_record(std::string_view json_text, const std::string& file_label,
                               const models::Model& model);

}  // namespace spoofguard::models
