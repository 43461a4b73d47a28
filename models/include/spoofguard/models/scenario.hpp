#pragma once
// Scenario files (docs/scenarios.md): path, initial state, attack profile, plant options.
#include <Eigen/Dense>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "spoofguard/models/model.hpp"

namespace spoofguard::models {

enum class Feedback { kMeasurement, kObserver };
enum class Integration { kDiscrete, kRk4 };
enum class AttackUpdate { kRealizable, kOracle };  // oracle = printed (22), reads the simulated truth

/// One additive component of an attack channel theta_j(t). All components are zero before `start`.
struct AttackComponent {
  enum class Kind { kRamp, kSine, kStep } kind = Kind::kRamp;
  double start = 0;      // [s]
  double duration = 0;   // ramp: time to reach amplitude (smoothstep, C1: no jump in value or rate)
  double amplitude = 0;  // [m]
  double period = 0;     // sine: [s]; value amplitude * sin(2 pi (t - start) / period), faded in
  double fade_in = 0;    // sine: amplitude grows smoothly from 0 over fade_in seconds
};
struct AttackChannel {
  std::vector<AttackComponent> components;
};

struct PathSpec {
  bool closed = false;
  std::vector<Eigen::Vector2d> waypoints;  // after expanding segments, spacing <= path.spacing
};

struct Scenario {
  std::string name;
  std::filesystem::path source;
  std::filesystem::path model_file;  // resolved relative to the scenario file
  std::filesystem::path gains_file;  // default gains record (resolved), may be empty
  Model model;                       // loaded from model_file
  double duration = 0;               // [s]
  Feedback feedback = Feedback::kObserver;
  AttackUpdate attack_update = AttackUpdate::kRealizable;
  Integration integration = Integration::kDiscrete;
  int rk4_substeps = 10;
  Eigen::VectorXd initial_state;     // true x_0 (n)
  Eigen::VectorXd initial_prior;     // observer prior for components C does not measure (n)
  Eigen::VectorXd noise_std;         // per output channel (m), zeros = noise-free
  std::uint64_t noise_seed = 1;
  PathSpec path;
  std::vector<AttackChannel> attack; // q channels
  double attack_onset() const;       // earliest start of any component (+inf if none)
  Eigen::VectorXd attack_at(double t) const;  // theta(t), q entries
};

/// Reads and validates a scenario and the model it names; throws InputError (file, key, expected).
Scenario load_scenario(const std::filesystem::path& file);

}  // namespace spoofguard::models
