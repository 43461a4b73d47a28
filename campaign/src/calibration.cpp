#include "spoofguard/campaign/calibration.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <optional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "spoofguard/common/error.hpp"
#include "spoofguard/common/number_text.hpp"

namespace spoofguard::campaign {

using common::text::exact;

std::optional<std::size_t> first_raise(const std::vector<double>& trace, double threshold, int persistence) {
  int streak = 0;
  for (std::size_t k = 0; k < trace.size(); ++k) {
    streak = trace[k] > threshold ? streak + 1 : 0;  // NaN compares false
    if (streak >= std::max(persistence, 1)) return k;
  }
  return std::nullopt;
}

double sustained_level(const std::vector<double>& trace, int persistence) {
  const std::size_t p = static_cast<std::size_t>(std::max(persistence, 1));
  double best = -std::numeric_limits<double>::infinity();
  // O(n p) is fine here (p <= a few hundred); NaN ends a streak as in first_raise.
  for (std::size_t k = p - 1; k < trace.size(); ++k) {
    double low = std::numeric_limits<double>::infinity();
    for (std::size_t i = k + 1 - p; i <= k; ++i) low = std::isnan(trace[i]) ? -std::numeric_limits<double>::infinity() : std::min(low, trace[i]);
    best = std::max(best, low);
  }
  return best;
}

std::size_t conformal_rank(std::size_t n, double target) {
  // A target of 1 or more: every fresh run may exceed, rank 0 (-infinity); 0 or less: n + 1.
  const double t = std::min(std::max(target, 0.0), 1.0);
  const double product = (1.0 - t) * static_cast<double>(n + 1);
  // An exact product such as 0.9 * 10 may come out a few ulps above its integer: an integer within
  // a relative 8 ulps of the product is taken as the product itself, not rounded up past.
  const double nearest = std::round(product);
  if (std::abs(product - nearest) <= 8 * std::numeric_limits<double>::epsilon() * std::max(1.0, product)) {
    return static_cast<std::size_t>(nearest);
  }
  return static_cast<std::size_t>(std::ceil(product));
}

std::size_t smallest_conformal_sample(double target) {
  // (1 - target)(n + 1) <= n  <=>  n >= (1 - target) / target; checked against the rank itself.
  std::size_t n = static_cast<std::size_t>(std::max(0.0, std::floor((1.0 - target) / target) - 1));
  while (conformal_rank(n, target) > n) ++n;
  return n;
}

std::optional<double> conformal_threshold(std::vector<double> levels, double target) {
  const std::size_t rank = conformal_rank(levels.size(), target);
  if (rank > levels.size()) return std::nullopt;
  if (rank == 0) return -std::numeric_limits<double>::infinity();
  std::nth_element(levels.begin(), levels.begin() + static_cast<std::ptrdiff_t>(rank - 1), levels.end());
  return levels[rank - 1];
}

double kaplan_meier_restricted_mean(std::vector<AlarmTime> runs, double tau) {
  if (runs.empty()) return 0;
  // Alarms before censorings at a tied time (the usual convention: a run censored at t was at risk at t).
  std::sort(runs.begin(), runs.end(), [](const AlarmTime& a, const AlarmTime& b) {
    return a.time < b.time || (a.time == b.time && a.alarm && !b.alarm);
  });
  // S(t) is a step function: constant between distinct alarm times, multiplied by
  // 1 - alarms / at-risk at each; the area under it up to tau.
  double survival = 1, area = 0, last = 0;
  std::size_t at_risk = runs.size(), i = 0;
  while (i < runs.size()) {
    const double t = runs[i].time;
    if (t >= tau) break;
    area += survival * (t - last);
    last = t;
    std::size_t alarms = 0, leaving = 0;
    for (; i < runs.size() && runs[i].time == t; ++i) {
      alarms += runs[i].alarm ? 1 : 0;
      ++leaving;
    }
    survival *= 1.0 - static_cast<double>(alarms) / static_cast<double>(at_risk);
    at_risk -= leaving;
  }
  return area + survival * std::max(0.0, tau - last);
}

namespace {

using TraceOf = const std::vector<double>& (*)(const sim::DetectorTrace&);
const std::vector<double>& alarm_input(const sim::DetectorTrace& t) { return t.theta_hat_norm; }
const std::vector<double>& chi_square_input(const sim::DetectorTrace& t) { return t.chi_square; }
const std::vector<double>& cusum_input(const sim::DetectorTrace& t) { return t.cusum; }

/// The one rule of the split: attacked runs are evaluated, attack-free runs of even index calibrate,
/// those of odd index are held out.
enum class RunRole { kAttacked, kCalibration, kHeldOut };
RunRole role_of(const RunSetup& setup) {
  if (setup.attack_start) return RunRole::kAttacked;
  return setup.run % 2 == 0 ? RunRole::kCalibration : RunRole::kHeldOut;
}

struct Split {
  std::vector<std::size_t> calibration, held_out, attacked;  // positions in records
};

Split split(const std::vector<RunRecord>& records) {
  Split s;
  for (std::size_t i = 0; i < records.size(); ++i) {
    switch (role_of(records[i].setup)) {
      case RunRole::kAttacked: s.attacked.push_back(i); break;
      case RunRole::kCalibration: s.calibration.push_back(i); break;
      case RunRole::kHeldOut: s.held_out.push_back(i); break;
    }
  }
  return s;
}

/// The conformal threshold of the calibration runs' sustained levels (conformal_threshold), times
/// the margin; the caller has checked that the calibration runs suffice for the target.
double threshold_for(const std::vector<sim::DetectorTrace>& traces, const std::vector<std::size_t>& runs, TraceOf input,
                     int persistence, double target, double margin) {
  std::vector<double> levels;
  for (std::size_t i : runs) levels.push_back(sustained_level(input(traces[i]), persistence));
  const std::optional<double> level = conformal_threshold(levels, target);
  if (!level) throw common::InternalError("campaign/calibration: too few calibration runs for the conformal rank");
  // The model file wants a threshold > 0 (a noise-free campaign has levels of 0).
  return std::max(*level * margin, 1e-9);
}

MeanTimeToFalseAlarm mean_time_to_false_alarm(const std::vector<sim::DetectorTrace>& traces,
                                              const std::vector<std::size_t>& runs, TraceOf input, double threshold,
                                              int persistence, double dt) {
  MeanTimeToFalseAlarm m;
  std::vector<AlarmTime> times;
  for (std::size_t i : runs) {
    const std::vector<double>& trace = input(traces[i]);
    const double end = trace.empty() ? 0.0 : static_cast<double>(trace.size() - 1) * dt;
    m.restricted_to_s = std::max(m.restricted_to_s, end);
    const auto raised = first_raise(trace, threshold, persistence);
    times.push_back(raised ? AlarmTime{static_cast<double>(*raised) * dt, true} : AlarmTime{end, false});
    m.alarms += raised.has_value();
  }
  m.runs = static_cast<int>(runs.size());
  m.restricted_mean_s = kaplan_meier_restricted_mean(times, m.restricted_to_s);
  return m;
}

double raise_rate(const std::vector<sim::DetectorTrace>& traces, const std::vector<std::size_t>& runs, TraceOf input,
                  double threshold, int persistence) {
  if (runs.empty()) return 0;
  int raised = 0;
  for (std::size_t i : runs) raised += first_raise(input(traces[i]), threshold, persistence).has_value();
  return static_cast<double>(raised) / static_cast<double>(runs.size());
}

DetectorEvaluation evaluate(const std::vector<RunRecord>& records, const std::vector<sim::DetectorTrace>& traces,
                            const Split& s, TraceOf input, double threshold, int persistence, double dt) {
  DetectorEvaluation e;
  e.threshold = threshold;
  e.persistence = persistence;
  e.calibration_rate = raise_rate(traces, s.calibration, input, threshold, persistence);
  e.held_out_rate = raise_rate(traces, s.held_out, input, threshold, persistence);
  e.mean_time_to_false_alarm = mean_time_to_false_alarm(traces, s.held_out, input, threshold, persistence, dt);
  for (std::size_t i : s.attacked) {
    const RunRecord& r = records[i];
    auto found = std::find_if(e.families.begin(), e.families.end(), [&](const DetectorDelays& d) { return d.family == r.setup.family; });
    if (found == e.families.end()) {
      e.families.push_back(DetectorDelays{r.setup.family, 0, 0, 0, {}});
      found = e.families.end() - 1;
    }
    ++found->runs;
    const auto raised = first_raise(input(traces[i]), threshold, persistence);
    if (!raised) continue;
    const double t = static_cast<double>(*raised) * dt;
    // The same rule as the simulator's metrics: a step at t >= onset is after the onset.
    if (t < *r.setup.attack_start) {
      ++found->false_alarm_before_onset;
    } else {
      ++found->detected;
      found->delays.push_back(t - *r.setup.attack_start);
    }
  }
  std::sort(e.families.begin(), e.families.end(), [](const DetectorDelays& a, const DetectorDelays& b) { return a.family < b.family; });
  for (auto& f : e.families) std::sort(f.delays.begin(), f.delays.end());
  return e;
}

/// Missed attacks (including those pre-empted by a false alarm), then the p95 delay over all families.
std::pair<int, double> cost(const DetectorEvaluation& e) {
  int missed = 0;
  std::vector<double> all;
  for (const auto& f : e.families) {
    missed += f.runs - f.detected;
    all.insert(all.end(), f.delays.begin(), f.delays.end());
  }
  std::sort(all.begin(), all.end());
  return {missed, all.empty() ? 0.0 : percentile(all, 0.95)};
}

nlohmann::ordered_json evaluation_json(const DetectorEvaluation& e) {
  nlohmann::ordered_json j;
  j["threshold"] = e.threshold;
  j["persistence_steps"] = e.persistence;
  j["false_alarm_rate_calibration"] = e.calibration_rate;
  j["false_alarm_rate_held_out"] = e.held_out_rate;
  const MeanTimeToFalseAlarm& m = e.mean_time_to_false_alarm;
  j["mean_time_to_false_alarm"] = {{"kaplan_meier_restricted_mean_s", m.restricted_mean_s},
                                   {"restricted_to_s", m.restricted_to_s},
                                   {"alarm_runs", m.alarms},
                                   {"held_out_runs", m.runs}};
  for (const auto& f : e.families) {
    nlohmann::ordered_json d;
    d["attacked_runs"] = f.runs;
    d["detected_runs"] = f.detected;
    d["false_alarm_before_onset"] = f.false_alarm_before_onset;
    d["missed_runs"] = f.runs - f.detected - f.false_alarm_before_onset;
    if (f.delays.empty()) {
      d["delay_median_s"] = nullptr, d["delay_p95_s"] = nullptr, d["delay_max_s"] = nullptr;
    } else {
      d["delay_median_s"] = percentile(f.delays, 0.5);
      d["delay_p95_s"] = percentile(f.delays, 0.95);
      d["delay_max_s"] = f.delays.back();
    }
    j["families"][f.family] = d;
  }
  return j;
}


}  // namespace

void check_calibration_runs(const models::Campaign& campaign, std::size_t calibration_runs, std::size_t held_out_runs,
                            std::size_t runs) {
  if (calibration_runs == 0 || held_out_runs == 0) {
    throw common::InputError(campaign.source.string(), "family",
                             "expected attack-free runs (a family of kind \"none\") with even and odd run indices to "
                             "calibrate on and hold out, got " + std::to_string(calibration_runs + held_out_runs));
  }
  const double target = campaign.calibration.target_false_alarm_rate;
  if (!(target > 0)) {
    throw common::InputError(campaign.source.string(), "calibration.target_false_alarm_rate",
                             "expected a target > 0 for the conformal calibration (no finite threshold is exceeded by a "
                             "fresh run with probability 0; 1 / (n + 1) takes the largest of n calibration levels), got " +
                                 common::text::exact(target));
  }
  const std::size_t rank = conformal_rank(calibration_runs, target);
  if (rank > calibration_runs) {
    const std::size_t needed = smallest_conformal_sample(target);
    // The calibration runs are the attack-free runs of even index: scale the run count by their share.
    const auto about = static_cast<long long>(std::ceil(static_cast<double>(needed) * static_cast<double>(runs) /
                                                        static_cast<double>(calibration_runs)));
    throw common::InputError(campaign.source.string(), "campaign.runs",
                             "expected at least " + std::to_string(needed) + " attack-free calibration runs (even run "
                             "index) for target_false_alarm_rate " + common::text::exact(target) +
                             " (no finite threshold meets it: ceil((1 - target)(n + 1)) = " + std::to_string(rank) +
                             " > n = " + std::to_string(calibration_runs) + "), about " + std::to_string(about) +
                             " runs, got " + std::to_string(runs));
  }
}

void check_calibration_runs(const models::Campaign& campaign) {
  std::size_t calibration = 0, held_out = 0;
  for (int i = 0; i < campaign.runs; ++i) {
    const RunRole role = role_of(draw_run(campaign, i));
    if (role == RunRole::kCalibration) ++calibration;
    if (role == RunRole::kHeldOut) ++held_out;
  }
  check_calibration_runs(campaign, calibration, held_out, static_cast<std::size_t>(campaign.runs));
}

CalibrationResult calibrate(const models::Campaign& campaign, const std::vector<RunRecord>& records,
                            const std::vector<sim::DetectorTrace>& traces) {
  const Split s = split(records);
  check_calibration_runs(campaign, s.calibration.size(), s.held_out.size(), records.size());
  CalibrationResult result;
  result.dt = campaign.base.model.dt;
  result.target_false_alarm_rate = campaign.calibration.target_false_alarm_rate;
  result.margin = campaign.calibration.margin;
  result.calibration_runs = static_cast<int>(s.calibration.size());
  result.held_out_runs = static_cast<int>(s.held_out.size());
  result.attacked_runs = static_cast<int>(s.attacked.size());
  const double target = result.target_false_alarm_rate;
  result.conformal_rank = conformal_rank(s.calibration.size(), target);
  for (int persistence : campaign.calibration.persistence) {
    const double threshold = threshold_for(traces, s.calibration, alarm_input, persistence, target, campaign.calibration.margin);
    result.candidates.push_back(evaluate(records, traces, s, alarm_input, threshold, persistence, result.dt));
  }
  result.alarm = *std::min_element(result.candidates.begin(), result.candidates.end(),
                                   [](const DetectorEvaluation& a, const DetectorEvaluation& b) { return cost(a) < cost(b); });
  const double nominal = traces.empty() ? 0.0 : traces.front().chi_square_threshold;
  result.chi_square_nominal = evaluate(records, traces, s, chi_square_input, nominal, 1, result.dt);
  const double calibrated = threshold_for(traces, s.calibration, chi_square_input, 1, target, campaign.calibration.margin);
  result.chi_square_calibrated = evaluate(records, traces, s, chi_square_input, calibrated, 1, result.dt);
  const double cusum = threshold_for(traces, s.calibration, cusum_input, 1, target, campaign.calibration.margin);
  result.cusum = evaluate(records, traces, s, cusum_input, cusum, 1, result.dt);
  return result;
}

std::string calibration_json(const CalibrationResult& r) {
  nlohmann::ordered_json j;
  j["target_false_alarm_rate"] = r.target_false_alarm_rate;
  j["threshold_rule"] = "conformal: the ceil((1 - target)(n + 1))-th smallest sustained level of the n calibration runs";
  j["conformal_rank"] = r.conformal_rank;
  j["margin"] = r.margin;
  if (r.margin != 1) j["margin_note"] = "the thresholds are multiplied by the margin: outside the conformal guarantee";
  j["false_alarm_rate_means"] = "fraction of attack-free runs of the campaign's duration with at least one alarm";
  j["calibration_runs"] = r.calibration_runs;
  j["held_out_runs"] = r.held_out_runs;
  j["attacked_runs"] = r.attacked_runs;
  j["alarm"] = evaluation_json(r.alarm);
  for (const auto& c : r.candidates) j["alarm_candidates"].push_back(evaluation_json(c));
  j["chi_square_nominal"] = evaluation_json(r.chi_square_nominal);
  j["chi_square_calibrated"] = evaluation_json(r.chi_square_calibrated);
  j["cusum"] = evaluation_json(r.cusum);
  return j.dump(2) + "\n";
}

namespace {

bool is_blank(char c) { return c == ' ' || c == '\t'; }
std::size_t skip_blanks(const std::string& line, std::size_t i) {
  while (i < line.size() && is_blank(line[i])) ++i;
  return i;
}

// The name of a TOML table header "[name]" (letters, digits, '_', '.'), or nothing for any other line.
std::optional<std::string> table_header(const std::string& line) {
  std::size_t i = skip_blanks(line, 0);
  if (i >= line.size() || line[i] != '[') return std::nullopt;
  i = skip_blanks(line, i + 1);
  const std::size_t begin = i;
  while (i < line.size() && (std::isalnum(static_cast<unsigned char>(line[i])) != 0 || line[i] == '_' || line[i] == '.')) ++i;
  if (i == begin) return std::nullopt;
  const std::size_t end = i;
  i = skip_blanks(line, i);
  if (i >= line.size() || line[i] != ']') return std::nullopt;
  return line.substr(begin, end - begin);
}

// A line "key = value # comment" of the given key: the text up to the value ("  key = ") and the
// comment without its '#' (if any); nothing for any other line.
struct KeyLine {
  std::string prefix;
  std::optional<std::string> comment;
};
std::optional<KeyLine> key_line(const std::string& line, const std::string& key) {
  std::size_t i = skip_blanks(line, 0);
  if (line.compare(i, key.size(), key) != 0) return std::nullopt;
  i = skip_blanks(line, i + key.size());
  if (i >= line.size() || line[i] != '=') return std::nullopt;
  i = skip_blanks(line, i + 1);
  KeyLine out{line.substr(0, i), std::nullopt};
  const std::size_t hash = line.find('#', i);
  if (hash != std::string::npos) out.comment = line.substr(hash + 1);
  return out;
}

}  // namespace

std::string calibrated_model_text(const std::string& model_text, const std::string& label, const models::Model& model,
                                  double threshold, int on_steps) {
  const double ratio = model.alarm.threshold > 0 ? model.alarm.clear_threshold / model.alarm.threshold : 0.5;
  const double clear = threshold * ratio;
  const std::vector<std::pair<std::string, std::string>> values{
      {"threshold", exact(threshold)}, {"clear_threshold", exact(clear)}, {"on_steps", std::to_string(on_steps)}};
  std::istringstream in(model_text);
  std::string line, out;
  bool in_alarm = false, saw_alarm = false;
  std::vector<bool> written(values.size(), false);
  auto flush_missing = [&] {
    for (std::size_t i = 0; i < values.size(); ++i) {
      if (!written[i]) out += values[i].first + " = " + values[i].second + "  # alarm calibration (calibration.json)\n";
      written[i] = true;
    }
  };
  while (std::getline(in, line)) {
    if (const std::optional<std::string> table = table_header(line)) {
      if (in_alarm) flush_missing();
      in_alarm = *table == "alarm";
      saw_alarm = saw_alarm || in_alarm;
    } else if (in_alarm) {
      bool replaced = false;
      for (std::size_t i = 0; i < values.size() && !replaced; ++i) {
        if (const std::optional<KeyLine> key = key_line(line, values[i].first)) {
          line = key->prefix + values[i].second + "  # alarm calibration (calibration.json)" +
                 (key->comment ? " (was: " + *key->comment + ")" : "");
          written[i] = replaced = true;
        }
      }
    }
    out += line + "\n";
  }
  if (in_alarm) flush_missing();
  if (!saw_alarm) {
    out += "\n[alarm]\n";
    flush_missing();
    out += "off_steps = " + std::to_string(model.alarm.off_steps) + "\n";
  }
  const models::Model check = models::parse_model(out, label);
  if (!(check.alarm.threshold == threshold && check.alarm.on_steps == on_steps && check.alarm.clear_threshold == clear)) {
    throw common::InputError(label, "alarm", "expected a model file whose [alarm] table can be rewritten in place");
  }
  return out;
}

}  // namespace spoofguard::campaign
