// Scenario files (docs/scenarios.md): strict parsing, path expansion, attack profiles.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "spoofguard/common/math_constants.hpp"
#include "spoofguard/common/error.hpp"
#include "spoofguard/common/input_file.hpp"
#include "spoofguard/models/scenario.hpp"
#include "toml_reader.hpp"
#include "whole_steps.hpp"

namespace spoofguard::models {

namespace {

using detail::format_number;
using detail::TableReader;

using common::kPi;
constexpr double kDefaultSpacing = 0.5;  // [m]

// C1 smoothstep on [0, 1]: value and rate continuous at both ends.
double smoothstep(double s) {
  if (s <= 0) return 0;
  if (s >= 1) return 1;
  return s * s * (3.0 - 2.0 * s);
}

using detail::resolve_relative;

std::filesystem::path existing_file(const TableReader& t, std::string_view key, const std::filesystem::path& base) {
  const std::string value = t.string(key);
  if (value.empty()) t.fail(key, "expected a file name, got an empty string");
  const std::filesystem::path file = resolve_relative(base, value);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    t.fail(key, "expected an existing file (relative to the scenario file), got \"" + value + "\" -> " +
                    file.string() + " which does not exist");
  }
  return file;
}

bool is_scenario_name(const std::string& name) {
  if (name.empty()) return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
  });
}

double positive_number(const TableReader& t, std::string_view key, const std::string& unit = "") {
  const double value = t.number(key);
  if (!(value > 0)) t.fail(key, "expected a number > 0" + unit + ", got " + format_number(value));
  return value;
}

double non_negative(const TableReader& t, std::string_view key, const std::string& unit = "") {
  const double value = t.number(key);
  if (!(value >= 0)) t.fail(key, "expected a number >= 0" + unit + ", got " + format_number(value));
  return value;
}

Eigen::VectorXd sized_vector(const TableReader& t, std::string_view key, Eigen::Index size,
                             const std::string& what) {
  Eigen::VectorXd v = t.vector(key);
  if (v.size() != size) {
    t.fail(key, "expected " + std::to_string(size) + " entries (" + what + "), got " + std::to_string(v.size()));
  }
  return v;
}

// Appends points from `from` (exclusive) to `to` (inclusive) with spacing <= `spacing`.
void append_straight(std::vector<Eigen::Vector2d>& pts, const Eigen::Vector2d& to, double spacing) {
  const Eigen::Vector2d from = pts.back();
  const double length = (to - from).norm();
  const int pieces = std::max(1, static_cast<int>(std::ceil(length / spacing - 1e-9)));
  for (int i = 1; i <= pieces; ++i) {
    pts.push_back(from + (to - from) * (static_cast<double>(i) / pieces));
  }
}

// ---- path ------------------------------------------------------------------------------------

// Waypoints given: straight pieces between them, at the path spacing when one is given.
void read_waypoints(const TableReader& t, bool has_spacing, double spacing, std::vector<Eigen::Vector2d>& pts) {
  if (t.has("start")) t.fail("start", "expected no start with waypoints (the first waypoint is the start)");
  if (t.has("heading_deg")) t.fail("heading_deg", "expected no heading_deg with waypoints");
  const Eigen::MatrixXd w = t.matrix("waypoints");
  if (w.cols() != 2) t.fail("waypoints", "expected [[x, y], ...] (2 columns), got " + std::to_string(w.cols()) + " columns");
  if (w.rows() < 2) t.fail("waypoints", "expected at least 2 waypoints, got " + std::to_string(w.rows()));
  pts.emplace_back(w(0, 0), w(0, 1));
  for (Eigen::Index i = 1; i < w.rows(); ++i) {
    const Eigen::Vector2d next(w(i, 0), w(i, 1));
    if ((next - pts.back()).norm() <= 1e-9) {
      t.fail("waypoints", "expected distinct consecutive waypoints, got waypoint " + std::to_string(i + 1) +
                              " equal to the one before");
    }
    if (has_spacing) {
      append_straight(pts, next, spacing);
    } else {
      pts.push_back(next);
    }
  }
}

// One [[segment]] of kind "arc": points on the circle of `radius` turning left or right from
// `heading`, which it advances by the angle.
void append_arc(const TableReader& seg, double spacing, double& heading, std::vector<Eigen::Vector2d>& pts) {
  seg.allow_only({"kind", "radius", "angle_deg", "turn"});
  const double radius = positive_number(seg, "radius", " [m]");
  const double angle_deg = positive_number(seg, "angle_deg", " [degrees]");
  if (angle_deg > 360.0) seg.fail("angle_deg", "expected at most 360 degrees, got " + format_number(angle_deg));
  const std::string turn = seg.string("turn");
  double sign = 0;
  if (turn == "left") {
    sign = 1;
  } else if (turn == "right") {
    sign = -1;
  } else {
    seg.fail("turn", "expected \"left\" or \"right\", got \"" + turn + "\"");
  }
  const double angle = angle_deg * kPi / 180.0;
  const Eigen::Vector2d start = pts.back();
  const Eigen::Vector2d center = start + sign * radius * Eigen::Vector2d(-std::sin(heading), std::cos(heading));
  const int pieces = std::max(1, static_cast<int>(std::ceil(radius * angle / spacing - 1e-9)));
  for (int k = 1; k <= pieces; ++k) {
    const double h = heading + sign * angle * k / pieces;
    pts.push_back(center + sign * radius * Eigen::Vector2d(std::sin(h), -std::cos(h)));
  }
  heading += sign * angle;
}

// Segments given: straight pieces and arcs from `start` at `heading_deg`, at the path spacing.
void read_segments(const TableReader& t, double spacing, std::vector<Eigen::Vector2d>& pts) {
  Eigen::Vector2d position(0, 0);
  if (t.has("start")) {
    const Eigen::VectorXd s = sized_vector(t, "start", 2, "[x, y] in m");
    position = s;
  }
  double heading = t.has("heading_deg") ? t.number("heading_deg") * kPi / 180.0 : 0.0;
  const toml::node& node = t.require("segment");
  const auto* segments = node.as_array();
  if (segments == nullptr || segments->empty() || !segments->is_array_of_tables()) {
    t.fail("segment", "expected a non-empty array of tables [[" + t.key_name("segment") + "]], got " +
                          detail::type_name(node));
  }
  pts.push_back(position);
  for (std::size_t i = 0; i < segments->size(); ++i) {
    const TableReader seg(*(*segments)[i].as_table(), t.file(), t.key_name("segment") + "[" + std::to_string(i) + "]");
    const std::string kind = seg.string("kind");
    if (kind == "straight") {
      seg.allow_only({"kind", "length"});
      const double length = positive_number(seg, "length", " [m]");
      const Eigen::Vector2d to = pts.back() + length * Eigen::Vector2d(std::cos(heading), std::sin(heading));
      append_straight(pts, to, spacing);
    } else if (kind == "arc") {
      append_arc(seg, spacing, heading, pts);
    } else {
      seg.fail("kind", "expected \"straight\" or \"arc\", got \"" + kind + "\"");
    }
  }
}

// closed = true: the last point is not the first again (the runtime closes last -> first itself);
// a gap is closed with a straight chord at the path spacing.
void close_path(const TableReader& t, double spacing, std::vector<Eigen::Vector2d>& pts) {
  double scale = 1.0;
  for (const auto& p : pts) scale = std::max(scale, p.cwiseAbs().maxCoeff());
  if ((pts.back() - pts.front()).norm() <= 1e-6 * scale) {
    pts.pop_back();  // the runtime closes last -> first itself
  } else {
    // Close the gap with a straight chord at the path spacing (last point before the start).
    const Eigen::Vector2d first = pts.front();
    append_straight(pts, first, spacing);
    pts.pop_back();
  }
  if (pts.size() < 3) t.fail("closed", "expected a closed path with at least 3 distinct points, got " + std::to_string(pts.size()));
}

void read_path_table(const TableReader& t, PathSpec& path) {
  t.allow_only({"closed", "spacing", "start", "heading_deg", "segment", "waypoints"});
  path.closed = t.has("closed") ? t.boolean("closed") : false;
  const bool has_spacing = t.has("spacing");
  const double spacing = has_spacing ? positive_number(t, "spacing", " [m]") : kDefaultSpacing;
  const bool has_segments = t.has("segment");
  const bool has_waypoints = t.has("waypoints");
  if (has_segments == has_waypoints) {
    t.fail(has_waypoints ? "waypoints" : "segment",
           "expected exactly one of [[" + t.key_name("segment") + "]] or " + t.key_name("waypoints") +
               ", got " + (has_segments ? "both" : "neither"));
  }
  path.waypoints.clear();
  if (has_waypoints) {
    read_waypoints(t, has_spacing, spacing, path.waypoints);
  } else {
    read_segments(t, spacing, path.waypoints);
  }
  if (path.closed) close_path(t, spacing, path.waypoints);
}

// ---- attack ----------------------------------------------------------------------------------

AttackComponent read_component(const TableReader& c) {
  AttackComponent out;
  const std::string kind = c.string("kind");
  if (kind == "ramp") {
    c.allow_only({"kind", "start", "duration", "amplitude"});
    out.kind = AttackComponent::Kind::kRamp;
    out.duration = positive_number(c, "duration", " [s] (use kind = \"step\" for an abrupt change)");
  } else if (kind == "sine") {
    c.allow_only({"kind", "start", "amplitude", "period", "fade_in"});
    out.kind = AttackComponent::Kind::kSine;
    out.period = positive_number(c, "period", " [s]");
    out.fade_in = c.has("fade_in") ? non_negative(c, "fade_in", " [s]") : 0.0;
  } else if (kind == "step") {
    c.allow_only({"kind", "start", "amplitude"});
    out.kind = AttackComponent::Kind::kStep;
  } else if (kind == "drift") {
    c.allow_only({"kind", "start", "rate"});
    out.kind = AttackComponent::Kind::kDrift;
    out.rate = c.number("rate");
  } else {
    c.fail("kind", "expected \"ramp\", \"sine\", \"step\" or \"drift\", got \"" + kind + "\"");
  }
  out.start = non_negative(c, "start", " [s]");
  if (out.kind != AttackComponent::Kind::kDrift) out.amplitude = c.number("amplitude");
  return out;
}

std::vector<AttackChannel> read_attack_table(const TableReader& t, int q, double& replay_start) {
  t.allow_only({"channel", "replay_start"});
  if (t.has("replay_start")) replay_start = non_negative(t, "replay_start", " [s]");
  std::vector<AttackChannel> out(static_cast<std::size_t>(q));
  if (t.has("replay_start") && !t.has("channel")) return out;  // a replay alone needs no channel tables
  const toml::node& node = t.require("channel");
  const auto* channels = node.as_array();
  if (channels == nullptr || !channels->is_array_of_tables()) {
    t.fail("channel", "expected an array of tables [[attack.channel]], got " + detail::type_name(node));
  }
  if (static_cast<int>(channels->size()) != q) {
    t.fail("channel", "expected " + std::to_string(q) + " [[attack.channel]] tables (q = " + std::to_string(q) +
                          ", the columns of the model's sensors.Phi), got " + std::to_string(channels->size()));
  }
  for (std::size_t j = 0; j < channels->size(); ++j) {
    const TableReader ch(*(*channels)[j].as_table(), t.file(), "attack.channel[" + std::to_string(j) + "]");
    ch.allow_only({"components", "description"});
    if (ch.has("description")) (void)ch.string("description");
    if (!ch.has("components")) continue;  // an unattacked channel
    const toml::node& cnode = ch.require("components");
    const auto* comps = cnode.as_array();
    if (comps == nullptr) ch.fail("components", "expected an array of inline tables {kind = ..., ...}, got " + detail::type_name(cnode));
    for (std::size_t i = 0; i < comps->size(); ++i) {
      const auto* table = (*comps)[i].as_table();
      const std::string key = ch.key_name("components") + "[" + std::to_string(i) + "]";
      if (table == nullptr) {
        throw common::InputError(t.file(), key, "expected an inline table {kind = ..., ...}, got " + detail::type_name((*comps)[i]));
      }
      out[j].components.push_back(read_component(TableReader(*table, t.file(), key)));
    }
  }
  return out;
}

// ---- the tables of a scenario file -------------------------------------------------------------

// [scenario]: name, the model (loaded) and gains files, duration, feedback, attack update.
void read_scenario_table(const TableReader& s, const std::filesystem::path& file, Scenario& sc) {
  s.allow_only({"name", "description", "model", "gains", "duration", "feedback", "attack_update"});
  sc.name = s.string("name");
  if (!is_scenario_name(sc.name)) {
    s.fail("name", "expected a name of letters, digits, '_' and '-', got \"" + sc.name + "\"");
  }
  if (s.has("description")) (void)s.string("description");
  sc.model_file = existing_file(s, "model", file);
  sc.model = load_model(sc.model_file);
  if (s.has("gains")) sc.gains_file = existing_file(s, "gains", file);
  sc.duration = positive_number(s, "duration", " [s]");
  if (sc.duration < sc.model.dt) {
    s.fail("duration", "expected at least one sample time (model.dt = " + format_number(sc.model.dt) +
                           " s), got " + format_number(sc.duration));
  }
  // The simulator keeps the whole trajectory in memory (24 columns of doubles per step).
  constexpr double kMaxSteps = 1e7;
  if (sc.duration / sc.model.dt > kMaxSteps) {
    s.fail("duration", "expected at most 1e7 steps (duration / model.dt), got " +
                           format_number(sc.duration / sc.model.dt) + " steps");
  }
  const std::string feedback = s.string("feedback");
  if (feedback == "observer") {
    sc.feedback = Feedback::kObserver;
  } else if (feedback == "measurement") {
    sc.feedback = Feedback::kMeasurement;
  } else {
    s.fail("feedback", "expected \"observer\" or \"measurement\", got \"" + feedback + "\"");
  }
  if (s.has("attack_update")) {
    const std::string update = s.string("attack_update");
    if (update == "realizable") {
      sc.attack_update = AttackUpdate::kRealizable;
    } else if (update == "oracle") {
      sc.attack_update = AttackUpdate::kOracle;
    } else {
      s.fail("attack_update", "expected \"realizable\" or \"oracle\", got \"" + update + "\"");
    }
  }
}

// [plant]: integration, substeps, initial state, the plant's own wheelbase.
void read_plant_table(const TableReader& p, Scenario& sc) {
  const Model& model = sc.model;
  const Eigen::Index n = model.n();
  p.allow_only({"integration", "substeps", "initial_state", "wheelbase"});
  if (p.has("integration")) {
    const std::string integration = p.string("integration");
    if (integration == "discrete") {
      sc.integration = Integration::kDiscrete;
    } else if (integration == "rk4") {
      sc.integration = Integration::kRk4;
      if (model.kind != ModelKind::kCarLike) {
        p.fail("integration", "expected \"discrete\" for a generic model (no continuous model to integrate), got \"rk4\"");
      }
    } else {
      p.fail("integration", "expected \"discrete\" or \"rk4\", got \"" + integration + "\"");
    }
  }
  if (p.has("substeps")) {
    const std::int64_t substeps = p.integer("substeps");
    if (substeps < 1 || substeps > 100000) {
      p.fail("substeps", "expected an integer in [1, 100000], got " + std::to_string(substeps));
    }
    sc.rk4_substeps = static_cast<int>(substeps);
  }
  sc.initial_state = sized_vector(p, "initial_state", n, "n = " + std::to_string(n) + " states of the model");
  sc.plant_wheelbase = model.vehicle.wheelbase;
  if (p.has("wheelbase")) {
    if (model.kind != ModelKind::kCarLike) {
      p.fail("wheelbase", "expected no wheelbase for a generic model (it has no vehicle), got one");
    }
    sc.plant_wheelbase = positive_number(p, "wheelbase", " [m]");
  }
}

// [observer]: the prior and the initial estimate error (default: the initial state, zero).
void read_observer_table(const TableReader& o, Scenario& sc) {
  const Eigen::Index n = sc.model.n();
  o.allow_only({"initial_prior", "initial_estimate_error"});
  if (o.has("initial_prior")) {
    sc.initial_prior = sized_vector(o, "initial_prior", n, "n = " + std::to_string(n) + " states of the model");
  }
  if (o.has("initial_estimate_error")) {
    sc.initial_estimate_error =
        sized_vector(o, "initial_estimate_error", n, "n = " + std::to_string(n) + " states of the model");
  }
}

// Whole steps of dt in `seconds` of entry `index` of `key`, or the one-line error.
int steps_of(const TableReader& z, std::string_view key, double seconds, Eigen::Index index, double dt) {
  const std::optional<int> whole = detail::whole_steps(seconds, dt, 1e7);
  if (!whole) {
    z.fail(key, "expected a multiple of model.dt = " + format_number(dt) + " s, got " + format_number(seconds) +
                    " at index " + std::to_string(index));
  }
  return *whole;
}

// [noise] sample_period, sample_phase, channel_dropout_rate, channel_dropout_burst: one entry per output.
void read_channel_sampling(const TableReader& z, Scenario& sc) {
  const Eigen::Index m = sc.model.m();
  const std::string outputs = "m = " + std::to_string(m) + " outputs of the model";
  sc.channels.assign(static_cast<std::size_t>(m), ChannelSampling{});
  auto channel = [&sc](Eigen::Index i) -> ChannelSampling& { return sc.channels[static_cast<std::size_t>(i)]; };
  if (z.has("sample_period")) {
    const Eigen::VectorXd period = sized_vector(z, "sample_period", m, outputs);
    for (Eigen::Index i = 0; i < m; ++i) {
      if (!(period(i) > 0)) {
        z.fail("sample_period", "expected periods > 0 [s], got " + format_number(period(i)) + " at index " + std::to_string(i));
      }
      channel(i).period_steps = steps_of(z, "sample_period", period(i), i, sc.model.dt);
      // A period far below dt rounds to 0 steps; channel_due divides by it.
      if (channel(i).period_steps < 1) {
        z.fail("sample_period", "expected a positive multiple of model.dt = " + format_number(sc.model.dt) + " s, got " +
                                    format_number(period(i)) + " at index " + std::to_string(i));
      }
    }
  } else {
    // Without the key the sensors run at the rates the model file declares ([sensors]
    // sample_period), the pattern its certificate covers.
    const std::vector<int> declared = sc.model.channel_periods();
    for (Eigen::Index i = 0; i < m; ++i) channel(i).period_steps = declared[static_cast<std::size_t>(i)];
  }
  if (z.has("sample_phase")) {
    const Eigen::VectorXd phase = sized_vector(z, "sample_phase", m, outputs);
    for (Eigen::Index i = 0; i < m; ++i) {
      const int steps = phase(i) >= 0 ? steps_of(z, "sample_phase", phase(i), i, sc.model.dt) : -1;
      if (steps < 0 || steps >= channel(i).period_steps) {
        z.fail("sample_phase", "expected a phase in [0, sample_period) [s], got " + format_number(phase(i)) +
                                   " at index " + std::to_string(i));
      }
      channel(i).phase_steps = steps;
    }
  }
  if (z.has("channel_dropout_rate")) {
    const Eigen::VectorXd rate = sized_vector(z, "channel_dropout_rate", m, outputs);
    for (Eigen::Index i = 0; i < m; ++i) {
      if (!(rate(i) >= 0 && rate(i) <= 1)) {
        z.fail("channel_dropout_rate", "expected probabilities per step in [0, 1], got " + format_number(rate(i)) +
                                           " at index " + std::to_string(i));
      }
      channel(i).dropouts.rate = rate(i);
    }
  }
  if (z.has("channel_dropout_burst")) {
    const Eigen::VectorXd burst = sized_vector(z, "channel_dropout_burst", m, outputs);
    for (Eigen::Index i = 0; i < m; ++i) {
      if (!(burst(i) >= 1 && burst(i) <= 1000000 && burst(i) == std::floor(burst(i)))) {
        z.fail("channel_dropout_burst", "expected integers in [1, 1000000] steps, got " + format_number(burst(i)) +
                                            " at index " + std::to_string(i));
      }
      channel(i).dropouts.burst_steps = static_cast<int>(burst(i));
    }
  }
}

// [noise]: measurement noise per output, its seed, dropouts (all outputs, and per channel), the
// sample period of each channel.
void read_noise_table(const TableReader& z, Scenario& sc) {
  const Eigen::Index m = sc.model.m();
  z.allow_only({"std", "seed", "dropout_rate", "dropout_burst", "sample_period", "sample_phase",
                "channel_dropout_rate", "channel_dropout_burst"});
  read_channel_sampling(z, sc);
  if (z.has("std")) {
    sc.noise_std = sized_vector(z, "std", m, "m = " + std::to_string(m) + " outputs of the model");
    for (Eigen::Index i = 0; i < m; ++i) {
      if (sc.noise_std(i) < 0) {
        z.fail("std", "expected standard deviations >= 0, got " + format_number(sc.noise_std(i)) +
                          " at index " + std::to_string(i));
      }
    }
  }
  if (z.has("seed")) {
    const std::int64_t seed = z.integer("seed");
    if (seed < 0) z.fail("seed", "expected an integer >= 0, got " + std::to_string(seed));
    sc.noise_seed = static_cast<std::uint64_t>(seed);
  }
  if (z.has("dropout_rate")) {
    sc.dropouts.rate = z.number("dropout_rate");
    if (!(sc.dropouts.rate >= 0 && sc.dropouts.rate <= 1)) {
      z.fail("dropout_rate", "expected a probability per step in [0, 1], got " + format_number(sc.dropouts.rate));
    }
  }
  if (z.has("dropout_burst")) {
    const std::int64_t burst = z.integer("dropout_burst");
    if (burst < 1 || burst > 1000000) z.fail("dropout_burst", "expected an integer in [1, 1000000] steps, got " + std::to_string(burst));
    sc.dropouts.burst_steps = static_cast<int>(burst);
  }
}

// [odometry]: what the observer is told the inputs were.
void read_odometry_table(const TableReader& o, Scenario& sc) {
  o.allow_only({"speed_scale_error", "speed_noise_std", "steering_bias", "steering_noise_std"});
  if (sc.model.kind != ModelKind::kCarLike) {
    throw common::InputError(o.file(), "odometry", "expected no [odometry] for a generic model (it has no inputs v, delta)");
  }
  if (o.has("speed_scale_error")) {
    sc.odometry.speed_scale_error = o.number("speed_scale_error");
    if (!(sc.odometry.speed_scale_error > -1 && sc.odometry.speed_scale_error < 1)) {
      o.fail("speed_scale_error", "expected a fraction in (-1, 1) (0.01 = 1 % high), got " +
                                      format_number(sc.odometry.speed_scale_error));
    }
  }
  if (o.has("speed_noise_std")) sc.odometry.speed_noise_std = non_negative(o, "speed_noise_std", " [m/s]");
  if (o.has("steering_bias")) sc.odometry.steering_bias = o.number("steering_bias");
  if (o.has("steering_noise_std")) sc.odometry.steering_noise_std = non_negative(o, "steering_noise_std", " [rad]");
}

// [path]: inline, or `file = "..."` naming a path file whose only table is [path].
void read_path_section(const TableReader& p, const std::filesystem::path& file, PathSpec& path) {
  if (!p.has("file")) {
    read_path_table(p, path);
    return;
  }
  p.allow_only({"file"});
  const std::filesystem::path path_file = existing_file(p, "file", file);
  const std::string path_label = path_file.string();
  const toml::table path_root = detail::parse_toml(common::read_input_file(path_file), path_label);
  detail::allow_tables(path_root, path_label, {"path"});
  const toml::node* node = path_root.get("path");
  if (node == nullptr) throw common::InputError(path_label, "path", "expected a table [path], got a missing table");
  const TableReader inner(*node->as_table(), path_label, "path");
  if (inner.has("file")) inner.fail("file", "expected the path itself (a path file cannot name another), got file");
  read_path_table(inner, path);
}

}  // namespace

double Scenario::attack_onset() const {
  double onset = replay_start;
  for (const auto& channel : attack) {
    for (const auto& c : channel.components) {
      if (c.amplitude != 0 || c.rate != 0) onset = std::min(onset, c.start);
    }
  }
  return onset;
}

bool Scenario::channel_due(Eigen::Index channel, int step) const {
  if (step == 0 || channels.empty()) return true;
  const ChannelSampling& c = channels.at(static_cast<std::size_t>(channel));
  return step % c.period_steps == c.phase_steps;
}

Eigen::VectorXd Scenario::attack_at(double t) const {
  Eigen::VectorXd theta = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(attack.size()));
  for (std::size_t j = 0; j < attack.size(); ++j) {
    double value = 0;
    for (const auto& c : attack[j].components) {
      if (t < c.start) continue;
      const double s = t - c.start;
      switch (c.kind) {
        case AttackComponent::Kind::kRamp:
          value += c.amplitude * smoothstep(s / c.duration);
          break;
        case AttackComponent::Kind::kSine: {
          const double fade = c.fade_in > 0 ? smoothstep(s / c.fade_in) : 1.0;
          value += c.amplitude * fade * std::sin(2.0 * kPi * s / c.period);
          break;
        }
        case AttackComponent::Kind::kStep:
          value += c.amplitude;
          break;
        case AttackComponent::Kind::kDrift:
          value += c.rate * s;
          break;
      }
    }
    theta(static_cast<Eigen::Index>(j)) = value;
  }
  return theta;
}

Scenario load_scenario(const std::filesystem::path& file) {
  const std::string label = file.string();
  const toml::table root = detail::parse_toml(common::read_input_file(file), label);
  detail::allow_tables(root, label, {"scenario", "plant", "observer", "noise", "odometry", "path", "attack"});
  auto table = [&](std::string_view name) -> const toml::table* {
    const toml::node* node = root.get(name);
    return node == nullptr ? nullptr : node->as_table();
  };
  auto required = [&](std::string_view name) {
    const toml::table* t = table(name);
    if (t == nullptr) {
      throw common::InputError(label, std::string(name), "expected a table [" + std::string(name) + "], got a missing table");
    }
    return TableReader(*t, label, std::string(name));
  };

  Scenario sc;
  sc.source = file;
  read_scenario_table(required("scenario"), file, sc);
  read_plant_table(required("plant"), sc);
  // [observer]
  sc.initial_prior = sc.initial_state;  // the scheme needs a known initial state (docs/math.md 4.5)
  sc.initial_estimate_error = Eigen::VectorXd::Zero(sc.model.n());
  if (const toml::table* t = table("observer")) read_observer_table(TableReader(*t, label, "observer"), sc);
  // [noise]
  sc.noise_std = Eigen::VectorXd::Zero(sc.model.m());
  if (const toml::table* t = table("noise")) read_noise_table(TableReader(*t, label, "noise"), sc);
  if (const toml::table* t = table("odometry")) read_odometry_table(TableReader(*t, label, "odometry"), sc);
  read_path_section(required("path"), file, sc.path);
  // [attack]: q channels, or none (no attack).
  sc.attack.assign(static_cast<std::size_t>(sc.model.q()), AttackChannel{});
  if (const toml::table* t = table("attack")) {
    sc.attack = read_attack_table(TableReader(*t, label, "attack"), sc.model.q(), sc.replay_start);
  }
  return sc;
}

}  // namespace spoofguard::models
