#include "spoofguard/codegen/emitter.hpp"

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string_view>
#include <vector>

#include "spoofguard/common/error.hpp"
#include "spoofguard/common/number_text.hpp"
#include "spoofguard/models/model_name.hpp"
#include "spoofguard/models/runtime_gains.hpp"
#include "spoofguard/common/atomic_write.hpp"

#ifndef SPOOFGUARD_VERSION
#define SPOOFGUARD_VERSION "unknown"
#endif

namespace spoofguard::codegen {
namespace {

using common::InputError;
using common::NumericalError;
using common::StagedFile;
using ordered_json = nlohmann::ordered_json;

void check_name(const models::Model& model) {
  if (const std::string problem = models::model_name_problem(model.name); !problem.empty()) {
    throw common::InputError(model.source.string(), "model.name",
                     "expected a C++ identifier usable as a namespace (" + problem + "), got \"" +
                         model.name + "\"");
  }
}

void check_shapes(const models::Model& model, const Eigen::MatrixXd& K, const Eigen::MatrixXd& L,
                  const Eigen::MatrixXd& Q, const GainsProvenance& provenance) {
  const std::string model_file = model.source.string();
  const Eigen::Index n = model.A.rows(), m = model.C.rows(), q = model.Phi.cols(), p = n + m;
  auto expect_shape = [&](const Eigen::MatrixXd& x, Eigen::Index rows, Eigen::Index cols,
                          const std::string& file, const std::string& key) {
    if (x.rows() != rows || x.cols() != cols) {
      throw common::InputError(file, key,
                       "expected " + std::to_string(rows) + " x " + std::to_string(cols) +
                           ", got " + common::text::shape(x));
    }
  };
  if (n < 1) throw common::InputError(model_file, "linear.A", "expected at least one state, got 0");
  if (m < 1) throw common::InputError(model_file, "sensors.C", "expected at least one output, got 0");
  if (q < 1) {
    throw common::InputError(model_file, "sensors.Phi",
                     "expected at least one attack channel (a C++ array cannot have size 0), got 0");
  }
  expect_shape(model.A, n, n, model_file, "linear.A");
  expect_shape(model.C, m, n, model_file, "sensors.C");
  expect_shape(model.Phi, m, q, model_file, "sensors.Phi");
  expect_shape(model.A_f, m, m, model_file, "sensors.A_f");
  const std::string gains_file = provenance.gains_file.string();
  expect_shape(K, p, p, gains_file, "K");
  expect_shape(L, m, p, gains_file, "L");
  expect_shape(Q, p, p, gains_file, "Q");
}

// Every number the header carries must be finite and must convert to float without overflow
// (the header is instantiated for float too: an out-of-range constant is ill-formed narrowing).
void check_value(double v, const std::string& what) {
  if (!std::isfinite(v)) {
    throw common::NumericalError(what + ": expected a finite number, got " + common::text::exact(v));
  }
  if (std::fabs(v) > static_cast<double>(std::numeric_limits<float>::max())) {
    throw common::NumericalError(what + ": expected a value within the range of float (the header is "
                                "also instantiated for float), got " + format_literal(v));
  }
}
void check_matrix(const Eigen::MatrixXd& x, const std::string& name) {
  for (Eigen::Index i = 0; i < x.rows(); ++i) {
    for (Eigen::Index j = 0; j < x.cols(); ++j) {
      check_value(x(i, j), name + "[" + std::to_string(i) + "][" + std::to_string(j) + "]");
    }
  }
}
void expect_derived_shape(const Eigen::MatrixXd& x, Eigen::Index rows, Eigen::Index cols,
                          const std::string& name) {
  if (x.rows() != rows || x.cols() != cols) {
    throw common::NumericalError(name + ": expected " + std::to_string(rows) + " x " +
                         std::to_string(cols) + " from derive_observer_matrices, got " + common::text::shape(x));
  }
}

// One line of a comment may not carry a control character (a newline would end the comment).
std::string comment_safe(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    out += (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) ? '?' : c;
  }
  return out;
}

// A number of kGains<Scalar>: the explicit conversion keeps the header clean under -Wconversion
// (-Wfloat-conversion) for kGains<float>, where rounding each literal once is intended.
std::string scalar_literal(double value) { return "Scalar(" + format_literal(value) + ")"; }

std::string row_literal(const Eigen::MatrixXd& x, Eigen::Index i, bool as_scalar = false) {
  std::string out = "{";
  for (Eigen::Index j = 0; j < x.cols(); ++j) {
    if (j > 0) out += ", ";
    out += as_scalar ? scalar_literal(x(i, j)) : format_literal(x(i, j));
  }
  return out + "}";
}

// "{{a, b},\n     {c, d}}" aligned under the opening brace.
std::string matrix_literal(const Eigen::MatrixXd& x, const std::string& indent) {
  std::string out = "{";
  for (Eigen::Index i = 0; i < x.rows(); ++i) {
    if (i > 0) out += ",\n" + indent + " ";
    out += row_literal(x, i, /*as_scalar=*/true);
  }
  return out + "}";
}

void comment_matrix(std::ostringstream& out, const std::string& label, const Eigen::MatrixXd& x) {
  out << "//   " << label << " (" << common::text::shape(x) << "):\n";
  for (Eigen::Index i = 0; i < x.rows(); ++i) out << "//     " << row_literal(x, i) << "\n";
}

ordered_json matrix_json(const Eigen::MatrixXd& x) {
  ordered_json rows = ordered_json::array();
  for (Eigen::Index i = 0; i < x.rows(); ++i) {
    ordered_json row = ordered_json::array();
    for (Eigen::Index j = 0; j < x.cols(); ++j) row.push_back(x(i, j));
    rows.push_back(std::move(row));
  }
  return rows;
}

// JSON with two-space indentation in which an array of scalars (a matrix row) stays on one line.
// Scalars are written by nlohmann (doubles as the shortest text that reads back to the same bits).
void dump_compact_rows(const ordered_json& j, int depth, std::string& out) {
  const std::string pad(static_cast<std::size_t>(2 * (depth + 1)), ' ');
  const std::string close_pad(static_cast<std::size_t>(2 * depth), ' ');
  if (j.is_object()) {
    if (j.empty()) {
      out += "{}";
      return;
    }
    out += "{\n";
    bool first = true;
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (!first) out += ",\n";
      first = false;
      out += pad + ordered_json(it.key()).dump() + ": ";
      dump_compact_rows(it.value(), depth + 1, out);
    }
    out += "\n" + close_pad + "}";
  } else if (j.is_array()) {
    bool scalars = true;
    for (const auto& x : j) scalars = scalars && !x.is_structured();
    if (scalars) {
      out += "[";
      for (std::size_t i = 0; i < j.size(); ++i) out += (i > 0 ? ", " : "") + j[i].dump();
      out += "]";
      return;
    }
    out += "[\n";
    for (std::size_t i = 0; i < j.size(); ++i) {
      if (i > 0) out += ",\n";
      out += pad;
      dump_compact_rows(j[i], depth + 1, out);
    }
    out += "\n" + close_pad + "]";
  } else {
    out += j.dump();
  }
}

std::string or_none(const std::string& s) { return s.empty() ? "(none)" : s; }

// The synthesis provenance is rendered as code (`using Scalar = ...;`) and as numbers that must
// read back through models::parse_gains_record: check it before anything is rendered.
void check_synthesis(const SynthesisProvenance& s) {
  if (s.solver != "ipopt" && s.solver != "nlopt") {
    throw common::InputError("spoofguard-synth", "synthesis.solver",
                     "expected \"ipopt\" or \"nlopt\", got \"" + comment_safe(s.solver) + "\"");
  }
  if (s.scalar != "double" && s.scalar != "float") {
    throw common::InputError("spoofguard-synth", "synthesis.scalar",
                     "expected \"double\" or \"float\", got \"" + comment_safe(s.scalar) + "\"");
  }
  auto finite = [](double v, const std::string& what, bool positive) {
    if (!std::isfinite(v) || (positive && !(v > 0))) {
      throw common::NumericalError("synthesis." + what + ": expected a finite number" +
                           (positive ? std::string(" > 0") : std::string()) +
                           " (the record must read back through models::parse_gains_record), got " +
                           common::text::exact(v));
    }
  };
  finite(s.epsilon1, "epsilon1", false);  // >= 0 is checked below: 0 is a valid S-procedure multiplier
  finite(s.epsilon2, "epsilon2", false);
  for (const auto& [value, key] : {std::pair{s.epsilon1, "epsilon1"}, std::pair{s.epsilon2, "epsilon2"}}) {
    if (!(value >= 0)) {
      throw common::NumericalError(std::string("synthesis.") + key + ": expected a finite number >= 0, got " +
                                   common::text::exact(value));
    }
  }
  finite(s.nu, "nu", true);
  finite(s.rho, "rho", false);
  finite(s.beta, "beta", false);
  finite(s.eta, "eta", false);
}

// margin and alpha_min: 17 digits, or what they are when not finite (the record says null).
std::string measured(double v) {
  return std::isfinite(v) ? format_literal(v) : "not finite (" + common::text::exact(v) + ")";
}
ordered_json measured_json(double v) { return std::isfinite(v) ? ordered_json(v) : ordered_json(); }

std::string not_certified_reason(const SynthesisProvenance& s) {
  return comment_safe(s.not_certified_reason.empty() ? std::string("(no reason given)")
                                                     : s.not_certified_reason);
}

// The derived matrices have the shapes runtime::Gains needs, and every number the header and the
// record carry is finite and within the range of float (in the order the fields are written).
void check_gains_data(const models::RuntimeGainsData& g, const Eigen::MatrixXd& xi, const Eigen::MatrixXd& K,
                      const Eigen::MatrixXd& L, const Eigen::MatrixXd& Q) {
  const Eigen::Index n = g.A.rows(), m = g.C.rows(), q = g.Phi.cols(), p = n + m;
  expect_derived_shape(g.correction_gain, p, m, "correction_gain");
  expect_derived_shape(xi, p, p, "xi");
  expect_derived_shape(g.attack_gain, q, p, "attack_gain");
  expect_derived_shape(g.initial_state_map, n, m, "initial_state_map");
  expect_derived_shape(g.A_ft, m, m, "A_ft");

  check_value(g.dt, "dt");
  check_matrix(g.A, "A");
  check_matrix(g.C, "C");
  check_matrix(g.Phi, "Phi");
  check_matrix(g.A_ft, "A_ft");
  check_matrix(g.correction_gain, "correction_gain");
  check_matrix(xi, "xi");
  check_matrix(g.attack_gain, "attack_gain");
  check_matrix(g.initial_state_map, "initial_state_map");
  check_matrix(K, "K");
  check_matrix(L, "L");
  check_matrix(Q, "Q");
  check_value(g.vehicle.wheelbase, "vehicle.wheelbase");
  check_value(g.vehicle.v_max, "vehicle.v_max");
  check_value(g.vehicle.delta_max, "vehicle.delta_max");
  check_value(g.controller.k_d, "vehicle.k_d");
  check_value(g.controller.k_psi, "vehicle.k_psi");
  check_value(g.alarm.threshold, "alarm.threshold");
  check_value(g.alarm.clear_threshold, "alarm.clear_threshold");
}

// The header's opening comment: generator, what the gains are, provenance, and K, L, Q.
std::string header_provenance(const models::Model& model, const Eigen::MatrixXd& K, const Eigen::MatrixXd& L,
                              const Eigen::MatrixXd& Q, const GainsProvenance& provenance,
                              const std::string& record_filename) {
  const std::string model_file = model.source.string();
  const std::string gains_file = provenance.gains_file.string();
  std::ostringstream h;
  if (!provenance.synthesis) {
    h << "// Generated by " << generator_string() << ". Do not edit.\n"
      << "// Gains of model \"" << model.name << "\" for spoofguard::runtime. spoofguard-emit does not\n"
      << "// verify them (Theorem 2): run spoofguard-verify on the gains record.\n"
      << "// provenance:\n"
      << "//   model file:   \"" << comment_safe(or_none(model_file)) << "\"\n"
      << "//   model sha256: " << comment_safe(or_none(model.source_sha256)) << "\n"
      << "//   gains file:   \"" << comment_safe(or_none(gains_file)) << "\"\n"
      << "//   gains sha256: " << comment_safe(or_none(provenance.gains_sha256)) << "\n"
      << "//   record:       " << record_filename << " (the same numbers, and xi)\n";
  } else {
    const SynthesisProvenance& s = *provenance.synthesis;
    h << "// Generated by " << synth_generator_string() << ". Do not edit.\n";
    if (!s.certified) h << "// NOT CERTIFIED: " << not_certified_reason(s) << "\n";
    h << "// Gains of model \"" << model.name << "\" for spoofguard::runtime, ";
    if (s.certified_by.empty()) {  // Theorem 2, and every check verify runs
      h << "searched for LMI (27)\n"
        << (s.certified ? "// and certified: every check of spoofguard-verify passed on the record.\n"
                        : "// and NOT certified: spoofguard-verify does not accept them (see above).\n");
    } else {  // the certificate says which theorems, and so which checks, decide (docs/synth.md "Certificates")
      h << (s.certified ? "certified by\n" : "searched for\n") << "// " << comment_safe(s.certified_by) << "\n"
        << (s.certified ? "// (every check of spoofguard-verify this certificate requires passed on the record).\n"
                        : "// and NOT certified: spoofguard-verify does not accept them (see above).\n");
    }
    h << "// provenance:\n"
      << "//   tool:           " << synth_generator_string() << "\n"
      << "//   model file:     \"" << comment_safe(or_none(model_file)) << "\"\n"
      << "//   model sha256:   " << comment_safe(or_none(model.source_sha256)) << "\n";
    if (!gains_file.empty() || !provenance.gains_sha256.empty()) {
      h << "//   gains file:     \"" << comment_safe(or_none(gains_file)) << "\"\n"
        << "//   gains sha256:   " << comment_safe(or_none(provenance.gains_sha256)) << "\n";
    }
    h << "//   solver:         " << s.solver << "\n"
      << "//   scalar:         " << s.scalar << " (the scalar the gains were checked for)\n"
      << "//   certified:      "
      << (s.certified ? std::string("yes") : "NO (" + not_certified_reason(s) + ")") << "\n";
    if (!s.certified_by.empty()) h << "//   certified by:   " << comment_safe(s.certified_by) << "\n";
    if (!s.objective.empty()) h << "//   objective:      " << comment_safe(s.objective) << "\n";
    h
      << "//   margin t:       " << measured(s.margin) << " (-lambda_max of (27))\n"
      << "//   alpha_min:      " << measured(s.alpha_min) << " (32)\n"
      << "//   epsilon1:       " << format_literal(s.epsilon1) << "\n"
      << "//   epsilon2:       " << format_literal(s.epsilon2) << "\n"
      << "//   nu:             " << format_literal(s.nu) << "\n"
      << "//   rho:            " << format_literal(s.rho) << "\n"
      << "//   beta:           " << format_literal(s.beta) << "\n"
      << "//   eta:            " << format_literal(s.eta) << "\n"
      << "//   constants:      " << comment_safe(or_none(s.constant_sources)) << "\n"
      << "//   normalization:  " << comment_safe(or_none(s.normalization)) << "\n"
      << "//   record:         " << record_filename
      << " (the same numbers, the constants, and xi)\n";
  }
  comment_matrix(h, "K", K);
  comment_matrix(h, "L", L);
  comment_matrix(h, "Q", Q);
  return h.str();
}

// What the header says holds of the gains, as constexpr values a firmware can static_assert on
// (synthesis only: spoofguard-emit verifies nothing). One bool per certificate, named after it, so
// that a further certificate is one more line; kCertificates lists those that hold, for people.
void certificate_constants(std::ostringstream& h, const SynthesisProvenance& s) {
  struct Certificate {
    const char* constant;
    const char* meaning;
    bool holds;
  };
  const Certificate certificates[] = {
      {"kCertifiedByTheorem2", "Theorem 2: LMI (27) certified, with Assumption-3 constants verify accepts",
       s.theorem2_holds},
      {"kAlphaConditionHolds", "the alpha condition (32)", s.alpha_condition_holds},
      {"kCertifiedByTheoremR", "Theorem R: the realizable observer converges to its neutral subspace (check realizable)",
       s.theorem_r_holds},
  };
  std::string holding;
  for (const Certificate& c : certificates) {
    h << "// " << c.meaning << ", for Scalar.\n"
      << "inline constexpr bool " << c.constant << " = " << (c.holds ? "true" : "false") << ";\n";
    if (c.holds) holding += (holding.empty() ? "" : "; ") + std::string(c.meaning);
  }
  h << "// The certificates above that hold, in words.\n"
    << "inline constexpr char kCertificates[] = \"" << (holding.empty() ? "none" : holding) << "\";\n";
}

// The code: the sizes, kModelSha256, the certificates and Scalar (synthesis only), and
// kGains<Scalar>, printed from the runtime::Gains data of the one mapping
// (models::runtime_gains_data), field by field in its order.
std::string header_code(const std::string& name, const std::string& model_sha256, const models::RuntimeGainsData& g,
                        const SynthesisProvenance* synthesis) {
  if (model_sha256.find_first_not_of("0123456789abcdef") != std::string::npos) {
    throw common::InternalError("codegen/emitter: the model's SHA-256 is not lowercase hex: " + model_sha256);
  }
  std::ostringstream h;
  h << "#pragma once\n"
    << "#include \"spoofguard/runtime/gains.hpp\"\n\n"
    << "namespace spoofguard::gains::" << name << " {\n\n"
    << "inline constexpr int kStates = " << g.A.rows() << ";\n"
    << "inline constexpr int kOutputs = " << g.C.rows() << ";\n"
    << "inline constexpr int kAttacks = " << g.Phi.cols() << ";\n\n"
    << "// SHA-256 of the model file's bytes the gains were made for (empty: a model built in memory).\n"
    << "inline constexpr char kModelSha256[] = \"" << model_sha256 << "\";\n\n";
  if (synthesis) {
    h << "// Whether spoofguard-verify certified the record (every check the certificate at the top of this\n"
      << "// file requires passed), for Scalar below (when not, the reason is at the top of this file).\n"
      << "inline constexpr bool kCertified = " << (synthesis->certified ? "true" : "false")
      << ";\n";
    certificate_constants(h, *synthesis);
    h << "// The scalar the gains were checked for: use kGains<Scalar>.\n"
      << "using Scalar = " << synthesis->scalar << ";\n\n";
  }
  h << "template <typename Scalar>\n"
    << "using GainsType = runtime::Gains<Scalar, kStates, kOutputs, kAttacks>;\n\n"
    << "// Fields in the order of runtime::Gains. Literals have 17 significant digits: the double\n"
    << "// instantiation holds exactly the values of the record; float rounds them once.\n"
    << "template <typename Scalar>\n"
    << "inline constexpr GainsType<Scalar> kGains = {\n";
  const std::string ind = "    ";
  auto field = [&](const std::string& comment, const std::string& literal) {
    h << ind << "// " << comment << "\n" << ind << literal << ",\n";
  };
  field("dt [s]", scalar_literal(g.dt));
  field("A", matrix_literal(g.A, ind));
  field("C", matrix_literal(g.C, ind));
  field("Phi", matrix_literal(g.Phi, ind));
  field("A_ft = dt A_f", matrix_literal(g.A_ft, ind));
  field("correction_gain = K^-1 L^T", matrix_literal(g.correction_gain, ind));
  field("attack_gain = Phi_a^T Xi, Xi = 2 (Phi_a Phi_a^T + Q)^-1", matrix_literal(g.attack_gain, ind));
  field("initial_state_map = C^+", matrix_literal(g.initial_state_map, ind));
  field("vehicle: wheelbase [m], v_max [m/s], delta_max [rad]",
        "{" + scalar_literal(g.vehicle.wheelbase) + ", " + scalar_literal(g.vehicle.v_max) + ", " +
            scalar_literal(g.vehicle.delta_max) + "}");
  field("controller: k_d, k_psi",
        "{" + scalar_literal(g.controller.k_d) + ", " + scalar_literal(g.controller.k_psi) + "}");
  field("alarm: threshold [m], clear_threshold [m], on_steps, off_steps",
        "{" + scalar_literal(g.alarm.threshold) + ", " + scalar_literal(g.alarm.clear_threshold) + ", " +
            std::to_string(g.alarm.on_steps) + ", " + std::to_string(g.alarm.off_steps) + "}");
  h << "};\n\n"
    << "}  // namespace spoofguard::gains::" << name << "\n";
  return h.str();
}

// The record's "provenance" object.
ordered_json record_provenance(const models::Model& model, const GainsProvenance& provenance) {
  const std::string model_file = model.source.string();
  const std::string gains_file = provenance.gains_file.string();
  if (!provenance.synthesis) {
    return {{"generator", generator_string()},
            {"model_file", model_file},
            {"model_sha256", model.source_sha256},
            {"gains_file", gains_file},
            {"gains_sha256", provenance.gains_sha256},
            {"verified", false}};
  }
  const SynthesisProvenance& s = *provenance.synthesis;
  ordered_json prov;
  prov["generator"] = synth_generator_string();
  prov["model_file"] = model_file;
  prov["model_sha256"] = model.source_sha256;
  if (!gains_file.empty() || !provenance.gains_sha256.empty()) {
    prov["gains_file"] = gains_file;
    prov["gains_sha256"] = provenance.gains_sha256;
  }
  prov["certified"] = s.certified;
  // verified == certified: every verify check passed on exactly this record.
  prov["verified"] = s.certified;
  if (!s.certified) prov["not_certified_reason"] = not_certified_reason(s);
  prov["solver"] = s.solver;
  prov["scalar"] = s.scalar;
  prov["constant_sources"] = s.constant_sources;
  prov["normalization"] = s.normalization;
  if (!s.certified_by.empty()) prov["certified_by"] = s.certified_by;
  if (!s.objective.empty()) prov["objective"] = s.objective;
  return prov;
}

// The JSON record: K, L, Q, the synthesis constants, the runtime::Gains data (and xi), provenance.
std::string record_text(const models::Model& model, const Eigen::MatrixXd& K, const Eigen::MatrixXd& L,
                        const Eigen::MatrixXd& Q, const models::RuntimeGainsData& g, const Eigen::MatrixXd& xi,
                        const GainsProvenance& provenance) {
  const SynthesisProvenance* const synthesis = provenance.synthesis ? &*provenance.synthesis : nullptr;
  ordered_json r;
  r["model"] = model.name;
  if (synthesis) {
    r["certified"] = synthesis->certified;
    r["solver"] = synthesis->solver;
    r["scalar"] = synthesis->scalar;
  }
  r["K"] = matrix_json(K);
  r["L"] = matrix_json(L);
  r["Q"] = matrix_json(Q);
  if (synthesis) {
    // The constants and multipliers (27) was checked with, its margin, and (32).
    r["epsilon1"] = synthesis->epsilon1;
    r["epsilon2"] = synthesis->epsilon2;
    r["nu"] = synthesis->nu;
    r["rho"] = synthesis->rho;
    r["beta"] = synthesis->beta;
    r["eta"] = synthesis->eta;
    r["t"] = measured_json(synthesis->margin);
    r["alpha_min"] = measured_json(synthesis->alpha_min);
  }
  ordered_json d;
  d["dt"] = g.dt;
  d["A"] = matrix_json(g.A);
  d["C"] = matrix_json(g.C);
  d["Phi"] = matrix_json(g.Phi);
  d["A_ft"] = matrix_json(g.A_ft);
  d["correction_gain"] = matrix_json(g.correction_gain);
  d["xi"] = matrix_json(xi);
  d["attack_gain"] = matrix_json(g.attack_gain);
  d["initial_state_map"] = matrix_json(g.initial_state_map);
  r["derived"] = std::move(d);
  r["vehicle"] = {{"wheelbase", g.vehicle.wheelbase}, {"v_max", g.vehicle.v_max}, {"delta_max", g.vehicle.delta_max}};
  r["controller"] = {{"k_d", g.controller.k_d}, {"k_psi", g.controller.k_psi}};
  r["alarm"] = {{"threshold", g.alarm.threshold},
                {"clear_threshold", g.alarm.clear_threshold},
                {"on_steps", g.alarm.on_steps},
                {"off_steps", g.alarm.off_steps}};
  r["provenance"] = record_provenance(model, provenance);
  // nlohmann writes doubles as the shortest text that reads back to the same double.
  std::string text;
  dump_compact_rows(r, 0, text);
  return text + "\n";
}

}  // namespace

std::string generator_string() { return std::string("spoofguard-emit ") + SPOOFGUARD_VERSION; }
std::string synth_generator_string() {
  return std::string("spoofguard-synth ") + SPOOFGUARD_VERSION;
}

std::string format_literal(double value) {
  if (!std::isfinite(value)) {
    throw common::NumericalError("format_literal: expected a finite number, got " + common::text::exact(value));
  }
  std::string text = common::text::exact(value);  // == "%.17g", any locale
  if (text.find_first_of(".e") == std::string::npos) text += ".0";
  return text;
}

EmittedGains render_gains(const models::Model& model, const Eigen::MatrixXd& K,
                          const Eigen::MatrixXd& L, const Eigen::MatrixXd& Q,
                          const GainsProvenance& provenance) {
  check_name(model);
  check_shapes(model, K, L, Q, provenance);
  const SynthesisProvenance* const synthesis =
      provenance.synthesis ? &*provenance.synthesis : nullptr;
  if (synthesis) check_synthesis(*synthesis);

  // (21), (22), (24): the same derivation spoofguard-verify and the simulator use, and the same
  // Model -> runtime::Gains mapping the simulator runs (models::runtime_gains_data).
  const models::ObserverMatrices derived = models::derive_observer_matrices(model, K, L, Q);
  const models::RuntimeGainsData gains = models::runtime_gains_data(model, derived);
  check_gains_data(gains, derived.xi, K, L, Q);

  EmittedGains out;
  out.model_name = model.name;
  out.header_filename = model.name + "_gains.hpp";
  out.record_filename = model.name + "_gains.json";
  out.header_text = header_provenance(model, K, L, Q, provenance, out.record_filename) +
                    header_code(model.name, model.source_sha256, gains, synthesis);
  out.record_text = record_text(model, K, L, Q, gains, derived.xi, provenance);
  return out;
}

EmittedGains render_gains(const models::Model& model, const models::GainsRecord& record) {
  return render_gains(model, record.K, record.L, record.Q,
                      GainsProvenance{record.source, record.source_sha256});
}

WrittenFiles write_emitted(const EmittedGains& emitted, const std::filesystem::path& out_dir,
                           bool header_only) {
  std::error_code ec;
  const bool existed = std::filesystem::exists(out_dir, ec);
  std::filesystem::create_directories(out_dir, ec);
  if (ec || !std::filesystem::is_directory(out_dir)) {
    throw common::InputError(out_dir.string(), "out_dir",
                     "expected a directory that exists or can be created, got " +
                         (ec ? ec.message() : std::string("not a directory")));
  }
  WrittenFiles written;
  try {
    written.header = out_dir / emitted.header_filename;
    // Stage everything first: a failure here removes the temporaries and leaves the targets as
    // they were.
    common::StagedFile header(written.header, emitted.header_text, "out_dir");
    std::optional<common::StagedFile> record;
    if (!header_only) {
      written.record = out_dir / emitted.record_filename;
      record.emplace(written.record, emitted.record_text, "out_dir");
    }
    header.commit();
    if (record) record->commit();
  } catch (...) {
    if (!existed) std::filesystem::remove(out_dir, ec);  // only if we created it and it is empty
    throw;
  }
  return written;
}

}  // namespace spoofguard::codegen
