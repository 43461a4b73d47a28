#include "spoofguard/verify/detectability.hpp"

#include "spoofguard/common/number_text.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace spoofguard::verify {
namespace {

using common::text::number;

std::string eigenvalue_text(std::complex<double> lambda) {
  if (std::abs(lambda.imag()) <= 1e-12 * std::max(1.0, std::abs(lambda))) return number(lambda.real());
  return number(lambda.real()) + (lambda.imag() < 0 ? " - " : " + ") + number(std::abs(lambda.imag())) + "i";
}

// "heading error phi" for a direction along one state, else a combination "0.71 x + 0.71 y".
std::string direction_text(const Eigen::VectorXcd& v, const std::vector<std::string>& names,
                           const models::Model& model) {
  Eigen::Index largest = 0;
  v.cwiseAbs().maxCoeff(&largest);
  const double rest = std::sqrt(std::max(0.0, v.squaredNorm() - std::norm(v(largest))));
  if (rest <= 1e-9) {
    const std::string& name = names[static_cast<std::size_t>(largest)];
    if (model.kind == models::ModelKind::kCarLike && name == "phi") return "heading error phi";
    return "error in " + name;
  }
  std::string s;
  bool first = true;
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (std::abs(v(i)) <= 1e-9) continue;
    const double re = v(i).real();
    if (!first) s += re < 0 ? " - " : " + ";
    else if (re < 0) s += "-";
    s += common::text::number(std::abs(re), 3) + " " + names[static_cast<std::size_t>(i)];
    first = false;
  }
  return "error direction " + s;
}

}  // namespace

std::vector<std::string> augmented_state_names(const models::Model& model) {
  std::vector<std::string> names;
  if (model.kind == models::ModelKind::kCarLike && model.n() == 3) {
    names = {"x", "y", "phi"};
  } else {
    for (int i = 1; i <= model.n(); ++i) names.push_back("x" + std::to_string(i));
  }
  for (int i = 1; i <= model.m(); ++i) names.push_back("w" + std::to_string(i));
  return names;
}

namespace {

/// Right singular vectors of X (rows may be fewer than columns) for singular values <= tolerance.
Eigen::MatrixXd null_basis(const Eigen::MatrixXd& X, double tolerance, Eigen::Index columns) {
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(X, Eigen::ComputeFullV);
  std::vector<Eigen::Index> keep;
  for (Eigen::Index j = 0; j < columns; ++j) {
    const double sigma = j < svd.singularValues().size() ? svd.singularValues()(j) : 0.0;
    if (sigma <= tolerance) keep.push_back(j);
  }
  Eigen::MatrixXd basis(columns, static_cast<Eigen::Index>(keep.size()));
  for (std::size_t i = 0; i < keep.size(); ++i) basis.col(static_cast<Eigen::Index>(i)) = svd.matrixV().col(keep[i]);
  return basis;
}

// The unobservable subspace of (A, C) by an orthogonal staircase, never by powers of A (the
// observability matrix of a system with close eigenvalues is Vandermonde-like: its singular values
// fall like gap^(n-1), and an observable system would look unobservable). N_0 = ker C; then keep the
// part of N_k that A maps into N_k: N_{k+1} = N_k ker((I - N_k N_k^T) A N_k), until it stops shrinking.
Eigen::MatrixXd unobservable_subspace(const Eigen::MatrixXd& A, const Eigen::MatrixXd& C) {
  const double a_scale = std::max(1.0, A.jacobiSvd().singularValues()(0));
  const double c_scale = std::max(1.0, C.size() ? C.jacobiSvd().singularValues()(0) : 0.0);
  Eigen::MatrixXd N = null_basis(C, 1e-9 * c_scale, A.rows());
  while (N.cols() > 0) {
    const Eigen::MatrixXd leaving = A * N - N * (N.transpose() * A * N);  // (I - N N^T) A N
    const Eigen::MatrixXd keep = null_basis(leaving, 1e-9 * a_scale, N.cols());
    if (keep.cols() == N.cols()) break;  // A N_k is inside N_k: invariant
    N = N * keep;
  }
  return N;
}

/// Single-linkage clusters of radius 1e-4 max(1, |lambda|): the cluster of each eigenvalue, 0-based.
std::vector<int> eigenvalue_clusters(const Eigen::VectorXcd& eigenvalues, int& clusters) {
  const Eigen::Index k = eigenvalues.size();
  std::vector<int> cluster(static_cast<std::size_t>(k), -1);
  clusters = 0;
  for (Eigen::Index i = 0; i < k; ++i) {
    if (cluster[static_cast<std::size_t>(i)] >= 0) continue;
    cluster[static_cast<std::size_t>(i)] = clusters;
    for (bool grew = true; grew;) {
      grew = false;
      for (Eigen::Index j = 0; j < k; ++j) {
        if (cluster[static_cast<std::size_t>(j)] >= 0) continue;
        for (Eigen::Index l = 0; l < k; ++l) {
          if (cluster[static_cast<std::size_t>(l)] != clusters) continue;
          const std::complex<double> a = eigenvalues(j), b = eigenvalues(l);
          if (std::abs(a - b) <= 1e-4 * std::max(1.0, std::abs(b))) {
            cluster[static_cast<std::size_t>(j)] = clusters;
            grew = true;
            break;
          }
        }
      }
    }
    ++clusters;
  }
  return cluster;
}

/// One eigenvalue cluster of A restricted to the unobservable subspace N (A_N = N^T A N).
struct EigenvalueCluster {
  std::complex<double> mean;   ///< the representative: accurate to O(u) even for a Jordan block
  double largest_modulus = 0;  ///< decides: close but distinct eigenvalues (0.99996 and 1.00003)
                               ///< must not average into the unit disc
  int multiplicity = 0;
};

EigenvalueCluster cluster_of(const Eigen::VectorXcd& eigenvalues, const std::vector<int>& cluster, int c) {
  EigenvalueCluster out;
  std::complex<double> sum = 0.0;
  for (Eigen::Index i = 0; i < eigenvalues.size(); ++i) {
    if (cluster[static_cast<std::size_t>(i)] != c) continue;
    sum += eigenvalues(i);
    ++out.multiplicity;
    // The computed eigenvalues of a Jordan block always include one at least as far out as the true one.
    out.largest_modulus = std::max(out.largest_modulus, std::abs(eigenvalues(i)));
  }
  out.mean = sum / static_cast<double>(out.multiplicity);
  if (std::abs(out.mean.imag()) <= 1e-12 * std::max(1.0, std::abs(out.mean))) out.mean = out.mean.real();
  return out;
}

/// The undetectable modes of one cluster outside the unit disc: null vectors of A_N - lambda I
/// (loose tolerance: lambda carries the cluster's rounding), mapped back to z = [N w; 0], each
/// with its PBH residual on (Aa, Ca).
void add_cluster_modes(const models::Model& model, const models::AugmentedSystem& system, const Eigen::MatrixXd& N,
                       const Eigen::MatrixXd& A_N, const EigenvalueCluster& cluster,
                       const std::vector<std::string>& names, DetectabilityCheck& r) {
  const Eigen::Index k = A_N.rows(), n = model.A.rows(), p = system.Aa.rows();
  const std::complex<double> lambda = cluster.mean;
  Eigen::MatrixXcd shifted = A_N.cast<std::complex<double>>() - lambda * Eigen::MatrixXcd::Identity(k, k);
  Eigen::JacobiSVD<Eigen::MatrixXcd> svd(shifted, Eigen::ComputeFullV);
  const double null_tol = 1e-6 * std::max(1.0, std::abs(lambda));
  std::vector<Eigen::Index> directions;
  for (Eigen::Index j = 0; j < k; ++j) {
    if (svd.singularValues()(j) <= null_tol) directions.push_back(j);
  }
  if (directions.empty()) directions.push_back(k - 1);  // the nearest to a null vector
  for (const Eigen::Index j : directions) {
    Eigen::VectorXcd v = Eigen::VectorXcd::Zero(p);
    v.head(n) = N.cast<std::complex<double>>() * svd.matrixV().col(j);
    v.normalize();
    Eigen::Index largest = 0;
    v.cwiseAbs().maxCoeff(&largest);
    v *= std::conj(v(largest)) / std::abs(v(largest));  // largest entry real and positive
    for (Eigen::Index i = 0; i < v.size(); ++i) {
      if (std::abs(v(i)) < 1e-14) v(i) = 0.0;
    }
    Eigen::MatrixXcd pbh(p + system.Ca.rows(), p);
    pbh << system.Aa.cast<std::complex<double>>() - lambda * Eigen::MatrixXcd::Identity(p, p),
        system.Ca.cast<std::complex<double>>();
    UndetectableMode mode;
    mode.eigenvalue = lambda;
    mode.direction = v;
    mode.pbh_sigma_min = (pbh * v).norm();
    mode.description = direction_text(v, names, model) + " (eigenvalue " + eigenvalue_text(lambda) +
                       ", |lambda| = " + number(std::abs(lambda)) +
                       (cluster.multiplicity > 1
                            ? ", a cluster of " + std::to_string(cluster.multiplicity) +
                                  " eigenvalues (algebraic multiplicity " + std::to_string(cluster.multiplicity) +
                                  "), largest |lambda| " + number(cluster.largest_modulus)
                            : std::string()) +
                       "): Aa v = lambda v and Ca v = 0, the measurement never sees it";
    r.modes.push_back(mode);
  }
}

}  // namespace

// Undetectable modes (docs/math.md 7.2). They are the modes of A restricted to the unobservable
// subspace of (A, C), which is exactly the x-block of the unobservable subspace of (Aa, Ca) (A_ft is
// invertible). Testing PBH at each computed eigenvalue of Aa instead would miss a defective
// eigenvalue: a Jordan block of size k is computed as a cluster of radius ~u^(1/k), where
// [Aa - lambda I; Ca] is far from singular. The subspace is found by a staircase, the restricted
// eigenvalues are clustered and each cluster is represented by its mean (accurate to O(u) even for
// a Jordan block), and PBH at that mean gives the directions.
DetectabilityCheck check_detectability(const models::Model& model, const models::AugmentedSystem& system,
                                       double c1) {
  DetectabilityCheck r;
  const Eigen::Index p = system.Aa.rows();
  Eigen::MatrixXd stacked(p + system.Ca.rows(), p);
  stacked << system.Aa, system.Ca;
  const double scale = std::max(1.0, stacked.jacobiSvd().singularValues()(0));
  r.tolerance = 1e-9 * scale;
  r.unit_circle_tolerance = 1e-9;
  const auto names = augmented_state_names(model);

  const Eigen::MatrixXd N = unobservable_subspace(model.A, model.C);
  if (N.cols() > 0) {
    const Eigen::MatrixXd A_N = N.transpose() * model.A * N;  // A on its invariant unobservable subspace
    Eigen::ComplexEigenSolver<Eigen::MatrixXcd> eig(A_N.cast<std::complex<double>>());
    int clusters = 0;
    const std::vector<int> cluster = eigenvalue_clusters(eig.eigenvalues(), clusters);
    for (int c = 0; c < clusters; ++c) {
      const EigenvalueCluster found = cluster_of(eig.eigenvalues(), cluster, c);
      if (found.largest_modulus < 1.0 - r.unit_circle_tolerance) continue;
      add_cluster_modes(model, system, N, A_N, found, names, r);
    }
  }
  if (r.modes.empty()) {
    r.verdict = Verdict::kPass;
    r.consequence = "(Aa, Ca) is detectable: every mode with |lambda| >= 1 is seen by Ca";
  } else {
    r.verdict = Verdict::kFail;
    r.consequence =
        "an undetectable mode with |lambda| >= 1 has G v = lambda v for every L, so (36), hence (27), needs "
        "c1 = nu + epsilon1 rho + epsilon2 beta < 0 (docs/math.md 7.2); with valid rho, beta >= 0 and "
        "nu > 0 no gains can satisfy (27). Here c1 = " +
        number(c1) + (c1 < 0 ? " < 0: possible only because a constant is invalid (see assumption3)"
                             : " >= 0: (27) is infeasible for every K, L");
  }
  return r;
}

}  // namespace spoofguard::verify
