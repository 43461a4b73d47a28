#include "spoofguard/models/printed_attack_update.hpp"

namespace spoofguard::models {

PrintedAttackUpdate::PrintedAttackUpdate(const models::Model& model,
                                         const models::ObserverMatrices& matrices)
    : model_(model),
      system_(models::augment(model)),
      error_matrix_(system_.Aa - matrices.correction_gain * system_.Ca),
      attack_gain_(matrices.attack_gain) {}

Eigen::VectorXd PrintedAttackUpdate::augmented_nonlinearity(const Eigen::VectorXd& z,
                                                            const Eigen::Vector2d& u) const {
  Eigen::VectorXd fa = Eigen::VectorXd::Zero(model_.p());
  fa.head(model_.n()) = models::nonlinearity(model_, z.head(model_.n()), u);
  return fa;
}

Eigen::VectorXd PrintedAttackUpdate::next(const Eigen::VectorXd& theta_hat, const Eigen::VectorXd& z,
                                          const Eigen::VectorXd& z_hat, const Eigen::VectorXd& z_next,
                                          const Eigen::VectorXd& z_hat_next,
                                          const Eigen::Vector2d& u) const {
  const Eigen::VectorXd error = z - z_hat;
  const Eigen::VectorXd error_next = z_next - z_hat_next;
  const Eigen::VectorXd delta_f = augmented_nonlinearity(z, u) - augmented_nonlinearity(z_hat, u);
  return theta_hat + attack_gain_ * (error_next - error_matrix_ * error - delta_f);
}

Eigen::VectorXd PrintedAttackUpdate::next_filter_state(const Eigen::VectorXd& w, const Eigen::VectorXd& x,
                                                       const Eigen::VectorXd& theta) const {
  const Eigen::Index m = model_.m();
  return (Eigen::MatrixXd::Identity(m, m) - system_.A_ft) * w + system_.A_ft * (model_.C * x + model_.Phi * theta);
}

}  // namespace spoofguard::models
