// Private adapter around SuiteSparse CHOLMOD (SuiteSparse 5.x, CHOLMOD 3.x on Debian 12).
#include "cholmod_cholesky.hpp"

#include <cholmod.h>

#include <limits>
#include <string>

#include "spoofguard/common/error.hpp"

namespace spoofguard::verify::detail {
namespace {

// RAII for cholmod_common and the objects allocated through it.
class Common {
 public:
  Common() {
    cholmod_start(&common_);
    common_.print = 0;                  // silent: a failed factorization is a result, not a message
    common_.error_handler = nullptr;
    common_.final_ll = 1;               // keep LL^T (simplicial factorizations are done in LL^T form)
    common_.nmethods = 1;               // one ordering: AMD (deterministic)
    common_.method[0].ordering = CHOLMOD_AMD;
    common_.postorder = 1;
    common_.quick_return_if_not_posdef = 1;
    common_.dbound = 0;                 // never modify a pivot
  }
  ~Common() {
    if (factor_ != nullptr) cholmod_free_factor(&factor_, &common_);
    if (matrix_ != nullptr) cholmod_free_sparse(&matrix_, &common_);
    cholmod_finish(&common_);
  }
  Common(const Common&) = delete;
  Common& operator=(const Common&) = delete;

  cholmod_common common_{};
  cholmod_sparse* matrix_ = nullptr;
  cholmod_factor* factor_ = nullptr;
};

std::string status_text(int status) {
  switch (status) {
    case CHOLMOD_OK: return "ok";
    case CHOLMOD_NOT_POSDEF: return "not_positive_definite";
    case CHOLMOD_OUT_OF_MEMORY: return "CHOLMOD: out of memory";
    case CHOLMOD_TOO_LARGE: return "CHOLMOD: problem too large";
    case CHOLMOD_INVALID: return "CHOLMOD: invalid input";
    case CHOLMOD_GPU_PROBLEM: return "CHOLMOD: GPU problem";
    case CHOLMOD_NOT_INSTALLED: return "CHOLMOD: method not installed";
    case CHOLMOD_DSMALL: return "CHOLMOD: diagonal entry below dbound";
    default: return "CHOLMOD: status " + std::to_string(status);
  }
}

}  // namespace

CholmodFactorization cholmod_llt(const Eigen::SparseMatrix<double>& A) {
  if (A.rows() != A.cols()) {
    throw common::InternalError("verify/cholmod_cholesky: matrix is " + std::to_string(A.rows()) + " x " +
                                std::to_string(A.cols()) + ", expected square");
  }
  const long long n = A.rows();
  if (n > static_cast<long long>(std::numeric_limits<int>::max() / 2)) {
    throw common::NumericalError("cholmod_llt: a matrix of " + std::to_string(n) + " rows is too large for CHOLMOD's int interface");
  }
  CholmodFactorization result;
  if (n == 0) {
    result.completed = true;
    result.status = "ok";
    return result;
  }

  // Copy the lower triangle (including the diagonal) into a packed, sorted CSC cholmod_sparse.
  long long lower_nonzeros = 0;
  for (int j = 0; j < A.outerSize(); ++j) {
    for (Eigen::SparseMatrix<double>::InnerIterator it(A, j); it; ++it) {
      if (it.row() >= j) ++lower_nonzeros;
    }
  }
  Common c;
  c.matrix_ = cholmod_allocate_sparse(static_cast<size_t>(n), static_cast<size_t>(n),
                                      static_cast<size_t>(lower_nonzeros), /*sorted=*/1,
                                      /*packed=*/1, /*stype=*/-1, CHOLMOD_REAL, &c.common_);
  if (c.matrix_ == nullptr) throw common::NumericalError("cholmod_llt: " + status_text(c.common_.status));
  auto* col = static_cast<int*>(c.matrix_->p);
  auto* row = static_cast<int*>(c.matrix_->i);
  auto* val = static_cast<double*>(c.matrix_->x);
  int k = 0;
  for (int j = 0; j < A.outerSize(); ++j) {
    col[j] = k;
    for (Eigen::SparseMatrix<double>::InnerIterator it(A, j); it; ++it) {
      if (it.row() >= j) {
        row[k] = static_cast<int>(it.row());
        val[k] = it.value();
        ++k;
      }
    }
  }
  col[n] = k;
  // Eigen's compressed column storage keeps row indices sorted within each column.

  c.factor_ = cholmod_analyze(c.matrix_, &c.common_);
  if (c.factor_ == nullptr) throw common::NumericalError("cholmod_llt: " + status_text(c.common_.status));
  const int ok = cholmod_factorize(c.matrix_, c.factor_, &c.common_);
  const int status = c.common_.status;
  result.supernodal = c.factor_->is_super != 0;
  if (status == CHOLMOD_NOT_POSDEF) {
    result.completed = false;
    result.minor = static_cast<long long>(c.factor_->minor);
    result.status = status_text(status);
    return result;
  }
  if (ok == 0 || status < CHOLMOD_OK) throw common::NumericalError("cholmod_llt: " + status_text(status));
  // status may be a warning (> 0), e.g. CHOLMOD_DSMALL; treat anything but a clean LL^T as failure.
  const bool is_ll = c.factor_->is_ll != 0 || c.factor_->is_super != 0;
  const bool full = static_cast<long long>(c.factor_->minor) >= n;
  result.completed = status == CHOLMOD_OK && is_ll && full;
  result.minor = full ? -1 : static_cast<long long>(c.factor_->minor);
  result.status = status == CHOLMOD_OK ? (is_ll ? "ok" : "CHOLMOD: factor is not LL^T")
                                       : status_text(status);
  if (c.factor_->is_super != 0) {
    result.factor_nonzeros = static_cast<long long>(c.factor_->xsize);
  } else {
    const auto* colcount = static_cast<const int*>(c.factor_->nz);
    long long nz = 0;
    for (long long j = 0; j < n; ++j) nz += colcount[j];
    result.factor_nonzeros = nz;
  }
  return result;
}

}  // namespace spoofguard::verify::detail
