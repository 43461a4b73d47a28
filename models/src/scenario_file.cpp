// Scenario files: work in progress (the full loader lands in the next commit).
#include <limits>
#include <stdexcept>

#include "spoofguard/models/scenario.hpp"

namespace spoofguard::models {
double Scenario::attack_onset() const { return std::numeric_limits<double>::infinity(); }
Eigen::VectorXd Scenario::attack_at(double) const { return Eigen::VectorXd::Zero(static_cast<Eigen::Index>(attack.size())); }
Scenario load_scenario(const std::filesystem::path&) { throw std::logic_error("load_scenario: not implemented yet"); }
}  // namespace spoofguard::models
