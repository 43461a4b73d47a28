#pragma once
// Status codes of the runtime's step functions. The runtime never throws and never writes a
// non-finite value into its state: every step reports what happened through one of these codes.

namespace spoofguard::runtime {

/// Result of one step of the observer, the path tracker, the controller or the path follower.
enum class StepStatus : unsigned char {
  kOk = 0,                ///< normal step
  kMeasurementNotFinite,  ///< y had a NaN/Inf: correction skipped, prediction kept (observer)
  kInputNotFinite,        ///< an input (u, pose, d, psi, x_prior) had a NaN/Inf: state unchanged,
                          ///< the controller returns its safe command (minimum speed, straight wheels)
  kNumericalFailure,      ///< the update produced a non-finite value: state unchanged
  kNotInitialized,        ///< observer step() before a successful initialize()
  kInvalidParameters,     ///< gains/parameters non-finite or out of range (e.g. dt <= 0, path < 2 points)
  kPathEnd,               ///< open path: the projection reached the end of the last segment;
                          ///< the path follower commands a stop (v = 0, delta = 0)
};

/// Short constant name of a status, for logs (no I/O here; the caller prints).
constexpr const char* to_string(StepStatus s) noexcept {
  switch (s) {
    case StepStatus::kOk: return "ok";
    case StepStatus::kMeasurementNotFinite: return "measurement_not_finite";
    case StepStatus::kInputNotFinite: return "input_not_finite";
    case StepStatus::kNumericalFailure: return "numerical_failure";
    case StepStatus::kNotInitialized: return "not_initialized";
    case StepStatus::kInvalidParameters: return "invalid_parameters";
    case StepStatus::kPathEnd: return "path_end";
  }
  return "unknown";
}

}  // namespace spoofguard::runtime
