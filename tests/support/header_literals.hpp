#pragma once
// Test helpers that read an emitted gains header and record independently of the emitter:
// the header's numeric literals are parsed from its text with strtod, the record's numbers with
// nlohmann, and both are compared bit for bit (memcmp of the doubles), in the field order of
// runtime::Gains.
#include <cstring>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "spoofguard/runtime/gains.hpp"

namespace spoofguard::test_support {

struct Literal {
  std::string text;  // as written in the header
  double value;      // strtod(text)
};

/// The numeric literals of the kGains initializer, in order (comments stripped, identifiers
/// skipped). Fails the calling test (ADD_FAILURE) if the initializer cannot be found.
std::vector<Literal> header_literals(const std::string& header_text);

/// The record's numbers in the field order of runtime::Gains: derived.dt, derived.A, derived.C,
/// derived.Phi, derived.A_ft, derived.correction_gain, derived.attack_gain,
/// derived.initial_state_map (row-major), vehicle{wheelbase, v_max, delta_max},
/// controller{k_d, k_psi}, alarm{threshold, clear_threshold, on_steps, off_steps}.
std::vector<double> record_numbers(const nlohmann::json& record);

inline bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

/// The bytes of a file; fails the calling test (EXPECT) when it cannot be opened.
std::string read_text_file(const std::string& file);

/// Expects the header's kGains literals, the record's numbers and `object_numbers` (the compiled
/// object, gains_numbers(kGains<double>)) to be the same doubles bit for bit, field by field.
void expect_bit_identical(const std::string& header_text, const nlohmann::json& record,
                          const std::vector<double>& object_numbers);

template <int N, int M, int Q>
std::vector<double> gains_numbers(const runtime::Gains<double, N, M, Q>& g) {
  std::vector<double> out;
  out.push_back(g.dt);
  auto add = [&out](const auto& matrix) {
    for (const auto& row : matrix) {
      for (double x : row) out.push_back(x);
    }
  };
  add(g.A);
  add(g.C);
  add(g.Phi);
  add(g.A_ft);
  add(g.correction_gain);
  add(g.attack_gain);
  add(g.initial_state_map);
  out.push_back(g.vehicle.wheelbase);
  out.push_back(g.vehicle.v_max);
  out.push_back(g.vehicle.delta_max);
  out.push_back(g.controller.k_d);
  out.push_back(g.controller.k_psi);
  out.push_back(g.alarm.threshold);
  out.push_back(g.alarm.clear_threshold);
  out.push_back(static_cast<double>(g.alarm.on_steps));
  out.push_back(static_cast<double>(g.alarm.off_steps));
  return out;
}

}  // namespace spoofguard::test_support
