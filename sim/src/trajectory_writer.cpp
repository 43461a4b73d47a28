#include <nlohmann/json.hpp>

#include "spoofguard/common/number_text.hpp"
#include "spoofguard/sim/simulation_output.hpp"
#include "spoofguard/common/number_text.hpp"

namespace spoofguard::sim {

namespace {

/// 17 significant digits: enough to replay a double exactly.
void append_number(std::string& out, double value) { out += common::text::exact(value); }

}  // namespace

std::string path_csv(const SimulationResult& result) {
  std::string out = "x,y\n";
  for (std::size_t i = 0; i < result.path_x.size(); ++i) {
    append_number(out, result.path_x[i]);
    out += ',';
    append_number(out, result.path_y[i]);
    out += '\n';
  }
  return out;
}

std::string trajectory_csv(const SimulationResult& result) {
  std::string out;
  out.reserve(result.rows() * result.columns.size() * 24 + 256);
  for (std::size_t c = 0; c < result.column_names.size(); ++c) {
    if (c > 0) out += ',';
    out += result.column_names[c];
  }
  out += '\n';
  for (std::size_t r = 0; r < result.rows(); ++r) {
    for (std::size_t c = 0; c < result.columns.size(); ++c) {
      if (c > 0) out += ',';
      append_number(out, result.columns[c][r]);
    }
    out += '\n';
  }
  return out;
}

std::string metrics_json(const SimulationResult& result, const std::string& scenario_name) {
  const SimulationMetrics& m = result.metrics;
  nlohmann::ordered_json json;
  json["scenario"] = scenario_name;
  json["rmse_d"] = m.rmse_d;
  json["rmse_psi"] = m.rmse_psi;
  for (std::size_t i = 0; i < m.rmse_theta.size(); ++i) {
    json["rmse_theta" + std::to_string(i + 1)] = m.rmse_theta[i];
  }
  json["max_abs_d_after_onset"] = m.max_abs_d_after_onset;
  json["alarm_delay_s"] = m.alarm_delay_s ? nlohmann::ordered_json(*m.alarm_delay_s) : nullptr;
  json["false_alarm_steps"] = m.false_alarm_steps;
  json["measurement_rejected_steps"] = m.measurement_rejected_steps;
  json["path_end_reached"] = m.path_end_reached;
  json["steps"] = m.steps;
  json["sim_wall_s"] = m.sim_wall_s;
  json["mean_step_ns"] = m.mean_step_ns;
  return json.dump(2) + "\n";
}

}  // namespace spoofguard::sim
