// Model files (docs/model-format.md): strict parsing and validation.
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <limits>
#include <string>

#include "spoofguard/common/math_constants.hpp"
#include "spoofguard/common/error.hpp"
#include "spoofguard/common/input_file.hpp"
#include "spoofguard/common/number_text.hpp"
#include "spoofguard/models/model.hpp"
#include "spoofguard/models/model_name.hpp"
#include "spoofguard/common/sha256.hpp"
#include "toml_reader.hpp"
#include "whole_steps.hpp"

namespace spoofguard::models {

namespace {

using detail::format_number;
using detail::TableReader;

using common::kPi;

using common::text::shape;

std::string format_complex(std::complex<double> z) {
  if (z.imag() == 0.0) return format_number(z.real());
  return format_number(z.real()) + (z.imag() < 0 ? " - " : " + ") +
         format_number(std::abs(z.imag())) + "i";
}

TableReader required_table(const toml::table& root, const std::string& file,
                           std::string_view name, const std::string& why) {
  const toml::node* node = root.get(name);
  if (node == nullptr) {
    throw common::InputError(file, std::string(name),
                     "expected a table [" + std::string(name) + "]" + why + ", got a missing table");
  }
  return TableReader(*node->as_table(), file, std::string(name));  // allow_tables checked type
}

double positive(const TableReader& t, std::string_view key, const std::string& unit = "") {
  const double value = t.number(key);
  if (!(value > 0)) {
    t.fail(key, "expected a number > 0" + unit + ", got " + format_number(value));
  }
  return value;
}

int positive_int(const TableReader& t, std::string_view key) {
  const std::int64_t value = t.integer(key);
  if (value < 1 || value > std::numeric_limits<int>::max()) {
    t.fail(key, "expected an integer >= 1, got " + std::to_string(value));
  }
  return static_cast<int>(value);
}

void read_model_table(const TableReader& t, Model& model) {
  t.allow_only({"name", "kind", "dt", "description"});
  model.name = t.string("name");
  if (const std::string problem = model_name_problem(model.name); !problem.empty()) {
    t.fail("name", "expected a C++ identifier usable as a namespace (" + problem + "), got \"" +
                       model.name + "\"");
  }
  const std::string kind = t.string("kind");
  if (kind == "car_like") {
    model.kind = ModelKind::kCarLike;
  } else if (kind == "generic") {
    model.kind = ModelKind::kGeneric;
  } else {
    t.fail("kind", "expected \"car_like\" or \"generic\", got \"" + kind + "\"");
  }
  model.dt = t.number("dt");
  if (!(model.dt > 0)) t.fail("dt", "expected a number > 0 [s], got " + format_number(model.dt));
  if (t.has("description")) model.description = t.string("description");
}

void read_vehicle_table(const TableReader& t, Model& model) {
  t.allow_only({"wheelbase", "v_max", "delta_max", "k_d", "k_psi"});
  model.vehicle.wheelbase = positive(t, "wheelbase", " [m]");
  model.vehicle.v_max = positive(t, "v_max", " [m/s]");
  model.vehicle.delta_max = positive(t, "delta_max", " [rad]");
  if (!(model.vehicle.delta_max < kPi / 2)) {
    t.fail("delta_max", "expected a number < pi/2 = 1.5707963267948966 [rad] (tan(delta_max) finite), got " +
                            format_number(model.vehicle.delta_max));
  }
  model.vehicle.k_d = positive(t, "k_d");
  model.vehicle.k_psi = positive(t, "k_psi");
  model.has_vehicle = true;
}

void read_alarm_table(const TableReader& t, AlarmSection& alarm) {
  t.allow_only({"threshold", "clear_threshold", "on_steps", "off_steps"});
  if (t.has("threshold")) alarm.threshold = positive(t, "threshold", " [m]");
  if (t.has("clear_threshold")) {
    alarm.clear_threshold = t.number("clear_threshold");
    if (alarm.clear_threshold < 0) {
      t.fail("clear_threshold", "expected a number >= 0 [m], got " + format_number(alarm.clear_threshold));
    }
  }
  if (alarm.clear_threshold > alarm.threshold) {
    t.fail("clear_threshold", "expected clear_threshold <= alarm.threshold = " +
                                  format_number(alarm.threshold) + " (hysteresis), got " +
                                  format_number(alarm.clear_threshold));
  }
  if (t.has("on_steps")) alarm.on_steps = positive_int(t, "on_steps");
  if (t.has("off_steps")) alarm.off_steps = positive_int(t, "off_steps");
}

// [synthesis]: the normalization and targets of spoofguard-synth; p = n + m for the shape of Q.
// The name of state i in model files and reports: car_like x, y, phi; generic x1..xn.
std::string state_name(ModelKind kind, int i) {
  if (kind == ModelKind::kCarLike && i < 3) return std::array<const char*, 3>{"x", "y", "phi"}[static_cast<std::size_t>(i)];
  return "x" + std::to_string(i + 1);
}

// [synthesis] dead_reckoning: an array of state names, each once.
std::vector<int> read_dead_reckoning(const TableReader& t, ModelKind kind, int n) {
  const toml::array* names = t.require("dead_reckoning").as_array();
  std::string known;
  for (int i = 0; i < n; ++i) known += (i ? ", " : "") + state_name(kind, i);
  if (names == nullptr || names->empty()) {
    t.fail("dead_reckoning", "expected a non-empty array of state names (" + known + ")");
  }
  std::vector<int> states;
  for (const toml::node& node : *names) {
    const auto name = node.value<std::string>();
    int found = -1;
    for (int i = 0; i < n && name; ++i) found = state_name(kind, i) == *name ? i : found;
    if (found < 0) t.fail("dead_reckoning", "expected state names among " + known + ", got " + (name ? "\"" + *name + "\"" : detail::type_name(node)));
    if (std::find(states.begin(), states.end(), found) != states.end()) {
      t.fail("dead_reckoning", "expected each state once, got \"" + *name + "\" twice");
    }
    states.push_back(found);
  }
  std::sort(states.begin(), states.end());
  return states;
}

void read_synthesis_table(const TableReader& t, ModelKind kind, Eigen::Index n, Eigen::Index p,
                          SynthesisSection& synthesis) {
  t.allow_only({"k_min", "k_max", "multiplier_min", "multiplier_max", "attack_contraction", "Q", "objective",
                "min_margin", "dead_reckoning", "certificate"});
  // A box lo < hi with lo > 0, each bound optional (the other keeps its default).
  const auto read_box = [&](std::string_view lo_key, std::string_view hi_key, double& lo, double& hi,
                            const std::string& meaning) {
    if (t.has(lo_key)) lo = positive(t, lo_key);
    if (t.has(hi_key)) hi = positive(t, hi_key);
    if (lo < hi) return;
    if (t.has(hi_key)) {  // blame the upper bound, unless only the lower one was written
      t.fail(hi_key, "expected a number > " + t.key_name(lo_key) + " = " + format_number(lo) + " (" + meaning +
                         "), got " + format_number(hi));
    }
    t.fail(lo_key, "expected a number < " + t.key_name(hi_key) + " = " + format_number(hi) + " (default; " +
                       meaning + "), got " + format_number(lo));
  };
  read_box("k_min", "k_max", synthesis.k_min, synthesis.k_max, "the normalization k_min I <= K <= k_max I");
  read_box("multiplier_min", "multiplier_max", synthesis.multiplier_min, synthesis.multiplier_max,
           "the box of the searched multipliers");
  if (t.has("attack_contraction")) {
    synthesis.attack_contraction = t.number("attack_contraction");
    if (!(synthesis.attack_contraction >= 0 && synthesis.attack_contraction < 1)) {
      t.fail("attack_contraction", "expected a number >= 0 and < 1 (spectral radius of I - Phi_a^T Xi Phi_a, (26)), got " +
                                       format_number(synthesis.attack_contraction));
    }
  }
  if (t.has("Q")) {
    const Eigen::MatrixXd Q = t.matrix("Q");
    const std::string p_text = std::to_string(p);
    if (Q.rows() != p || Q.cols() != p) {
      t.fail("Q", "expected " + p_text + " x " + p_text + " (p = n + m = " + p_text + "), got " + shape(Q));
    }
    for (Eigen::Index i = 0; i < p; ++i) {
      for (Eigen::Index j = i + 1; j < p; ++j) {
        if (Q(i, j) != Q(j, i)) {
          t.fail("Q", "expected a symmetric matrix (Q[i][j] = Q[j][i] exactly), got Q[" + std::to_string(i) + "][" +
                          std::to_string(j) + "] = " + format_number(Q(i, j)) + " and Q[" + std::to_string(j) + "][" +
                          std::to_string(i) + "] = " + format_number(Q(j, i)));
        }
      }
    }
    if (Q.llt().info() != Eigen::Success) {
      const double lambda_min = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(Q, Eigen::EigenvaluesOnly)
                                    .eigenvalues()
                                    .minCoeff();
      t.fail("Q", "expected a positive definite matrix (Cholesky factorization), got a failed factorization "
                  "(smallest eigenvalue " + format_number(lambda_min) + ")");
    }
    synthesis.Q = Q;
  }
  if (t.has("objective")) {
    const std::string objective = t.string("objective");
    if (objective == "margin") {
      synthesis.objective = SynthesisObjective::kMargin;
    } else if (objective == "leak") {
      synthesis.objective = SynthesisObjective::kLeak;
    } else {
      t.fail("objective", "expected \"margin\" or \"leak\", got \"" + objective + "\"");
    }
  }
  if (t.has("certificate")) {
    const std::string certificate = t.string("certificate");
    if (certificate == "paper") {
      synthesis.certificate = SynthesisCertificate::kPaper;
    } else if (certificate == "realizable") {
      synthesis.certificate = SynthesisCertificate::kRealizable;
    } else if (certificate == "both") {
      synthesis.certificate = SynthesisCertificate::kBoth;
    } else {
      t.fail("certificate", "expected \"paper\", \"realizable\" or \"both\", got \"" + certificate + "\"");
    }
  }
  if (t.has("min_margin")) synthesis.min_margin = positive(t, "min_margin");
  if (t.has("dead_reckoning")) synthesis.dead_reckoning = read_dead_reckoning(t, kind, static_cast<int>(n));
  // Keys that would be silently ignored are errors (docs/synth.md, "Objectives", "Dead reckoning").
  // Under "paper" and "both" dead-reckoning gains are fixed; under "realizable" the rows not listed
  // are searched, and the leak objective applies to them.
  if (t.has("dead_reckoning") && synthesis.objective == SynthesisObjective::kLeak &&
      synthesis.certificate != SynthesisCertificate::kRealizable) {
    t.fail("dead_reckoning", "expected no objective = \"leak\" with it (dead-reckoning gains are fixed, there is no "
                             "leak to minimize) unless certificate = \"realizable\", got objective = \"leak\"");
  }
  // Under "realizable" min_margin is a Theorem R margin 1 - rate, and every rate is above 0.
  if (t.has("min_margin") && synthesis.certificate == SynthesisCertificate::kRealizable &&
      !(*synthesis.min_margin < 1)) {
    t.fail("min_margin", "expected < 1 under certificate \"realizable\" (a Theorem R margin 1 - rate), got " +
                             format_number(*synthesis.min_margin));
  }
  if (t.has("min_margin") && synthesis.objective != SynthesisObjective::kLeak) {
    t.fail("min_margin", "expected only with objective = \"leak\" (the certified margin the leak search keeps), got "
                         "objective = \"margin\"");
  }
}

// [linear] A: generic n x n (required); car_like I_3 (optional).
void read_linear_table(const toml::table& root, const std::string& file, Model& model) {
  const bool car_like = model.kind == ModelKind::kCarLike;
  if (root.contains("linear")) {
    const TableReader linear(*root.get("linear")->as_table(), file, "linear");
    linear.allow_only({"A"});
    if (car_like && !linear.has("A")) {
      model.A = Eigen::MatrixXd::Identity(3, 3);
    } else {
      model.A = linear.matrix("A");
      if (model.A.rows() != model.A.cols()) {
        linear.fail("A", "expected a square n x n matrix, got " + shape(model.A));
      }
      if (car_like && (model.A.rows() != 3 || model.A != Eigen::MatrixXd::Identity(3, 3))) {
        linear.fail("A", "expected the 3 x 3 identity for kind = \"car_like\" ((4)-(6): A = I_3), got " +
                             shape(model.A) + (model.A.rows() == 3 ? " not the identity" : ""));
      }
    }
  } else if (car_like) {
    model.A = Eigen::MatrixXd::Identity(3, 3);
  } else {
    required_table(root, file, "linear", " with A (required for kind = \"generic\")");
  }
}

// sensors.A_f: -A_f Hurwitz, and the discrete filter (9) it drives stable at model.dt.
void require_stable_filter(const TableReader& sensors, const Model& model) {
  const Eigen::Index m = model.A_f.rows();
  const Eigen::VectorXcd eig = Eigen::EigenSolver<Eigen::MatrixXd>(model.A_f, false).eigenvalues();
  Eigen::Index worst = 0;
  for (Eigen::Index i = 1; i < eig.size(); ++i) {
    if (eig(i).real() < eig(worst).real()) worst = i;
  }
  if (!(eig(worst).real() > 0)) {
    sensors.fail("A_f", "expected -A_f Hurwitz (every eigenvalue of A_f with real part > 0), got eigenvalue " +
                            format_complex(eig(worst)));
  }
  // The filter (9) runs in discrete time: w_{k+1} = (I - dt A_f) w_k + ..., stable only when every
  // eigenvalue of I - dt A_f lies inside the unit circle (-A_f Hurwitz alone allows dt A_f = 3 I).
  const Eigen::MatrixXd filter = Eigen::MatrixXd::Identity(m, m) - model.dt * model.A_f;
  const Eigen::VectorXcd filter_eig = Eigen::EigenSolver<Eigen::MatrixXd>(filter, false).eigenvalues();
  Eigen::Index largest = 0;
  for (Eigen::Index i = 1; i < filter_eig.size(); ++i) {
    if (std::abs(filter_eig(i)) > std::abs(filter_eig(largest))) largest = i;
  }
  if (!(std::abs(filter_eig(largest)) < 1)) {
    sensors.fail("A_f", "expected every eigenvalue of I - dt A_f inside the unit circle (the discrete filter (9) "
                        "is stable), got eigenvalue " + format_complex(filter_eig(largest)) + " with dt = " +
                        format_number(model.dt));
  }
}

// [sensors] sample_period (optional): one period per output channel, in seconds, each a positive
// integer multiple of dt (to a relative 1e-9, so that 0.2 / 0.05 passes); stored in steps.
void read_sample_period(const TableReader& sensors, Model& model) {
  const Eigen::Index m = model.C.rows();
  model.sample_period_steps.assign(static_cast<std::size_t>(m), 1);
  if (!sensors.has("sample_period")) return;
  const Eigen::VectorXd period = sensors.vector("sample_period");
  if (period.size() != m) {
    sensors.fail("sample_period", "expected " + std::to_string(m) + " periods [s] (one per row of sensors.C), got " +
                                      std::to_string(period.size()));
  }
  for (Eigen::Index j = 0; j < m; ++j) {
    const std::optional<int> whole = detail::whole_steps(period(j), model.dt, 1e6);
    if (!(period(j) > 0) || !whole || *whole < 1) {
      sensors.fail("sample_period", "expected every period a positive integer multiple of model.dt = " +
                                        format_number(model.dt) + " s (at most 1e6 steps), got " +
                                        format_number(period(j)) + " for channel " + std::to_string(j + 1));
    }
    model.sample_period_steps[static_cast<std::size_t>(j)] = *whole;
  }
}

// [sensors] C (m x n), Phi (m x q), A_f (m x m), -A_f Hurwitz; n from [linear] A.
void read_sensors_table(const TableReader& sensors, Model& model) {
  const Eigen::Index n = model.A.rows();
  const std::string n_source =
      model.kind == ModelKind::kCarLike ? "n = 3 for car_like" : "n = " + std::to_string(n) + " from linear.A";
  sensors.allow_only({"C", "Phi", "A_f", "sample_period"});
  model.C = sensors.matrix("C");
  if (model.C.cols() != n) {
    sensors.fail("C", "expected " + std::to_string(n) + " columns (" + n_source + "), got " + shape(model.C));
  }
  const Eigen::Index m = model.C.rows();
  model.Phi = sensors.matrix("Phi");
  if (model.Phi.rows() != m) {
    sensors.fail("Phi", "expected " + std::to_string(m) + " rows (m = " + std::to_string(m) +
                            ", the rows of sensors.C), got " + shape(model.Phi));
  }
  model.A_f = sensors.matrix("A_f");
  if (model.A_f.rows() != m || model.A_f.cols() != m) {
    sensors.fail("A_f", "expected " + std::to_string(m) + " x " + std::to_string(m) + " (m = " +
                            std::to_string(m) + ", the rows of sensors.C), got " + shape(model.A_f));
  }
  require_stable_filter(sensors, model);
  read_sample_period(sensors, model);
}

// [assumption3] rho, beta, eta: numbers, or "auto" where f is known (car_like).
void read_assumption3_table(const TableReader& a3, ModelKind kind, Assumption3Section& assumption3) {
  a3.allow_only({"rho", "beta", "eta"});
  auto read = [&](std::string_view key) -> std::optional<double> {
    if (kind == ModelKind::kCarLike) return a3.number_or_keyword(key, "auto");
    const toml::node& node = a3.require(key);
    if (node.is_string()) {
      a3.fail(key, "expected a finite number (\"auto\" needs a known f, only kind = \"car_like\"), got " +
                       detail::type_name(node));
    }
    return a3.number(key);
  };
  assumption3.rho = read("rho");
  assumption3.beta = read("beta");
  assumption3.eta = read("eta");
}

// [lmi] epsilon1, epsilon2 >= 0, nu > 0, or "search".
void read_lmi_table(const TableReader& lmi, LmiSection& section) {
  lmi.allow_only({"epsilon1", "epsilon2", "nu"});
  auto read = [&](std::string_view key, bool strictly_positive) -> std::optional<double> {
    auto value = lmi.number_or_keyword(key, "search");
    if (value && (strictly_positive ? !(*value > 0) : !(*value >= 0))) {
      lmi.fail(key, std::string("expected a number ") + (strictly_positive ? "> 0" : ">= 0") +
                        " or \"search\", got " + format_number(*value));
    }
    return value;
  };
  section.epsilon1 = read("epsilon1", false);
  section.epsilon2 = read("epsilon2", false);
  section.nu = read("nu", true);
}

// The optional tables [alarm], [envelope], [synthesis], [verify].
void read_optional_tables(const toml::table& root, const std::string& file, Model& model) {
  if (root.contains("alarm")) {
    read_alarm_table(TableReader(*root.get("alarm")->as_table(), file, "alarm"), model.alarm);
  }
  if (root.contains("envelope")) {
    const TableReader envelope(*root.get("envelope")->as_table(), file, "envelope");
    envelope.allow_only({"max_state_error"});
    if (envelope.has("max_state_error")) {
      model.envelope.max_state_error = positive(envelope, "max_state_error", " [m or rad]");
    }
  }
  if (root.contains("synthesis")) {
    read_synthesis_table(TableReader(*root.get("synthesis")->as_table(), file, "synthesis"), model.kind, model.n(),
                         model.p(), model.synthesis);
  }
  if (root.contains("verify")) {
    const TableReader verify(*root.get("verify")->as_table(), file, "verify");
    verify.allow_only({"leak_bound"});
    if (verify.has("leak_bound")) model.verify.leak_bound = positive(verify, "leak_bound", " (fraction of a unit step attack)");
  }
}

}  // namespace

Model parse_model(std::string_view toml_text, const std::string& file_label) {
  const std::string& file = file_label;
  const toml::table root = detail::parse_toml(toml_text, file);
  detail::allow_tables(root, file,
                       {"model", "vehicle", "linear", "sensors", "assumption3", "lmi", "alarm", "envelope",
                        "synthesis", "verify"});

  Model model;
  model.source_sha256 = common::sha256_hex(toml_text);

  read_model_table(required_table(root, file, "model", ""), model);
  // [vehicle]: required for car_like, optional for generic (then used only by tools that drive it).
  if (root.contains("vehicle")) {
    read_vehicle_table(TableReader(*root.get("vehicle")->as_table(), file, "vehicle"), model);
  } else if (model.kind == ModelKind::kCarLike) {
    required_table(root, file, "vehicle", " (required for kind = \"car_like\")");
  }
  read_linear_table(root, file, model);
  read_sensors_table(required_table(root, file, "sensors", ""), model);
  read_assumption3_table(required_table(root, file, "assumption3", ""), model.kind, model.assumption3);
  read_lmi_table(required_table(root, file, "lmi", ""), model.lmi);
  read_optional_tables(root, file, model);
  return model;
}

Model load_model(const std::filesystem::path& file) {
  const std::string bytes = common::read_input_file(file);
  Model model = parse_model(bytes, file.string());
  model.source = file;
  return model;
}

}  // namespace spoofguard::models
