#pragma once
// The sampling pattern a model file declares ([sensors] sample_period) as check `realizable` uses
// it (docs/math.md 10.9): channels with the same period form one source sampled together; each slow
// source (period p > 1 steps) has a counter g = 0 .. p - 1, the steps since its last sample, and the
// modes of the Lyapunov function are the tuples of counters. A step from mode g either samples a
// source (its counter goes to 0) or, when g < p - 1 for it, does not (g + 1): every sequence in
// which no source is missing for more than p - 1 consecutive steps is a path of these transitions.
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "spoofguard/models/model.hpp"

namespace spoofguard::verify {

/// One step of the pattern: from mode `from` to mode `to`, with the output channels it samples.
struct SamplingTransition {
  int from = 0, to = 0;
  std::vector<bool> sampled;  ///< per output channel (m)
};

struct SamplingPattern {
  std::vector<int> source_period;                  ///< per slow source, in steps (> 1)
  std::vector<std::vector<int>> source_channels;   ///< its channels (0-based)
  int mode_count = 1;                              ///< the product of the slow sources' periods
  std::vector<SamplingTransition> transitions;     ///< every allowed step (mode 0 -> 0, all sampled, first)
  /// the periodic pattern over the least common multiple of the periods, from mode 0 (each source
  /// sampled every p-th step): the channels sampled at each of its steps
  std::vector<std::vector<bool>> periodic_schedule;
  std::string description;                         ///< in words, e.g. "channels 3, 4 every 4 steps"
  bool every_step() const { return mode_count == 1; }
};

/// Above this many modes the check is inconclusive (the program grows with modes times transitions).
inline constexpr int kMaxSamplingModes = 64;

/// The pattern of model.channel_periods(). Throws common::InternalError when it has more than
/// kMaxSamplingModes modes (callers check sampling_mode_count first).
SamplingPattern sampling_pattern(const models::Model& model);
/// The product of the slow sources' periods (saturated at kMaxSamplingModes + 1).
int sampling_mode_count(const models::Model& model);
/// SamplingPattern::description of the declared pattern, also when it has too many modes to build.
std::string sampling_description(const models::Model& model);

/// J(D, S) of docs/math.md 10.9: the joint error matrix (D22) with state block A + D and the
/// innovation and the residual of the channels not in `sampled` set to 0 (C, Phi rows and M's
/// columns of those channels zeroed: an exact operation). All sampled: joint_error_matrix itself.
Eigen::MatrixXd sampled_joint_error_matrix(const models::Model& model, const Eigen::MatrixXd& correction_gain,
                                           const Eigen::MatrixXd& attack_gain, const Eigen::MatrixXd& f_jacobian,
                                           const std::vector<bool>& sampled);
/// The model and gains with the channels not in `sampled` masked (what sampled_joint_error_matrix
/// builds J from), for the rounding bounds that rebuild J from absolute values.
models::Model masked_model(const models::Model& model, const std::vector<bool>& sampled);
Eigen::MatrixXd masked_correction_gain(const Eigen::MatrixXd& correction_gain, const std::vector<bool>& sampled);

/// The largest over the polygon's vertices and its center D = 0 (generic: D = 0 only) of
/// rho(product of U^T J(D, S_k) U over periodic_schedule)^(1 / its length): a lower bound on every
/// rate Theorem R can certify under the pattern (the periodic pattern at a fixed D is one of the
/// sequences covered). Every channel at period 1: the largest spectral radius of the quotient.
double periodic_quotient_radius(const models::Model& model, const Eigen::MatrixXd& correction_gain,
                                const Eigen::MatrixXd& attack_gain, int vertex_count);

}  // namespace spoofguard::verify
