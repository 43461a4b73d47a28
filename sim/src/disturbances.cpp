#include "spoofguard/sim/disturbances.hpp"

#include <limits>

namespace spoofguard::sim {

namespace {

/// The stream `kind` of the scenario seed (0 measurement, 1 dropouts, 2 odometry, 3 + j the dropouts
/// of channel j).
std::mt19937_64 stream(std::uint64_t seed, std::uint64_t kind) {
  std::seed_seq sequence{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                         static_cast<std::uint32_t>(kind)};
  return std::mt19937_64(sequence);
}

}  // namespace

Disturbances::Disturbances(const models::Scenario& scenario)
    : scenario_(scenario),
      measurement_(scenario.noise_seed),
      dropout_(stream(scenario.noise_seed, 1)),
      odometry_(stream(scenario.noise_seed, 2)),
      channel_dropout_left_(scenario.channels.size(), 0) {
  for (std::size_t j = 0; j < scenario.channels.size(); ++j) {
    channel_dropout_.push_back(stream(scenario.noise_seed, 3 + j));
  }
}

void Disturbances::add_measurement_noise(Eigen::VectorXd& y) {
  for (Eigen::Index i = 0; i < y.size(); ++i) {
    if (scenario_.noise_std(i) > 0) y(i) += scenario_.noise_std(i) * measurement_normal_(measurement_);
  }
}

bool Disturbances::dropped(int step) {
  if (scenario_.dropouts.rate <= 0 || step == 0) return false;
  if (dropout_left_ == 0 && uniform_(dropout_) < scenario_.dropouts.rate) dropout_left_ = scenario_.dropouts.burst_steps;
  if (dropout_left_ == 0) return false;
  --dropout_left_;
  return true;
}

void Disturbances::remove_unsampled(int step, Eigen::VectorXd& y) {
  if (step == 0) return;
  for (std::size_t i = 0; i < scenario_.channels.size(); ++i) {
    const Eigen::Index channel = static_cast<Eigen::Index>(i);
    const models::Dropouts& d = scenario_.channels[i].dropouts;
    bool lost = false;
    if (d.rate > 0) {
      int& left = channel_dropout_left_[i];
      if (left == 0 && uniform_(channel_dropout_[i]) < d.rate) left = d.burst_steps;
      if (left > 0) {
        --left;
        lost = true;
      }
    }
    if (lost || !scenario_.channel_due(channel, step)) y(channel) = std::numeric_limits<double>::quiet_NaN();
  }
}

Eigen::Vector2d Disturbances::measured_input(const Eigen::Vector2d& u) {
  const models::OdometryError& e = scenario_.odometry;
  if (!e.any()) return u;
  Eigen::Vector2d measured((1.0 + e.speed_scale_error) * u(0), u(1) + e.steering_bias);
  if (e.speed_noise_std > 0) measured(0) += e.speed_noise_std * odometry_normal_(odometry_);
  if (e.steering_noise_std > 0) measured(1) += e.steering_noise_std * odometry_normal_(odometry_);
  return measured;
}

}  // namespace spoofguard::sim
