#pragma once
// Exceptions out of synth's NLopt callbacks (leak_objective.cpp, realizable_objectives.cpp,
// realizable_synthesis.cpp). NLopt's C++ wrapper catches whatever a callback throws and, except for
// its own nlopt::roundoff_limited and nlopt::forced_stop, turns it into a generic "nlopt failure": a
// common::InternalError (exit 3, docs/design.md "Error channels by layer") or a NumericalError raised
// inside an objective would come out as a search that merely stopped. So each callback runs its body
// through a CallbackGuard, which keeps the exception and stops NLopt, and optimize_guarded rethrows it.
#include <exception>
#include <nlopt.hpp>
#include <optional>
#include <vector>

#include "spoofguard/common/error.hpp"

namespace spoofguard::synth::detail {

struct CallbackGuard {
  std::exception_ptr error;  ///< the first exception a callback raised
  /// body(), or: keep what it threw and stop NLopt (nlopt::forced_stop, which NLopt passes through).
  template <typename Body>
  double operator()(Body&& body) {
    try {
      return body();
    } catch (...) {
      if (!error) error = std::current_exception();
      throw nlopt::forced_stop();
    }
  }
};

/// opt.optimize(x, value) with the exception a callback raised through `guard` rethrown. nullopt:
/// NLopt stopped on rounding (nlopt::roundoff_limited); x then holds its best point. Every other
/// exception (NLopt's invalid arguments, out of memory, generic failure) propagates: a bug, not a result.
inline std::optional<nlopt::result> optimize_guarded(nlopt::opt& opt, std::vector<double>& x, double& value,
                                                     const CallbackGuard& guard) {
  try {
    const nlopt::result result = opt.optimize(x, value);
    if (guard.error) std::rethrow_exception(guard.error);
    return result;
  } catch (const nlopt::roundoff_limited&) {
    if (guard.error) std::rethrow_exception(guard.error);
    return std::nullopt;
  } catch (const nlopt::forced_stop&) {
    if (guard.error) std::rethrow_exception(guard.error);
    throw common::InternalError("synth: NLopt was stopped but no callback raised an error");
  }
}

}  // namespace spoofguard::synth::detail
