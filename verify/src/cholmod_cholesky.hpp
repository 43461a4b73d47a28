#pragma once
// Private adapter around SuiteSparse CHOLMOD (docs/verify.md, "LMI (27)", backends). No cholmod_
// type crosses this header: callers pass an Eigen sparse matrix and get spoofguard's own result.
#include <Eigen/Sparse>
#include <string>

namespace spoofguard::verify::detail {

/// The outcome of one LL^T factorization attempt.
struct CholmodFactorization {
  bool completed = false;       ///< LL^T finished: status OK, L->minor == n, factor is LL^T
  long long minor = -1;         ///< first column (of the permuted matrix) that failed, -1 if none
  long long factor_nonzeros = 0;///< nonzeros of the factor (0 when it failed before allocation)
  bool supernodal = false;      ///< the factorization CHOLMOD chose
  std::string status;           ///< "ok", "not_positive_definite", or CHOLMOD's error text
};

/// Factorizes the symmetric matrix A (only the lower triangle is read) as P A P^T = L L^T with
/// CHOLMOD (AMD ordering, simplicial or supernodal, LL^T only: no LDL^T fallback). Never throws
/// for a not-positive-definite A; throws common::NumericalError if CHOLMOD itself fails (out of memory,
/// invalid input), common::NumericalError if A is too large for its int interface and
/// common::InternalError if A is not square.
CholmodFactorization cholmod_llt(const Eigen::SparseMatrix<double>& A);

}  // namespace spoofguard::verify::detail
