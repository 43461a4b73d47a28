// The margin problem: LMI (27) as an affine function of x = (K, L, free multipliers), with its
// adjoint and the quadratic form tr(W F_i W F_j) that Ipopt's exact Hessian needs (docs/synth.md).
//
// The K and L part of dM is written as a sum of terms sigma B^T D C, D one of dK (p x p), dL^T
// (p x m) or dL (m x p), with E_b (p x 3p) selecting block row b of (27):
//   E1^T dK (-E1)                  (1,1): -dK
//   E2^T dK (E2 + Aa E1)           (2,2): dK and (2,1): dK Aa          (P = K Aa - L^T Ca)
//   E3^T dK (-E3 + Aa E1)          (3,3): -dK and (3,1): dK Aa
//   (Aa E1)^T dK (E2 + E3)         (1,2), (1,3): Aa^T dK = (dK Aa)^T
//   (E2 + E3)^T dL^T (-Ca E1)      (2,1), (3,1): -dL^T Ca
//   (Ca E1)^T dL (-(E2 + E3))      (1,2), (1,3): -Ca^T dL
// Then tr(W dM1 W dM2) = sum_{t,s} tr(D1_t Z_ts D2_s Z_st) with Z_ts = C_t W B_s^T, so the
// coefficient of D1_t(i,j) D2_s(k,l) is Z_ts(j,k) Z_st(l,i): the Hessian costs O(p^4), not the
// O(size^2 p^2) of forming W F_i W for every variable.
#include "spoofguard/synth/margin_problem.hpp"
#include "spoofguard/common/error.hpp"
#include "spoofguard/common/number_text.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <string>
#include <utility>


namespace spoofguard::synth {

struct LmiTerm {
  enum class Variable { kK, kLTransposed, kL };
  Variable variable = Variable::kK;
  Eigen::MatrixXd B;  // rows of D x 3p
  Eigen::MatrixXd C;  // columns of D x 3p
};

namespace {

Eigen::MatrixXd selector(Eigen::Index p, int block) {  // E_b: p x 3p
  Eigen::MatrixXd E = Eigen::MatrixXd::Zero(p, 3 * p);
  E.block(0, block * p, p, p).setIdentity();
  return E;
}

}  // namespace

void Normalization::validate() const {
  auto require = [](bool holds, const char* field, const char* expected, double value) {
    if (!holds) throw common::InvalidOption(field, std::string(expected) + ", got " + common::text::exact(value));
  };
  require(std::isfinite(k_min) && k_min > 0, "Normalization::k_min", "expected 0 < k_min < k_max, finite", k_min);
  require(std::isfinite(k_max) && k_min < k_max, "Normalization::k_max", "expected 0 < k_min < k_max, finite", k_max);
  require(std::isfinite(multiplier_min) && multiplier_min > 0, "Normalization::multiplier_min",
          "expected 0 < multiplier_min < multiplier_max, finite", multiplier_min);
  require(std::isfinite(multiplier_max) && multiplier_min < multiplier_max, "Normalization::multiplier_max",
          "expected 0 < multiplier_min < multiplier_max, finite", multiplier_max);
}

MarginProblem::MarginProblem(models::AugmentedSystem system, const verify::LmiConstants& constants,
                             const verify::FreeMultipliers& free, const Normalization& normalization)
    : system_(std::move(system)), constants_(constants), free_(free), normalization_(normalization) {
  normalization_.validate();
  p_ = system_.Aa.rows();
  m_ = system_.Ca.rows();
  if (p_ == 0 || system_.Aa.cols() != p_ || system_.Ca.cols() != p_) {
    throw common::InternalError("synth/margin_problem: Aa is " + common::text::shape(system_.Aa) + " and Ca " +
                                common::text::shape(system_.Ca) + ", expected p x p and m x p with p > 0");
  }
  if (free_.nu) constants_.nu = 0.0;

  k_index_.resize(p_, p_);
  Eigen::Index index = 0;
  for (Eigen::Index i = 0; i < p_; ++i) {
    for (Eigen::Index j = i; j < p_; ++j) {
      k_index_(i, j) = k_index_(j, i) = static_cast<int>(index++);
    }
  }
  index += m_ * p_;
  if (free_.epsilon1) epsilon1_index_ = index++;
  if (free_.epsilon2) epsilon2_index_ = index++;
  size_ = index;

  const Eigen::MatrixXd E1 = selector(p_, 0), E2 = selector(p_, 1), E3 = selector(p_, 2);
  const Eigen::MatrixXd AaE1 = system_.Aa * E1;
  const Eigen::MatrixXd CaE1 = system_.Ca * E1;
  using V = LmiTerm::Variable;
  terms_ = {
      {V::kK, E1, -E1},
      {V::kK, E2, E2 + AaE1},
      {V::kK, E3, -E3 + AaE1},
      {V::kK, AaE1, E2 + E3},
      {V::kLTransposed, E2 + E3, -CaE1},
      {V::kL, CaE1, -(E2 + E3)},
  };
  // (35): c1 = nu + e1 rho + e2 beta, c2 = c3 = (eta e2 - e1)/2, c4 = -e2.
  const Eigen::MatrixXd E11 = E1.transpose() * E1, E22 = E2.transpose() * E2;
  const Eigen::MatrixXd E12 = E1.transpose() * E2 + E2.transpose() * E1;
  if (free_.epsilon1) epsilon1_direction_ = constants_.rho * E11 - 0.5 * E12;
  if (free_.epsilon2) epsilon2_direction_ = constants_.beta * E11 + 0.5 * constants_.eta * E12 - E22;
}

MarginProblem::~MarginProblem() = default;
MarginProblem::MarginProblem(const MarginProblem&) = default;
MarginProblem& MarginProblem::operator=(const MarginProblem&) = default;

std::string MarginProblem::variable_name(Eigen::Index i) const {
  if (i == epsilon1_index_) return "epsilon1";
  if (i == epsilon2_index_) return "epsilon2";
  const Eigen::Index k_count = p_ * (p_ + 1) / 2;
  if (i >= 0 && i < k_count) {
    for (Eigen::Index r = 0; r < p_; ++r) {
      for (Eigen::Index c = r; c < p_; ++c) {
        if (k_index_(r, c) == i) return "K(" + std::to_string(r) + "," + std::to_string(c) + ")";
      }
    }
  }
  if (i >= k_count && i < k_count + m_ * p_) {
    const Eigen::Index l = i - k_count;
    return "L(" + std::to_string(l / p_) + "," + std::to_string(l % p_) + ")";
  }
  throw common::InternalError("synth/margin_problem: variable_name: no variable " + std::to_string(i) + " of " +
                              std::to_string(size_));
}

Eigen::VectorXd MarginProblem::encode(const Eigen::MatrixXd& K, const Eigen::MatrixXd& L,
                                      const verify::LmiConstants& constants) const {
  if (K.rows() != p_ || K.cols() != p_ || L.rows() != m_ || L.cols() != p_) {
    throw common::InternalError("synth/margin_problem: encode got K " + common::text::shape(K) + " and L " +
                                common::text::shape(L) + ", expected p x p and m x p, p = " + std::to_string(p_) +
                                ", m = " + std::to_string(m_));
  }
  Eigen::VectorXd x(size_);
  for (Eigen::Index i = 0; i < p_; ++i) {
    for (Eigen::Index j = i; j < p_; ++j) x(k_index_(i, j)) = 0.5 * (K(i, j) + K(j, i));
  }
  const Eigen::Index offset = p_ * (p_ + 1) / 2;
  for (Eigen::Index r = 0; r < m_; ++r) {
    for (Eigen::Index c = 0; c < p_; ++c) x(offset + r * p_ + c) = L(r, c);
  }
  if (epsilon1_index_ >= 0) x(epsilon1_index_) = constants.epsilon1;
  if (epsilon2_index_ >= 0) x(epsilon2_index_) = constants.epsilon2;
  return x;
}

Eigen::MatrixXd MarginProblem::K(const Eigen::VectorXd& x) const {
  Eigen::MatrixXd K(p_, p_);
  for (Eigen::Index i = 0; i < p_; ++i) {
    for (Eigen::Index j = 0; j < p_; ++j) K(i, j) = x(k_index_(i, j));
  }
  return K;
}

Eigen::MatrixXd MarginProblem::L(const Eigen::VectorXd& x) const {
  Eigen::MatrixXd L(m_, p_);
  const Eigen::Index offset = p_ * (p_ + 1) / 2;
  for (Eigen::Index r = 0; r < m_; ++r) {
    for (Eigen::Index c = 0; c < p_; ++c) L(r, c) = x(offset + r * p_ + c);
  }
  return L;
}

verify::LmiConstants MarginProblem::constants(const Eigen::VectorXd& x) const {
  verify::LmiConstants c = constants_;
  if (epsilon1_index_ >= 0) c.epsilon1 = x(epsilon1_index_);
  if (epsilon2_index_ >= 0) c.epsilon2 = x(epsilon2_index_);
  return c;
}

Eigen::MatrixXd MarginProblem::lmi(const Eigen::VectorXd& x) const {
  return verify::assemble_lmi27(system_, K(x), L(x), constants(x));
}

Eigen::MatrixXd MarginProblem::lmi_direction(Eigen::Index i) const {
  if (i < 0 || i >= size_) throw common::InternalError("synth/margin_problem: lmi_direction: no variable " + std::to_string(i) + " of " + std::to_string(size_));
  if (i == epsilon1_index_) return epsilon1_direction_;
  if (i == epsilon2_index_) return epsilon2_direction_;
  Eigen::VectorXd e = Eigen::VectorXd::Zero(size_);
  e(i) = 1.0;
  const Eigen::MatrixXd dK = K(e), dL = L(e);
  Eigen::MatrixXd F = Eigen::MatrixXd::Zero(3 * p_, 3 * p_);
  for (const LmiTerm& t : terms_) {
    const Eigen::MatrixXd D = t.variable == LmiTerm::Variable::kK             ? dK
                              : t.variable == LmiTerm::Variable::kLTransposed ? Eigen::MatrixXd(dL.transpose())
                                                                              : dL;
    F.noalias() += t.B.transpose() * D * t.C;
  }
  return F;
}

namespace {

// Variable index of D(i, j) for a term's D.
struct TermIndex {
  const Eigen::MatrixXi& k_index;
  Eigen::Index l_offset, p;
  Eigen::Index operator()(LmiTerm::Variable v, Eigen::Index i, Eigen::Index j) const {
    switch (v) {
      case LmiTerm::Variable::kK: return k_index(i, j);
      case LmiTerm::Variable::kLTransposed: return l_offset + j * p + i;  // D = dL^T: D(i,j) = dL(j,i)
      case LmiTerm::Variable::kL: break;
    }
    return l_offset + i * p + j;
  }
};

}  // namespace

Eigen::VectorXd MarginProblem::lmi_adjoint(const Eigen::MatrixXd& Z) const {
  Eigen::VectorXd g = Eigen::VectorXd::Zero(size_);
  const TermIndex index{k_index_, p_ * (p_ + 1) / 2, p_};
  for (const LmiTerm& t : terms_) {
    const Eigen::MatrixXd G = t.B * Z * t.C.transpose();  // d tr(Z B^T D C) / dD
    for (Eigen::Index j = 0; j < G.cols(); ++j) {
      for (Eigen::Index i = 0; i < G.rows(); ++i) g(index(t.variable, i, j)) += G(i, j);
    }
  }
  if (epsilon1_index_ >= 0) g(epsilon1_index_) = Z.cwiseProduct(epsilon1_direction_).sum();
  if (epsilon2_index_ >= 0) g(epsilon2_index_) = Z.cwiseProduct(epsilon2_direction_).sum();
  return g;
}

Eigen::MatrixXd MarginProblem::lmi_quadratic_form(const Eigen::MatrixXd& W) const {
  // Pairs t = s are symmetric on their own (H_same); a pair t < s stands for itself and for (s, t),
  // whose contribution is its transpose (H_cross + H_cross^T).
  Eigen::MatrixXd H_same = Eigen::MatrixXd::Zero(size_, size_);
  Eigen::MatrixXd H_cross = Eigen::MatrixXd::Zero(size_, size_);
  const TermIndex index{k_index_, p_ * (p_ + 1) / 2, p_};
  const std::size_t T = terms_.size();
  std::vector<Eigen::MatrixXd> WB(T);
  // Variable index of D_t(i, j), column-major like Eigen (i + j rows): no switch in the inner loop.
  std::vector<std::vector<Eigen::Index>> variable(T);
  for (std::size_t s = 0; s < T; ++s) {
    const LmiTerm& term = terms_[s];
    WB[s] = W * term.B.transpose();
    variable[s].resize(static_cast<std::size_t>(term.B.rows() * term.C.rows()));
    for (Eigen::Index j = 0; j < term.C.rows(); ++j) {
      for (Eigen::Index i = 0; i < term.B.rows(); ++i) {
        variable[s][static_cast<std::size_t>(i + j * term.B.rows())] = index(term.variable, i, j);
      }
    }
  }
  for (std::size_t t = 0; t < T; ++t) {
    const LmiTerm& a = terms_[t];
    for (std::size_t s = t; s < T; ++s) {
      const LmiTerm& b = terms_[s];
      // Z_ts = C_t W B_s^T is cols(D_t) x rows(D_s); held transposed so that k runs contiguously.
      const Eigen::MatrixXd Z_ts_transposed = (a.C * WB[s]).transpose();  // rows(D_s) x cols(D_t)
      const Eigen::MatrixXd Z_st = b.C * WB[t];                             // cols(D_s) x rows(D_t)
      const Eigen::Index rows_a = a.B.rows(), cols_a = a.C.rows(), rows_b = b.B.rows(), cols_b = b.C.rows();
      Eigen::MatrixXd& H = s == t ? H_same : H_cross;
      for (Eigen::Index j = 0; j < cols_a; ++j) {
        const double* z_ts_j = Z_ts_transposed.col(j).data();  // Z_ts(j, k) over k
        for (Eigen::Index i = 0; i < rows_a; ++i) {
          const Eigen::Index u = variable[t][static_cast<std::size_t>(i + j * rows_a)];
          for (Eigen::Index l = 0; l < cols_b; ++l) {
            const double z_li = Z_st(l, i);
            if (z_li == 0.0) continue;
            const Eigen::Index* v = variable[s].data() + l * rows_b;
            for (Eigen::Index k = 0; k < rows_b; ++k) H(u, v[k]) += z_ts_j[k] * z_li;
          }
        }
      }
    }
  }
  Eigen::MatrixXd H = H_same + H_cross + H_cross.transpose();
  // The multipliers: columns tr(W F_e W F_j) = lmi_adjoint(W F_e W)_j.
  auto multiplier_column = [&](Eigen::Index e, const Eigen::MatrixXd& F) {
    const Eigen::VectorXd column = lmi_adjoint(W * F * W);
    H.col(e) = column;
    H.row(e) = column.transpose();
  };
  if (epsilon1_index_ >= 0) multiplier_column(epsilon1_index_, epsilon1_direction_);
  if (epsilon2_index_ >= 0) multiplier_column(epsilon2_index_, epsilon2_direction_);
  return H;
}

Eigen::VectorXd MarginProblem::k_adjoint(const Eigen::MatrixXd& Z) const {
  Eigen::VectorXd g = Eigen::VectorXd::Zero(size_);
  for (Eigen::Index j = 0; j < p_; ++j) {
    for (Eigen::Index i = 0; i < p_; ++i) g(k_index_(i, j)) += Z(i, j);
  }
  return g;
}

Eigen::MatrixXd MarginProblem::k_quadratic_form(const Eigen::MatrixXd& W) const {
  // tr(W dK1 W dK2): coefficient of dK1(i,j) dK2(k,l) is W(j,k) W(l,i).
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(size_, size_);
  for (Eigen::Index i = 0; i < p_; ++i) {
    for (Eigen::Index j = 0; j < p_; ++j) {
      const Eigen::Index u = k_index_(i, j);
      for (Eigen::Index l = 0; l < p_; ++l) {
        const double w_li = W(l, i);
        for (Eigen::Index k = 0; k < p_; ++k) H(u, k_index_(k, l)) += W(j, k) * w_li;
      }
    }
  }
  return H;
}

Eigen::VectorXd MarginProblem::start() const {
  const double k0 = 0.5 * (normalization_.k_min + normalization_.k_max);
  verify::LmiConstants c = constants_;
  // k_max is the scale of the problem; a multiplier of that size, inside its box.
  const double e0 = std::clamp(normalization_.k_max, std::min(2.0 * normalization_.multiplier_min, normalization_.multiplier_max),
                               0.5 * normalization_.multiplier_max);
  if (free_.epsilon1) c.epsilon1 = e0;
  if (free_.epsilon2) c.epsilon2 = e0;
  return encode(k0 * Eigen::MatrixXd::Identity(p_, p_), Eigen::MatrixXd::Zero(m_, p_), c);
}

}  // namespace spoofguard::synth
