#pragma once
// The margin problem of spoofguard-synth (docs/synth.md, "Formulation"): LMI (27) as an affine
// matrix function of the decision variables x = (K, L, the free multipliers), normalized by
// k_min I <= K <= k_max I, and the problem
//     maximize t  subject to  M(x) + t I <= 0,  K(x) - k_min I >= 0,  k_max I - K(x) >= 0,
//                             multiplier_min <= epsilon_i <= multiplier_max (free ones).
// M(x) is assembled by verify::assemble_lmi27, so synth and verify share one definition of (27).
// A free nu is not a variable here: it only adds nu to the (1,1) block, so it only costs margin;
// the problem fixes it at 0 and synth then gives it half the margin (M + (t/2) I <= 0 remains).
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "spoofguard/models/model.hpp"
#include "spoofguard/verify/lmi.hpp"

namespace spoofguard::synth {

/// The normalization of the homogeneous LMI and the box of the free multipliers. Defaults are
/// those of a model file without a [synthesis] table (docs/model-format.md).
struct Normalization {
  double k_min = 1e-3;           ///< delta: K >= delta I
  double k_max = 1.0;            ///< kappa: K <= kappa I
  double multiplier_min = 1e-8;  ///< free epsilon_i >= this
  double multiplier_max = 1e3;   ///< free epsilon_i <= this
  /// 0 < k_min < k_max and 0 < multiplier_min < multiplier_max, all finite; otherwise throws
  /// common::InvalidOption naming the field ("Normalization::k_max").
  void validate() const;
};

/// One term sigma B^T D C of the derivative of M(x) (see margin_problem.cpp).
struct LmiTerm;

class MarginProblem {
 public:
  /// `constants`: rho, beta, eta and the fixed multipliers (a free one's value is ignored; a free
  /// nu is held at 0). Throws common::InvalidOption for an inconsistent normalization
  /// (Normalization::validate) and common::InternalError when Aa is not p x p or Ca not m x p.
  MarginProblem(models::AugmentedSystem system, const verify::LmiConstants& constants,
                const verify::FreeMultipliers& free, const Normalization& normalization);
  ~MarginProblem();
  MarginProblem(const MarginProblem&);
  MarginProblem& operator=(const MarginProblem&);

  Eigen::Index p() const { return p_; }
  Eigen::Index m() const { return m_; }
  /// Number of decision variables: p (p + 1) / 2 entries of K (upper triangle, row by row), m p
  /// entries of L (row-major), then epsilon1 and epsilon2 when free. t is not among them.
  Eigen::Index size() const { return size_; }
  Eigen::Index lmi_rows() const { return 3 * p_; }
  const models::AugmentedSystem& system() const { return system_; }
  const Normalization& normalization() const { return normalization_; }
  const verify::FreeMultipliers& free() const { return free_; }
  /// Index in x of epsilon1 / epsilon2, or -1 when fixed.
  Eigen::Index epsilon1_index() const { return epsilon1_index_; }
  Eigen::Index epsilon2_index() const { return epsilon2_index_; }
  /// Human-readable name of variable i: "K(0,1)", "L(1,4)", "epsilon1".
  std::string variable_name(Eigen::Index i) const;

  Eigen::VectorXd encode(const Eigen::MatrixXd& K, const Eigen::MatrixXd& L,
                         const verify::LmiConstants& constants) const;
  Eigen::MatrixXd K(const Eigen::VectorXd& x) const;  ///< symmetric p x p
  Eigen::MatrixXd L(const Eigen::VectorXd& x) const;  ///< m x p
  /// The constants of (27) at x: free epsilons from x, a free nu at 0.
  verify::LmiConstants constants(const Eigen::VectorXd& x) const;

  /// M(x) of (27), 3p x 3p (verify::assemble_lmi27).
  Eigen::MatrixXd lmi(const Eigen::VectorXd& x) const;
  /// F_i = dM/dx_i (constant: M is affine), 3p x 3p.
  Eigen::MatrixXd lmi_direction(Eigen::Index i) const;
  /// (tr(Z F_i))_i for a symmetric 3p x 3p Z: the adjoint of x -> M(x) - M(0).
  Eigen::VectorXd lmi_adjoint(const Eigen::MatrixXd& Z) const;
  /// (tr(W F_i W F_j))_ij for a symmetric 3p x 3p W: the Hessian of -log det(-(M(x) + t I)) in x
  /// when W = (-(M + t I))^-1 (docs/synth.md). size() x size(), symmetric.
  Eigen::MatrixXd lmi_quadratic_form(const Eigen::MatrixXd& W) const;
  /// (tr(Z E_i))_i with E_i = dK/dx_i, for a symmetric p x p Z (zero on L and the multipliers).
  Eigen::VectorXd k_adjoint(const Eigen::MatrixXd& Z) const;
  /// (tr(W E_i W E_j))_ij for a symmetric p x p W (nonzero only on the K block).
  Eigen::MatrixXd k_quadratic_form(const Eigen::MatrixXd& W) const;

  /// A strictly feasible start: K = (k_min + k_max)/2 I, L = 0, free epsilons at k_max (clamped
  /// into their box); then t = -lambda_max(M(x)) - k_max is strictly feasible.
  Eigen::VectorXd start() const;

 private:
  models::AugmentedSystem system_;
  verify::LmiConstants constants_;
  verify::FreeMultipliers free_;
  Normalization normalization_;
  Eigen::Index p_ = 0, m_ = 0, size_ = 0;
  Eigen::Index epsilon1_index_ = -1, epsilon2_index_ = -1;
  std::vector<LmiTerm> terms_;            // the K and L terms of dM
  Eigen::MatrixXd epsilon1_direction_;    // dM/d epsilon1 (when free)
  Eigen::MatrixXd epsilon2_direction_;    // dM/d epsilon2 (when free)
  Eigen::MatrixXi k_index_;               // variable index of K(i, j) (symmetric)
};

}  // namespace spoofguard::synth
