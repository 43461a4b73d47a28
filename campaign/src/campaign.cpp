#include "spoofguard/campaign/campaign.hpp"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cmath>
#include <exception>
#include <filesystem>
#include <limits>
#include <mutex>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "spoofguard/common/math_constants.hpp"
#include "spoofguard/common/error.hpp"
#include "spoofguard/common/number_text.hpp"
#include "spoofguard/common/sha256.hpp"

namespace spoofguard::campaign {

using common::text::exact;

namespace {

using common::kPi;
using Kind = models::AttackFamily::Kind;

/// The run's own generator, seeded from (campaign seed, run index) only.
class RunGenerator {
 public:
  RunGenerator(std::uint64_t campaign_seed, int index) {
    std::seed_seq sequence{static_cast<std::uint32_t>(campaign_seed), static_cast<std::uint32_t>(campaign_seed >> 32),
                           static_cast<std::uint32_t>(index), 0x5eedu};
    engine_.seed(sequence);
  }
  std::uint64_t bits() { return engine_(); }
  /// Uniform in [0, 1) from the top 53 bits (the same on every standard library, unlike
  /// std::uniform_real_distribution).
  double unit() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(const models::Range& r) {
    const double u = unit();  // drawn even for a fixed value: the draws of a run keep their order
    return r.low + (r.high - r.low) * u;
  }
  /// Standard normal by Box-Muller (portable, like unit()).
  double normal() {
    const double u1 = 1.0 - unit(), u2 = unit();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
  }

 private:
  std::mt19937_64 engine_;
};

std::string optional_cell(const std::optional<double>& value) { return value ? exact(*value) : ""; }

constexpr const char* kCsvHeader =
    "run,seed,family,kind,q,noise_std,dropout_rate,speed_scale_error,speed_noise_std,steering_bias,"
    "steering_noise_std,wheelbase_error,initial_error,attack_start,attack_size,attack_period,"
    "rmse_d,rmse_psi,rmse_theta,max_abs_d_after_onset,alarm_delay_s,first_false_alarm_s,"
    "chi_square_delay_s,chi_square_first_false_alarm_s,exposure_s,rejected_steps,steps";

Kind kind_from_name(const std::string& name, const std::string& label, const std::string& where) {
  for (Kind kind : {Kind::kNone, Kind::kDrift, Kind::kStep, Kind::kOscillation, Kind::kReplay}) {
    if (name == models::family_kind_name(kind)) return kind;
  }
  throw common::InputError(label, where, "expected an attack family kind, got \"" + name + "\"");
}

void sort_by_run(std::vector<RunRecord>& records) {
  std::sort(records.begin(), records.end(), [](const RunRecord& a, const RunRecord& b) { return a.setup.run < b.setup.run; });
}

}  // namespace

RunSetup draw_run(const models::Campaign& campaign, int index) {
  RunGenerator g(campaign.seed, index);
  RunSetup s;
  s.run = index;
  // The scenario seed is kept below 2^63 so that it fits a TOML integer ([noise] seed). A runs.csv
  // row alone does not replay its run (the attack direction and the start error's direction are not
  // in it): the run is replayed from the campaign file and its index (draw_run, or --runs).
  s.seed = g.bits() >> 1;
  double total = 0;
  for (const auto& family : campaign.families) total += family.weight;
  double pick = g.unit() * total;
  const models::AttackFamily* family = &campaign.families.back();
  for (const auto& candidate : campaign.families) {
    if (pick < candidate.weight) {
      family = &candidate;
      break;
    }
    pick -= candidate.weight;
  }
  s.family = family->name;
  s.kind = family->kind;
  // Q choices are cycled, not drawn: each gets the same share of runs.
  s.q = campaign.q_values.empty() ? 0.0 : campaign.q_values[static_cast<std::size_t>(index) % campaign.q_values.size()];
  const models::DisturbanceRanges& d = campaign.disturbances;
  s.noise_std = g.uniform(d.noise_std);
  s.dropout_rate = g.uniform(d.dropout_rate);
  s.speed_scale_error = g.uniform(d.speed_scale_error);
  s.speed_noise_std = g.uniform(d.speed_noise_std);
  s.steering_bias = g.uniform(d.steering_bias);
  s.steering_noise_std = g.uniform(d.steering_noise_std);
  s.wheelbase_error = g.uniform(d.wheelbase_error);
  s.initial_error = g.uniform(d.initial_error);
  s.initial_error_angle = 2.0 * kPi * g.unit();
  const double start = g.uniform(family->start);
  s.attack_size = g.uniform(family->size);
  s.attack_period = g.uniform(family->period);
  const Eigen::Index q = campaign.base.model.q();
  s.direction = Eigen::VectorXd(q);
  for (Eigen::Index j = 0; j < q; ++j) s.direction(j) = g.normal();
  s.direction /= s.direction.norm();  // uniform on the unit sphere
  if (!d.channels.empty()) {
    const Eigen::Index m = static_cast<Eigen::Index>(d.channels.size());
    s.channel_noise_std.resize(m);
    s.channel_dropout_rate.resize(m);
    for (Eigen::Index j = 0; j < m; ++j) {
      const models::ChannelDisturbanceRanges& c = d.channels[static_cast<std::size_t>(j)];
      s.channel_noise_std(j) = g.uniform(c.noise_std);
      s.channel_dropout_rate(j) = g.uniform(c.dropout_rate);
      // no dropout_rate in the channel's table: the base scenario's rate (drawn all the same, so that
      // the other draws of the run do not move)
      const std::size_t i = static_cast<std::size_t>(j);
      if (!c.dropout_rate_given) {
        s.channel_dropout_rate(j) = i < campaign.base.channels.size() ? campaign.base.channels[i].dropouts.rate : 0.0;
      }
    }
    s.noise_std = s.channel_noise_std.maxCoeff();
  }
  if (family->kind != Kind::kNone) s.attack_start = start;
  if (family->kind == Kind::kNone || family->kind == Kind::kReplay) s.attack_size = 0;
  if (family->kind != Kind::kOscillation) s.attack_period = 0;
  return s;
}

models::Scenario scenario_for(const models::Campaign& campaign, const RunSetup& s) {
  models::Scenario sc = campaign.base;
  sc.name = campaign.name + "-" + std::to_string(s.run);
  sc.noise_seed = s.seed;
  sc.noise_std = Eigen::VectorXd::Constant(sc.model.m(), s.noise_std);
  sc.dropouts.rate = s.dropout_rate;
  sc.dropouts.burst_steps = campaign.disturbances.dropout_burst;
  if (s.channel_noise_std.size() > 0) {
    // per channel: the base scenario's sample periods and phases stay, the noise and dropouts are drawn
    sc.noise_std = s.channel_noise_std;
    sc.channels.resize(static_cast<std::size_t>(sc.model.m()));
    for (std::size_t j = 0; j < sc.channels.size(); ++j) {
      sc.channels[j].dropouts.rate = s.channel_dropout_rate(static_cast<Eigen::Index>(j));
      // resize kept the base scenario's channels: its burst stays where the table has none
      if (campaign.disturbances.channels[j].dropout_burst_given) {
        sc.channels[j].dropouts.burst_steps = campaign.disturbances.channels[j].dropout_burst;
      }
    }
  }
  sc.odometry = {s.speed_scale_error, s.speed_noise_std, s.steering_bias, s.steering_noise_std};
  sc.plant_wheelbase = sc.model.vehicle.wheelbase * (1.0 + s.wheelbase_error);
  sc.initial_estimate_error = Eigen::VectorXd::Zero(sc.model.n());
  sc.initial_estimate_error(0) = s.initial_error * std::cos(s.initial_error_angle);
  sc.initial_estimate_error(1) = s.initial_error * std::sin(s.initial_error_angle);
  sc.attack.assign(static_cast<std::size_t>(sc.model.q()), models::AttackChannel{});
  sc.replay_start = std::numeric_limits<double>::infinity();
  if (!s.attack_start) return sc;
  for (Eigen::Index j = 0; j < sc.model.q(); ++j) {
    models::AttackComponent c;
    c.start = *s.attack_start;
    switch (s.kind) {
      case Kind::kDrift:
        c.kind = models::AttackComponent::Kind::kDrift;
        c.rate = s.attack_size * s.direction(j);
        break;
      case Kind::kStep:
        c.kind = models::AttackComponent::Kind::kStep;
        c.amplitude = s.attack_size * s.direction(j);
        break;
      case Kind::kOscillation:
        c.kind = models::AttackComponent::Kind::kSine;
        c.amplitude = s.attack_size * s.direction(j);
        c.period = s.attack_period;
        break;
      case Kind::kReplay:
      case Kind::kNone:
        continue;
    }
    sc.attack[static_cast<std::size_t>(j)].components.push_back(c);
  }
  if (s.kind == Kind::kReplay) sc.replay_start = *s.attack_start;
  return sc;
}

models::GainsRecord gains_for(const models::GainsRecord& base, double q) {
  models::GainsRecord gains = base;
  if (q > 0) gains.Q = q * Eigen::MatrixXd::Identity(base.Q.rows(), base.Q.cols());
  return gains;
}

std::vector<int> shard_indices(int runs, int shard, int shards) {
  std::vector<int> indices;
  for (int i = shard - 1; i < runs; i += shards) indices.push_back(i);
  return indices;
}

void CampaignRunOptions::validate(int campaign_runs) const {
  if (jobs < 0) throw common::InvalidOption("CampaignRunOptions::jobs", "expected >= 0 threads (0: all cores), got " + std::to_string(jobs));
  std::vector<bool> seen(static_cast<std::size_t>(std::max(campaign_runs, 0)), false);
  for (int index : indices) {
    if (index < 0 || index >= campaign_runs || seen[static_cast<std::size_t>(index)]) {
      throw common::InvalidOption("CampaignRunOptions::indices",
                                  "expected run indices in [0, " + std::to_string(campaign_runs) + "), each once, got " +
                                      std::to_string(index) + (index >= 0 && index < campaign_runs ? " twice" : ""));
    }
    seen[static_cast<std::size_t>(index)] = true;
  }
}

namespace {

/// The row of one finished run: its setup and the metrics a campaign summarizes.
RunRecord record_of(const RunSetup& setup, const models::Scenario& scenario, const sim::SimulationMetrics& m) {
  RunRecord r;
  r.setup = setup;
  r.rmse_d = m.rmse_d;
  r.rmse_psi = m.rmse_psi;
  double sum = 0;
  for (double value : m.rmse_theta) sum += value * value;  // RMS of |theta~| = sqrt(sum of per-channel MS)
  r.rmse_theta = std::sqrt(sum);
  r.max_abs_d_after_onset = m.max_abs_d_after_onset;
  r.alarm_delay_s = m.alarm_delay_s;
  r.first_false_alarm_s = m.first_false_alarm_s;
  r.chi_square_delay_s = m.chi_square_delay_s;
  r.chi_square_first_false_alarm_s = m.chi_square_first_false_alarm_s;
  const double watched = std::min(setup.attack_start.value_or(scenario.duration), (m.steps - 1) * scenario.model.dt);
  r.exposure_s = m.first_false_alarm_s ? *m.first_false_alarm_s : watched;
  r.rejected_steps = m.measurement_rejected_steps;
  r.steps = m.steps;
  return r;
}

/// The exception in flight, rethrown as the same kind with the failing run named, so that it can
/// be rerun alone (--runs, or its row's seed). Call only inside a catch block.
std::exception_ptr named_failure(const models::Campaign& campaign, int index, const std::optional<std::uint64_t>& seed) {
  const std::string run = "run " + std::to_string(index) + (seed ? " (seed " + std::to_string(*seed) + ")" : "");
  std::exception_ptr named;
  try {
    throw;
  } catch (const common::InputError& e) {
    named = std::make_exception_ptr(common::InputError(campaign.source.string(), run, e.what()));
  } catch (const common::NumericalError& e) {
    named = std::make_exception_ptr(common::NumericalError(campaign.source.string() + ": " + run + ": " + e.what()));
  } catch (const common::InternalError& e) {
    named = std::make_exception_ptr(common::InternalError(campaign.source.string() + ": " + run + ": " + e.what()));
  } catch (const common::InvalidOption&) {  // the options are the caller's, not the run's
    named = std::current_exception();
  } catch (const std::filesystem::filesystem_error&) {  // the environment: keep its kind (exit 2)
    named = std::current_exception();
  } catch (const std::bad_alloc&) {
    named = std::current_exception();
  } catch (const std::exception& e) {
    named = std::make_exception_ptr(std::runtime_error(campaign.source.string() + ": " + run + ": " + e.what()));
  } catch (...) {
    named = std::make_exception_ptr(std::runtime_error(campaign.source.string() + ": " + run + ": unknown error"));
  }
  return named;
}

}  // namespace

std::vector<RunRecord> run_campaign(const models::Campaign& campaign, const models::GainsRecord& gains,
                                    const std::vector<int>& indices, int jobs,
                                    const std::function<void(int, int)>& progress,
                                    std::vector<sim::DetectorTrace>* traces) {
  CampaignRunOptions{indices, jobs}.validate(campaign.runs);
  const int total = static_cast<int>(indices.size());
  std::vector<RunRecord> records(indices.size());
  if (traces) traces->assign(indices.size(), sim::DetectorTrace{});
  // One gains record per Q choice, made once.
  std::vector<std::pair<double, models::GainsRecord>> gains_by_q;
  gains_by_q.emplace_back(0.0, gains);
  for (double q : campaign.q_values) gains_by_q.emplace_back(q, gains_for(gains, q));
  sim::SimulationOptions options;
  options.record_trajectory = false;
  options.record_detector_trace = traces != nullptr;
  options.run_chi_square = true;
  options.chi_square.window = campaign.chi_square_window;
  options.chi_square.false_alarm_probability = campaign.chi_square_false_alarm_probability;
  // The anchors' process noise and starting covariance follow from the errors the campaign declares (its bounds),
  // not from the value drawn for the run: a filter knows its sensor's specification, not its error.
  auto bound = [](const models::Range& r) { return std::max(std::abs(r.low), std::abs(r.high)); };
  sim::AnchorErrors declared;
  declared.odometry.speed_scale_error = bound(campaign.disturbances.speed_scale_error);
  declared.odometry.speed_noise_std = bound(campaign.disturbances.speed_noise_std);
  declared.odometry.steering_bias = bound(campaign.disturbances.steering_bias);
  declared.odometry.steering_noise_std = bound(campaign.disturbances.steering_noise_std);
  declared.wheelbase_error = bound(campaign.disturbances.wheelbase_error);
  declared.initial_position_error = bound(campaign.disturbances.initial_error);  // the start's heading is known
  options.chi_square.declared = declared;
  options.chi_square.declared_noise_std = bound(campaign.disturbances.noise_std);

  // Workers take the next slot and count each finished run under `mutex`, notifying `finished`;
  // the calling thread sleeps on it and reports every count in order.
  std::atomic<int> next{0};
  std::atomic<bool> failed{false};
  int done = 0;
  std::exception_ptr error;
  std::mutex mutex;
  std::condition_variable finished;
  auto worker = [&] {
    for (;;) {
      const int slot = next.fetch_add(1);
      if (slot >= total || failed.load()) return;
      const int index = indices[static_cast<std::size_t>(slot)];
      std::optional<std::uint64_t> seed;
      try {
        const RunSetup setup = draw_run(campaign, index);
        seed = setup.seed;
        const models::Scenario scenario = scenario_for(campaign, setup);
        const models::GainsRecord* run_gains = &gains_by_q.front().second;
        for (const auto& [q, record] : gains_by_q) {
          if (q == setup.q) run_gains = &record;
        }
        sim::SimulationResult result = sim::simulate(scenario, *run_gains, options);
        records[static_cast<std::size_t>(slot)] = record_of(setup, scenario, result.metrics);
        if (traces) (*traces)[static_cast<std::size_t>(slot)] = std::move(result.trace);
      } catch (...) {
        const std::exception_ptr named = named_failure(campaign, index, seed);
        std::lock_guard<std::mutex> lock(mutex);
        if (!error) error = named;
        failed = true;
      }
      {
        std::lock_guard<std::mutex> lock(mutex);
        ++done;
      }
      finished.notify_one();
    }
  };
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const int threads = std::max(1, std::min(jobs > 0 ? jobs : static_cast<int>(cores), total));
  // Joins on every way out: a progress callback that throws, or a thread that fails to start after
  // others did, must not destroy joinable threads (std::terminate, past the tools' error path).
  struct JoiningPool {
    std::vector<std::thread> threads;
    std::atomic<bool>& stop;
    ~JoiningPool() {
      stop = true;
      for (auto& thread : threads) {
        if (thread.joinable()) thread.join();
      }
    }
  } pool{{}, failed};
  for (int i = 0; i < threads; ++i) pool.threads.emplace_back(worker);
  if (progress) progress(0, total);
  {
    std::unique_lock<std::mutex> lock(mutex);
    for (int reported = 0; reported < total && !failed.load();) {
      finished.wait(lock, [&] { return done > reported || failed.load(); });
      if (failed.load()) break;
      const int now = done;
      lock.unlock();  // the callback may print; the workers go on meanwhile
      while (reported < now) {
        ++reported;
        if (progress) progress(reported, total);
      }
      lock.lock();
    }
  }
  for (auto& thread : pool.threads) thread.join();
  if (error) std::rethrow_exception(error);
  return records;
}

std::string runs_csv(std::vector<RunRecord> records) {
  sort_by_run(records);
  std::string out = std::string(kCsvHeader) + "\n";
  for (const RunRecord& r : records) {
    const RunSetup& s = r.setup;
    const std::vector<std::string> cells{
        std::to_string(s.run), std::to_string(s.seed), s.family, models::family_kind_name(s.kind), exact(s.q),
        exact(s.noise_std), exact(s.dropout_rate), exact(s.speed_scale_error), exact(s.speed_noise_std),
        exact(s.steering_bias), exact(s.steering_noise_std), exact(s.wheelbase_error), exact(s.initial_error),
        optional_cell(s.attack_start), exact(s.attack_size), exact(s.attack_period), exact(r.rmse_d),
        exact(r.rmse_psi), exact(r.rmse_theta), exact(r.max_abs_d_after_onset), optional_cell(r.alarm_delay_s),
        optional_cell(r.first_false_alarm_s), optional_cell(r.chi_square_delay_s),
        optional_cell(r.chi_square_first_false_alarm_s), exact(r.exposure_s), std::to_string(r.rejected_steps),
        std::to_string(r.steps)};
    for (std::size_t i = 0; i < cells.size(); ++i) out += (i ? "," : "") + cells[i];
    out += "\n";
  }
  return out;
}

std::vector<RunRecord> parse_runs_csv(const std::string& text, const std::string& label) {
  std::istringstream stream(text);
  std::string line;
  if (!std::getline(stream, line) || line != kCsvHeader) {
    throw common::InputError(label, "line 1", "expected the runs.csv header a campaign writes");
  }
  std::vector<RunRecord> records;
  for (int line_number = 2; std::getline(stream, line); ++line_number) {
    const std::string where = "line " + std::to_string(line_number);
    std::vector<std::string> cells;
    std::stringstream row(line);
    std::string cell;
    while (std::getline(row, cell, ',')) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    if (cells.size() != 27) {
      throw common::InputError(label, where, "expected 27 cells, got " + std::to_string(cells.size()));
    }
    std::size_t next = 0;
    auto real = [&]() {
      const std::string& c = cells[next++];
      const std::optional<double> value = common::text::parse(c);
      if (!value || !std::isfinite(*value)) {
        throw common::InputError(label, where, "expected a finite number in column " + std::to_string(next) + ", got \"" + c + "\"");
      }
      return *value;
    };
    auto optional_real = [&]() -> std::optional<double> {
      if (cells[next].empty()) {
        ++next;
        return std::nullopt;
      }
      return real();
    };
    auto whole = [&]() {
      const double value = real();
      if (value != std::floor(value)) throw common::InputError(label, where, "expected an integer in column " + std::to_string(next));
      return value;
    };
    RunRecord r;
    RunSetup& s = r.setup;
    s.run = static_cast<int>(whole());
    {
      const std::string& c = cells[next++];
      char* end = nullptr;
      s.seed = std::strtoull(c.c_str(), &end, 10);
      if (c.empty() || *end != '\0') throw common::InputError(label, where, "expected the run's seed in column 2, got \"" + c + "\"");
    }
    s.family = cells[next++];
    s.kind = kind_from_name(cells[next++], label, where);
    s.q = real();
    s.noise_std = real();
    s.dropout_rate = real();
    s.speed_scale_error = real();
    s.speed_noise_std = real();
    s.steering_bias = real();
    s.steering_noise_std = real();
    s.wheelbase_error = real();
    s.initial_error = real();
    s.attack_start = optional_real();
    s.attack_size = real();
    s.attack_period = real();
    r.rmse_d = real();
    r.rmse_psi = real();
    r.rmse_theta = real();
    r.max_abs_d_after_onset = real();
    r.alarm_delay_s = optional_real();
    r.first_false_alarm_s = optional_real();
    r.chi_square_delay_s = optional_real();
    r.chi_square_first_false_alarm_s = optional_real();
    r.exposure_s = real();
    r.rejected_steps = static_cast<int>(whole());
    r.steps = static_cast<int>(whole());
    records.push_back(std::move(r));
  }
  return records;
}

CampaignIdentity identity_of(const models::Campaign& campaign, const models::GainsRecord& gains, const std::string& tool) {
  const models::Scenario& base = campaign.base;
  std::string path = base.path.closed ? "closed\n" : "open\n";
  for (const Eigen::Vector2d& w : base.path.waypoints) path += exact(w.x()) + " " + exact(w.y()) + "\n";
  CampaignIdentity identity{campaign.name, campaign.text_sha256, campaign.runs, base.duration, {}};
  identity.inputs = {{"campaign", campaign.text_sha256},
                     {"scenario", common::sha256_file_hex(base.source)},
                     {"model", base.model.source_sha256},
                     {"gains", gains.source_sha256},
                     {"path", common::sha256_hex(path)},
                     {"tool", common::sha256_hex(tool)}};
  return identity;
}

std::string differing_input(const CampaignIdentity& a, const CampaignIdentity& b) {
  for (const auto& input : a.inputs) {
    const std::string& name = input.first;  // not a structured binding: C++17 lambdas cannot capture one
    const auto other = std::find_if(b.inputs.begin(), b.inputs.end(), [&](const auto& entry) { return entry.first == name; });
    if (other == b.inputs.end() || other->second != input.second) return name;
  }
  for (const auto& entry : b.inputs) {
    if (std::none_of(a.inputs.begin(), a.inputs.end(), [&](const auto& mine) { return mine.first == entry.first; })) return entry.first;
  }
  return {};
}

std::string campaign_json(const CampaignIdentity& identity, int shard, int shards) {
  nlohmann::ordered_json j;
  j["campaign"] = identity.name;
  j["campaign_sha256"] = identity.campaign_sha256;
  j["runs"] = identity.runs;
  j["duration_s"] = identity.duration;
  for (const auto& [name, hash] : identity.inputs) j["inputs_sha256"][name] = hash;
  j["shard"] = shard;
  j["shards"] = shards;
  return j.dump(2) + "\n";
}

CampaignIdentity parse_campaign_json(const std::string& text, const std::string& label) {
  try {
    const nlohmann::ordered_json j = nlohmann::ordered_json::parse(text);  // the inputs keep their order
    CampaignIdentity identity;
    identity.name = j.at("campaign").get<std::string>();
    identity.campaign_sha256 = j.at("campaign_sha256").get<std::string>();
    identity.runs = j.at("runs").get<int>();
    identity.duration = j.at("duration_s").get<double>();
    for (const auto& [name, hash] : j.at("inputs_sha256").items()) identity.inputs.emplace_back(name, hash.get<std::string>());
    return identity;
  } catch (const std::exception& e) {
    throw common::InputError(label, "campaign", std::string("expected the campaign.json a campaign writes (") + e.what() + ")");
  }
}

double percentile(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return std::numeric_limits<double>::quiet_NaN();
  const double h = (static_cast<double>(sorted.size()) - 1.0) * p;
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

namespace {

nlohmann::ordered_json statistics(std::vector<double> values) {
  nlohmann::ordered_json j;
  std::sort(values.begin(), values.end());
  j["count"] = values.size();
  if (values.empty()) {
    j["median"] = nullptr, j["p95"] = nullptr, j["max"] = nullptr;
  } else {
    j["median"] = percentile(values, 0.5);
    j["p95"] = percentile(values, 0.95);
    j["max"] = values.back();
  }
  return j;
}

nlohmann::ordered_json group_summary(const std::vector<const RunRecord*>& rows) {
  std::vector<double> rmse_theta, rmse_d, max_d, delay, chi_delay, false_time, chi_false_time;
  int false_alarms = 0, chi_false_alarms = 0, attacked = 0, detected = 0, chi_detected = 0;
  double exposure = 0;
  for (const RunRecord* r : rows) {
    rmse_theta.push_back(r->rmse_theta);
    rmse_d.push_back(r->rmse_d);
    exposure += r->exposure_s;
    if (r->first_false_alarm_s) ++false_alarms, false_time.push_back(*r->first_false_alarm_s);
    if (r->chi_square_first_false_alarm_s) ++chi_false_alarms, chi_false_time.push_back(*r->chi_square_first_false_alarm_s);
    if (!r->setup.attack_start) continue;
    ++attacked;
    max_d.push_back(r->max_abs_d_after_onset);
    // A run whose alarm was already raised before the onset does not count as a detection.
    if (r->alarm_delay_s && !r->first_false_alarm_s) ++detected, delay.push_back(*r->alarm_delay_s);
    if (r->chi_square_delay_s && !r->chi_square_first_false_alarm_s) ++chi_detected, chi_delay.push_back(*r->chi_square_delay_s);
  }
  nlohmann::ordered_json j;
  j["runs"] = rows.size();
  j["attacked_runs"] = attacked;
  j["metrics"]["rmse_theta"] = statistics(rmse_theta);
  j["metrics"]["rmse_d"] = statistics(rmse_d);
  j["metrics"]["max_abs_d_after_onset"] = statistics(max_d);
  j["metrics"]["alarm_delay_s"] = statistics(delay);
  j["metrics"]["chi_square_delay_s"] = statistics(chi_delay);
  j["metrics"]["first_false_alarm_s"] = statistics(false_time);
  j["alarm"]["false_alarm_runs"] = false_alarms;
  j["alarm"]["detected_runs"] = detected;
  j["alarm"]["missed_runs"] = attacked - detected;
  // Exponential estimate with censoring: attack-free time watched / false alarms seen.
  j["alarm"]["watched_s"] = exposure;
  j["alarm"]["mean_time_to_false_alarm_s"] = false_alarms > 0 ? nlohmann::ordered_json(exposure / false_alarms) : nullptr;
  j["chi_square"]["false_alarm_runs"] = chi_false_alarms;
  j["chi_square"]["detected_runs"] = chi_detected;
  j["chi_square"]["missed_runs"] = attacked - chi_detected;
  return j;
}

}  // namespace

std::string summary_json(const CampaignIdentity& identity, std::vector<RunRecord> records) {
  sort_by_run(records);
  nlohmann::ordered_json j;
  j["campaign"] = identity.name;
  j["campaign_sha256"] = identity.campaign_sha256;
  j["runs"] = records.size();
  j["duration_s"] = identity.duration;
  std::vector<std::string> families;
  for (const RunRecord& r : records) {
    if (std::find(families.begin(), families.end(), r.setup.family) == families.end()) families.push_back(r.setup.family);
  }
  std::sort(families.begin(), families.end());
  std::vector<const RunRecord*> all;
  for (const RunRecord& r : records) all.push_back(&r);
  j["all"] = group_summary(all);
  for (const std::string& family : families) {
    std::vector<const RunRecord*> rows;
    for (const RunRecord& r : records) {
      if (r.setup.family == family) rows.push_back(&r);
    }
    j["families"][family] = group_summary(rows);
  }
  return j.dump(2) + "\n";
}

}  // namespace spoofguard::campaign
