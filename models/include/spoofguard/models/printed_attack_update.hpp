#pragma once
// The attack update (22) exactly as printed: it reads the true estimation error, which only a
// simulator knows (docs/math.md 4.2). Offered for comparison with the realizable form the runtime runs,
// selected by `attack_update = "oracle"` in a scenario; never a runtime feature.
#include <Eigen/Dense>

#include "spoofguard/models/model.hpp"

namespace spoofguard::models {

class PrintedAttackUpdate {
 public:
  PrintedAttackUpdate(const models::Model& model, const models::ObserverMatrices& matrices);

  /// theta^_{k+1} = theta^_k + Phi_a^T Xi (z~_{k+1} - G z~_k - Delta f_k)   (22), (23)
  /// with z~ = z - z^, G = Aa - K^-1 L^T Ca, Delta f_k = fa(z_k, u_k) - fa(z^_k, u_k).
  Eigen::VectorXd next(const Eigen::VectorXd& theta_hat, const Eigen::VectorXd& z,
                       const Eigen::VectorXd& z_hat, const Eigen::VectorXd& z_next,
                       const Eigen::VectorXd& z_hat_next, const Eigen::Vector2d& u) const;

  /// The true w_{k+1} of (9), from the noise-free output C x_k + Phi theta_k.
  Eigen::VectorXd next_filter_state(const Eigen::VectorXd& w, const Eigen::VectorXd& x,
                                    const Eigen::VectorXd& theta) const;

 private:
  Eigen::VectorXd augmented_nonlinearity(const Eigen::VectorXd& z, const Eigen::Vector2d& u) const;

  const models::Model& model_;
  models::AugmentedSystem system_;
  Eigen::MatrixXd error_matrix_;  // G of (23)
  Eigen::MatrixXd attack_gain_;   // Phi_a^T Xi
};

}  // namespace spoofguard::models
