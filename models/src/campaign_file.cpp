// Campaign files (docs/robustness.md): strict parsing, like scenario and model files.
#include <cmath>
#include <string>

#include "spoofguard/models/campaign.hpp"
#include "spoofguard/common/error.hpp"
#include "spoofguard/common/input_file.hpp"
#include "spoofguard/common/sha256.hpp"
#include "toml_reader.hpp"

namespace spoofguard::models {

namespace {

using detail::format_number;
using detail::TableReader;

using detail::resolve_relative;

/// A number (fixed) or [low, high] with low <= high, both within [min, max].
Range read_range(const TableReader& t, std::string_view key, double min, double max, const std::string& unit) {
  const toml::node& node = t.require(key);
  Range r;
  if (const auto* array = node.as_array()) {
    if (array->size() != 2) t.fail(key, "expected a number or [low, high]" + unit + ", got an array of " + std::to_string(array->size()));
    r.low = detail::node_number((*array)[0], t.file(), t.key_name(key) + "[0]");
    r.high = detail::node_number((*array)[1], t.file(), t.key_name(key) + "[1]");
    if (r.low > r.high) t.fail(key, "expected low <= high, got [" + format_number(r.low) + ", " + format_number(r.high) + "]");
  } else {
    r.low = r.high = t.number(key);
  }
  if (r.low < min || r.high > max) {
    t.fail(key, "expected values in [" + format_number(min) + ", " + format_number(max) + "]" + unit + ", got [" +
                    format_number(r.low) + ", " + format_number(r.high) + "]");
  }
  return r;
}

Range optional_range(const TableReader& t, std::string_view key, double min, double max, const std::string& unit) {
  return t.has(key) ? read_range(t, key, min, max, unit) : Range{};
}

constexpr double kHuge = 1e6;

AttackFamily read_family(const TableReader& f, double duration, double dt) {
  AttackFamily family;
  family.name = f.string("name");
  if (family.name.empty() || family.name.find_first_of(",\"\n\r\\") != std::string::npos) {
    f.fail("name", "expected a non-empty name without commas, quotes or backslashes, got \"" + family.name + "\"");
  }
  const std::string kind = f.string("kind");
  if (kind == "none") {
    family.kind = AttackFamily::Kind::kNone;
    f.allow_only({"name", "kind", "weight"});
  } else if (kind == "drift") {
    family.kind = AttackFamily::Kind::kDrift;
    f.allow_only({"name", "kind", "weight", "start", "rate"});
    family.size = read_range(f, "rate", -kHuge, kHuge, " [m/s]");
  } else if (kind == "step") {
    family.kind = AttackFamily::Kind::kStep;
    f.allow_only({"name", "kind", "weight", "start", "amplitude"});
    family.size = read_range(f, "amplitude", -kHuge, kHuge, " [m]");
  } else if (kind == "oscillation") {
    family.kind = AttackFamily::Kind::kOscillation;
    f.allow_only({"name", "kind", "weight", "start", "amplitude", "period"});
    family.size = read_range(f, "amplitude", -kHuge, kHuge, " [m]");
    family.period = read_range(f, "period", 1e-3, kHuge, " [s]");
  } else if (kind == "replay") {
    family.kind = AttackFamily::Kind::kReplay;
    f.allow_only({"name", "kind", "weight", "start"});
  } else {
    f.fail("kind", "expected \"none\", \"drift\", \"step\", \"oscillation\" or \"replay\", got \"" + kind + "\"");
  }
  if (family.kind != AttackFamily::Kind::kNone) family.start = read_range(f, "start", dt, duration,
                                 " [s] (within the run, from model.dt on: the observer initializes from the attack-free y_0)");
  if (f.has("weight")) {
    family.weight = f.number("weight");
    if (!(family.weight > 0)) f.fail("weight", "expected a number > 0, got " + format_number(family.weight));
  }
  return family;
}

// [campaign]: name, the base scenario (loaded; its model replaceable, its gains record replaced by
// `gains_file` when that is not empty), runs, seed, and what the campaign overrides of the scenario.
void read_campaign_table(const TableReader& t, const std::filesystem::path& file, const std::filesystem::path& gains_file,
                         Campaign& c) {
  t.allow_only({"name", "description", "scenario", "model", "runs", "seed", "duration", "q_values", "integration", "substeps"});
  c.name = t.string("name");
  if (c.name.empty() || c.name.find_first_of(",\"\n\r\\") != std::string::npos) {
    t.fail("name", "expected a non-empty name without commas, quotes or backslashes, got \"" + c.name + "\"");
  }
  if (t.has("description")) (void)t.string("description");
  const std::string scenario = t.string("scenario");
  const std::filesystem::path scenario_file = resolve_relative(file, scenario);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(scenario_file, ec)) {
    t.fail("scenario", "expected an existing scenario file (relative to the campaign file), got \"" + scenario + "\"");
  }
  c.base = load_scenario(scenario_file);
  if (c.base.model.kind != ModelKind::kCarLike) {
    t.fail("scenario", "expected a scenario of a car_like model (campaigns drive a vehicle), got model.kind generic");
  }
  if (!gains_file.empty()) c.base.gains_file = gains_file;
  if (c.base.gains_file.empty()) {
    t.fail("scenario", "expected a scenario that names its gains record (scenario.gains), or a gains record given for the campaign");
  }
  if (t.has("model")) replace_model(c, resolve_relative(file, t.string("model")), t.file(), "campaign.model");
  const std::int64_t runs = t.integer("runs");
  if (runs < 1 || runs > 10000000) t.fail("runs", "expected an integer in [1, 10000000], got " + std::to_string(runs));
  c.runs = static_cast<int>(runs);
  if (t.has("seed")) {
    const std::int64_t seed = t.integer("seed");
    if (seed < 0) t.fail("seed", "expected an integer >= 0, got " + std::to_string(seed));
    c.seed = static_cast<std::uint64_t>(seed);
  }
  if (t.has("duration")) {
    c.base.duration = t.number("duration");
    if (!(c.base.duration >= c.base.model.dt) || c.base.duration / c.base.model.dt > 1e7) {
      t.fail("duration", "expected a number of seconds in [model.dt, 1e7 model.dt], got " + format_number(c.base.duration));
    }
  }
  if (t.has("integration")) {
    const std::string integration = t.string("integration");
    if (integration == "discrete") c.base.integration = Integration::kDiscrete;
    else if (integration == "rk4") c.base.integration = Integration::kRk4;
    else t.fail("integration", "expected \"discrete\" or \"rk4\", got \"" + integration + "\"");
  }
  if (t.has("substeps")) {
    const std::int64_t substeps = t.integer("substeps");
    if (substeps < 1 || substeps > 100000) t.fail("substeps", "expected an integer in [1, 100000], got " + std::to_string(substeps));
    c.base.rk4_substeps = static_cast<int>(substeps);
  }
  if (t.has("q_values")) {
    const Eigen::VectorXd q = t.vector("q_values");
    for (Eigen::Index i = 0; i < q.size(); ++i) {
      if (!(q(i) > 0)) t.fail("q_values", "expected numbers > 0 (Q = q I must be positive definite), got " + format_number(q(i)));
      c.q_values.push_back(q(i));
    }
  }
}

int read_burst(const TableReader& d) {
  if (!d.has("dropout_burst")) return 1;
  const std::int64_t burst = d.integer("dropout_burst");
  if (burst < 1 || burst > 1000000) d.fail("dropout_burst", "expected an integer in [1, 1000000] steps, got " + std::to_string(burst));
  return static_cast<int>(burst);
}

// [[disturbances.channel]]: none, or exactly one table per output of the model, in output order.
std::vector<ChannelDisturbanceRanges> read_channel_disturbances(const TableReader& d, const toml::table& table,
                                                                const std::string& label, Eigen::Index outputs,
                                                                const Range& noise_std) {
  std::vector<ChannelDisturbanceRanges> channels;
  if (!d.has("channel")) return channels;
  const toml::node* node = table.get("channel");
  if (!node->is_array_of_tables() || node->as_array()->size() != static_cast<std::size_t>(outputs)) {
    d.fail("channel", "expected " + std::to_string(outputs) + " [[disturbances.channel]] tables (one per output of the model), got " +
                          (node->is_array_of_tables() ? std::to_string(node->as_array()->size()) : detail::type_name(*node)));
  }
  const auto& array = *node->as_array();
  for (std::size_t i = 0; i < array.size(); ++i) {
    const TableReader c(*array[i].as_table(), label, "disturbances.channel[" + std::to_string(i) + "]");
    c.allow_only({"noise_std", "dropout_rate", "dropout_burst"});
    ChannelDisturbanceRanges r;
    r.noise_std = c.has("noise_std") ? read_range(c, "noise_std", 0, kHuge, " [m]") : noise_std;
    r.dropout_rate = optional_range(c, "dropout_rate", 0, 1, " (per step)");
    r.dropout_burst = read_burst(c);
    r.dropout_rate_given = c.has("dropout_rate");
    r.dropout_burst_given = c.has("dropout_burst");
    channels.push_back(r);
  }
  return channels;
}

// [disturbances]: the ranges each run draws from.
DisturbanceRanges read_disturbances_table(const TableReader& d, const toml::table& table, const std::string& label,
                                          Eigen::Index outputs) {
  d.allow_only({"noise_std", "dropout_rate", "dropout_burst", "speed_scale_error", "speed_noise_std", "steering_bias",
                "steering_noise_std", "wheelbase_error", "initial_error", "channel"});
  DisturbanceRanges r;
  r.noise_std = optional_range(d, "noise_std", 0, kHuge, " [m]");
  r.dropout_rate = optional_range(d, "dropout_rate", 0, 1, " (per step)");
  r.dropout_burst = read_burst(d);
  r.channels = read_channel_disturbances(d, table, label, outputs, r.noise_std);
  r.speed_scale_error = optional_range(d, "speed_scale_error", -0.5, 0.5, " (fraction)");
  r.speed_noise_std = optional_range(d, "speed_noise_std", 0, kHuge, " [m/s]");
  r.steering_bias = optional_range(d, "steering_bias", -1, 1, " [rad]");
  r.steering_noise_std = optional_range(d, "steering_noise_std", 0, kHuge, " [rad]");
  r.wheelbase_error = optional_range(d, "wheelbase_error", -0.5, 0.5, " (fraction of the model's wheelbase)");
  r.initial_error = optional_range(d, "initial_error", 0, kHuge, " [m]");
  return r;
}

// [[family]]: at least one, names unique.
void read_families(const toml::table& root, const std::string& label, Campaign& c) {
  const toml::node* families = root.get("family");
  if (families == nullptr || !families->is_array_of_tables() || families->as_array()->empty()) {
    throw common::InputError(label, "family", "expected at least one [[family]] table (an attack family, or kind = \"none\")");
  }
  const auto& array = *families->as_array();
  for (std::size_t i = 0; i < array.size(); ++i) {
    const TableReader f(*array[i].as_table(), label, "family[" + std::to_string(i) + "]");
    AttackFamily family = read_family(f, c.base.duration, c.base.model.dt);
    for (const AttackFamily& other : c.families) {
      if (other.name == family.name) f.fail("name", "expected a name no other family has, got \"" + family.name + "\" twice");
    }
    c.families.push_back(std::move(family));
  }
}

// [calibration]: the false-alarm target, the persistences tried, the margin on the threshold.
void read_calibration_table(const TableReader& k, CalibrationSpec& calibration) {
  k.allow_only({"target_false_alarm_rate", "persistence", "margin"});
  if (k.has("margin")) {
    calibration.margin = k.number("margin");
    if (!(calibration.margin >= 1 && calibration.margin <= 100)) {
      k.fail("margin", "expected a factor in [1, 100] on the calibrated threshold, got " + format_number(calibration.margin));
    }
  }
  if (k.has("target_false_alarm_rate")) {
    const double rate = k.number("target_false_alarm_rate");
    if (!(rate >= 0 && rate < 1)) k.fail("target_false_alarm_rate", "expected a fraction of runs in [0, 1), got " + format_number(rate));
    calibration.target_false_alarm_rate = rate;
  }
  if (k.has("persistence")) {
    const Eigen::VectorXd p = k.vector("persistence");
    calibration.persistence.clear();
    for (Eigen::Index i = 0; i < p.size(); ++i) {
      if (!(p(i) >= 1 && p(i) <= 100000 && p(i) == std::floor(p(i)))) {
        k.fail("persistence", "expected integers in [1, 100000] (alarm.on_steps), got " + format_number(p(i)));
      }
      calibration.persistence.push_back(static_cast<int>(p(i)));
    }
  }
}

// [chi_square]: the window and false-alarm probability of the chi-square anchor.
void read_chi_square_table(const TableReader& k, Campaign& c) {
  k.allow_only({"window", "false_alarm_probability"});
  if (k.has("window")) {
    const std::int64_t window = k.integer("window");
    if (window < 1 || window > 100000) k.fail("window", "expected an integer in [1, 100000] samples, got " + std::to_string(window));
    c.chi_square_window = static_cast<int>(window);
  }
  if (k.has("false_alarm_probability")) {
    const double p = k.number("false_alarm_probability");
    if (!(p > 0 && p < 1)) k.fail("false_alarm_probability", "expected a probability in (0, 1), got " + format_number(p));
    c.chi_square_false_alarm_probability = p;
  }
}

}  // namespace

const char* family_kind_name(AttackFamily::Kind kind) {
  switch (kind) {
    case AttackFamily::Kind::kNone: return "none";
    case AttackFamily::Kind::kDrift: return "drift";
    case AttackFamily::Kind::kStep: return "step";
    case AttackFamily::Kind::kOscillation: return "oscillation";
    case AttackFamily::Kind::kReplay: return "replay";
  }
  return "?";
}

void replace_model(Campaign& campaign, const std::filesystem::path& model_file, const std::string& file,
                   const std::string& key) {
  Model model = load_model(model_file);
  const Model& base = campaign.base.model;
  if (model.n() != base.n() || model.m() != base.m() || model.q() != base.q() || model.kind != base.kind ||
      model.name != base.name) {
    throw common::InputError(file, key, "expected a model of the scenario's name, kind and sizes (n, m, q), got " + model_file.string());
  }
  campaign.base.model = std::move(model);
  campaign.base.model_file = model_file;
  campaign.base.plant_wheelbase = campaign.base.model.vehicle.wheelbase;
}

Campaign load_campaign(const std::filesystem::path& file, const std::filesystem::path& gains_file) {
  const std::string label = file.string();
  const std::string text = common::read_input_file(file);
  const toml::table root = detail::parse_toml(text, label);
  {
    // [[family]] is an array of tables; every other top-level entry is a table.
    toml::table others = root;
    others.erase("family");
    detail::allow_tables(others, label, {"campaign", "disturbances", "calibration", "chi_square"});
  }
  Campaign c;
  c.source = file;
  c.text_sha256 = common::sha256_hex(text);

  const toml::node* campaign_node = root.get("campaign");
  if (campaign_node == nullptr || !campaign_node->is_table()) {
    throw common::InputError(label, "campaign", "expected a table [campaign], got a missing table");
  }
  read_campaign_table(TableReader(*campaign_node->as_table(), label, "campaign"), file, gains_file, c);
  if (const toml::node* node = root.get("disturbances")) {
    c.disturbances = read_disturbances_table(TableReader(*node->as_table(), label, "disturbances"), *node->as_table(),
                                             label, c.base.model.m());
  }
  read_families(root, label, c);
  if (const toml::node* node = root.get("calibration")) {
    read_calibration_table(TableReader(*node->as_table(), label, "calibration"), c.calibration);
  }
  if (const toml::node* node = root.get("chi_square")) {
    read_chi_square_table(TableReader(*node->as_table(), label, "chi_square"), c);
  }
  return c;
}

}  // namespace spoofguard::models
