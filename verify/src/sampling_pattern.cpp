// The sampling pattern of check `realizable` (docs/math.md 10.9): the modes of the Lyapunov function
// (the slow sources' counters), the transitions between them, and the masked joint error J(D, S).
#include "spoofguard/verify/sampling_pattern.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <string>
#include <vector>

#include "spoofguard/common/error.hpp"
#include "spoofguard/verify/identifiability.hpp"
#include "spoofguard/verify/realizable.hpp"

namespace spoofguard::verify {
namespace {

using Eigen::MatrixXd;

// The slow sources: channels grouped by period (> 1), in increasing period.
void group_sources(const models::Model& model, SamplingPattern& pattern) {
  std::map<int, std::vector<int>> by_period;
  const std::vector<int> periods = model.channel_periods();
  for (std::size_t j = 0; j < periods.size(); ++j) {
    if (periods[j] > 1) by_period[periods[j]].push_back(static_cast<int>(j));
  }
  for (const auto& [period, channels] : by_period) {
    pattern.source_period.push_back(period);
    pattern.source_channels.push_back(channels);
  }
}

// Mode index <-> counters (mixed radix, the first source fastest).
std::vector<int> counters_of(int mode, const std::vector<int>& periods) {
  std::vector<int> g(periods.size());
  for (std::size_t s = 0; s < periods.size(); ++s) {
    g[s] = mode % periods[s];
    mode /= periods[s];
  }
  return g;
}

int mode_of(const std::vector<int>& g, const std::vector<int>& periods) {
  int mode = 0;
  for (std::size_t s = periods.size(); s-- > 0;) mode = mode * periods[s] + g[s];
  return mode;
}

std::vector<bool> mask(const models::Model& model, const SamplingPattern& pattern, unsigned sampled_sources) {
  const std::vector<int> periods = model.channel_periods();
  std::vector<bool> sampled(periods.size());
  for (std::size_t j = 0; j < periods.size(); ++j) sampled[j] = periods[j] == 1;
  for (std::size_t s = 0; s < pattern.source_channels.size(); ++s) {
    if ((sampled_sources >> s) & 1U) {
      for (int j : pattern.source_channels[s]) sampled[static_cast<std::size_t>(j)] = true;
    }
  }
  return sampled;
}

std::string channel_list(const std::vector<int>& channels) {
  std::string out;
  for (int j : channels) out += (out.empty() ? "" : ", ") + std::to_string(j + 1);
  return out;
}

// The sources in words, e.g. "channels 3, 4 every 4 steps or sooner; the rest every step".
std::string describe_pattern(const SamplingPattern& pattern, int channels) {
  if (pattern.source_period.empty()) return "every channel every step";
  std::string out;
  std::size_t slow_channels = 0;
  for (std::size_t s = 0; s < pattern.source_period.size(); ++s) {
    out += (s == 0 ? "" : "; ") + std::string("channel") + (pattern.source_channels[s].size() > 1 ? "s " : " ") +
           channel_list(pattern.source_channels[s]) + " every " + std::to_string(pattern.source_period[s]) +
           " steps or sooner";
    slow_channels += pattern.source_channels[s].size();
  }
  // every channel slow (a halved dt doubles every period): no "rest" to name
  const bool every_channel_slow = slow_channels == static_cast<std::size_t>(channels);
  return every_channel_slow ? out : out + "; the rest every step";
}

double pattern_spectral_radius(const MatrixXd& J) {
  return Eigen::EigenSolver<MatrixXd>(J, false).eigenvalues().cwiseAbs().maxCoeff();
}

}  // namespace

int sampling_mode_count(const models::Model& model) {
  SamplingPattern pattern;
  group_sources(model, pattern);
  long long count = 1;
  for (int p : pattern.source_period) count = std::min<long long>(count * p, kMaxSamplingModes + 1);
  return static_cast<int>(count);
}

SamplingPattern sampling_pattern(const models::Model& model) {
  SamplingPattern pattern;
  group_sources(model, pattern);
  pattern.mode_count = sampling_mode_count(model);
  if (pattern.mode_count > kMaxSamplingModes) {
    throw common::InternalError("verify/sampling_pattern: more than " + std::to_string(kMaxSamplingModes) + " modes");
  }
  const std::vector<int>& periods = pattern.source_period;
  const std::size_t sources = periods.size();
  const unsigned all = (1U << sources) - 1U;
  // mode 0 -> 0 with every source sampled first: with no slow source it is the only transition
  pattern.transitions.push_back({0, 0, mask(model, pattern, all)});
  for (int mode = 0; mode < pattern.mode_count; ++mode) {
    const std::vector<int> g = counters_of(mode, periods);
    for (unsigned subset = 0; subset <= all; ++subset) {
      if (mode == 0 && subset == all) continue;  // already first
      std::vector<int> next = g;
      bool allowed = true;
      for (std::size_t s = 0; s < sources; ++s) {
        if ((subset >> s) & 1U) {
          next[s] = 0;
        } else if (g[s] + 1 < periods[s]) {
          next[s] = g[s] + 1;
        } else {
          allowed = false;  // the source would be missing for p steps in a row
        }
      }
      if (allowed) pattern.transitions.push_back({mode, mode_of(next, periods), mask(model, pattern, subset)});
    }
  }
  // the periodic pattern: source s sampled when its counter reaches p - 1 (every p-th step)
  int length = 1;
  for (int p : periods) length = std::lcm(length, p);
  for (int k = 0; k < length; ++k) {
    unsigned subset = 0;
    for (std::size_t s = 0; s < sources; ++s) {
      if ((k + 1) % periods[s] == 0) subset |= 1U << s;
    }
    pattern.periodic_schedule.push_back(mask(model, pattern, subset));
  }
  pattern.description = describe_pattern(pattern, model.m());
  return pattern;
}

std::string sampling_description(const models::Model& model) {
  SamplingPattern pattern;
  group_sources(model, pattern);
  return describe_pattern(pattern, model.m());
}

models::Model masked_model(const models::Model& model, const std::vector<bool>& sampled) {
  models::Model out = model;
  for (std::size_t j = 0; j < sampled.size(); ++j) {
    if (sampled[j]) continue;
    out.C.row(static_cast<Eigen::Index>(j)).setZero();
    out.Phi.row(static_cast<Eigen::Index>(j)).setZero();
  }
  return out;
}

MatrixXd masked_correction_gain(const MatrixXd& correction_gain, const std::vector<bool>& sampled) {
  MatrixXd out = correction_gain;
  for (std::size_t j = 0; j < sampled.size(); ++j) {
    if (!sampled[j]) out.col(static_cast<Eigen::Index>(j)).setZero();
  }
  return out;
}

MatrixXd sampled_joint_error_matrix(const models::Model& model, const MatrixXd& correction_gain,
                                    const MatrixXd& attack_gain, const MatrixXd& f_jacobian,
                                    const std::vector<bool>& sampled) {
  if (sampled.size() != static_cast<std::size_t>(model.m())) {
    throw common::InternalError("verify/sampling_pattern: expected one sampled flag per output channel");
  }
  if (std::all_of(sampled.begin(), sampled.end(), [](bool s) { return s; })) {
    return joint_error_matrix(model, correction_gain, attack_gain, f_jacobian);
  }
  // A_ft D_S C, A_ft D_S Phi, Gamma_w A_ft D_S (C, Phi), M D_S: D_S applied to C, Phi and M's columns
  return joint_error_matrix(masked_model(model, sampled), masked_correction_gain(correction_gain, sampled),
                            attack_gain, f_jacobian);
}

double periodic_quotient_radius(const QuotientGeometry& geometry, const MatrixXd& correction_gain,
                                const MatrixXd& attack_gain) {
  if (geometry.periodic_schedule.empty()) {
    throw common::InternalError("verify/sampling_pattern: more than " + std::to_string(kMaxSamplingModes) + " modes");
  }
  const MatrixXd& U = geometry.complement;
  const double steps = static_cast<double>(geometry.periodic_schedule.size());
  double radius = 0;
  for (const MatrixXd& D : geometry.cycle_linearizations) {
    MatrixXd product = MatrixXd::Identity(U.cols(), U.cols());
    for (std::size_t k = 0; k < geometry.periodic_schedule.size(); ++k) {
      // J(D, S_k) of the masked model (sampled_joint_error_matrix without copying the model)
      const std::vector<bool>& sampled = geometry.periodic_schedule[k];
      const MatrixXd J = joint_error_matrix(geometry.periodic_models[k], masked_correction_gain(correction_gain, sampled),
                                            attack_gain, D);
      product = U.transpose() * J * U * product;
    }
    radius = std::max(radius, std::pow(pattern_spectral_radius(product), 1.0 / steps));
  }
  return radius;
}

double periodic_quotient_radius(const models::Model& model, const MatrixXd& correction_gain,
                                const MatrixXd& attack_gain, int vertex_count) {
  return periodic_quotient_radius(quotient_geometry(model, vertex_count), correction_gain, attack_gain);
}

}  // namespace spoofguard::verify
