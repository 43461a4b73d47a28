#pragma once
// The random disturbances of a scenario (docs/scenarios.md): measurement noise, dropouts and the
// odometry error, each from its own stream of the scenario seed. Public so that a second route (a
// test's own loop over runtime::ControlLoop) draws the very samples the simulator draws.
#include <Eigen/Dense>
#include <cstdint>
#include <random>
#include <vector>

#include "spoofguard/models/scenario.hpp"

namespace spoofguard::sim {

/// One object per run, called once per step in the simulator's order: add_measurement_noise(y_k),
/// dropped(k), remove_unsampled(k, y_k), then measured_input(u_k) for the odometry of the interval [k, k+1]. Switching one
/// disturbance on does not change the samples of another (separate streams and distributions).
class Disturbances {
 public:
  /// Keeps a reference to the scenario: it must outlive this object.
  explicit Disturbances(const models::Scenario& scenario);
  Disturbances(const models::Scenario&& scenario) = delete;

  /// y += noise_std .* N(0, 1) per output whose std is positive.
  void add_measurement_noise(Eigen::VectorXd& y);
  /// True when the sample of this step is lost (a burst of dropouts started at this or an earlier
  /// step). Never at step 0: the observer initializes from y_0.
  bool dropped(int step);
  /// NaN in the channels of y with no sample at this step: not due by their sample period and phase
  /// (Scenario::channel_due), or lost to a burst of their own dropouts (ChannelSampling::dropouts,
  /// one stream per channel, drawn at every step > 0 whether or not the channel is due, so that the
  /// dropouts depend neither on the periods nor on another channel's dropouts). Never at step 0.
  void remove_unsampled(int step, Eigen::VectorXd& y);
  /// What the odometry reports for the applied input u = (v, delta) over one interval: speed scale
  /// error and noise, steering bias and noise ([odometry]); u itself without odometry error.
  Eigen::Vector2d measured_input(const Eigen::Vector2d& u);

 private:
  const models::Scenario& scenario_;
  std::mt19937_64 measurement_, dropout_, odometry_;
  std::vector<std::mt19937_64> channel_dropout_;  // per channel: channel j's rate moves no other's draws
  // One distribution per stream: std::normal_distribution caches the second value of each pair it
  // draws, so a shared one would hand a sample of one stream to the other.
  std::normal_distribution<double> measurement_normal_{0.0, 1.0}, odometry_normal_{0.0, 1.0};
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  int dropout_left_ = 0;
  std::vector<int> channel_dropout_left_;  // per channel, as dropout_left_
};

}  // namespace spoofguard::sim
