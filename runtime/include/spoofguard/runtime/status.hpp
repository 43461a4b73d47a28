#pragma once
// Status codes of the runtime's step functions. The runtime never throws and never writes a
// non-finite value into its state: every step reports what happened through one of these codes.

namespace spoofguard::runtime {

/// Result of one step of the observer, the path tracker, the controller or the path follower.
enum class StepStatus : unsigned char {
  kOk = 0,                ///< normal step
  kMeasurementNotFinite,  ///< step(): every channel of y was NaN/Inf: correction skipped, prediction
                          ///< kept (observer). Observer::initialize and ControlLoop::start: ANY
                          ///< channel of y_0 NaN/Inf (an incomplete y_0, (D9) needs every channel;
                          ///< never kMeasurementPartial): nothing initialized, the state unchanged
  kInputNotFinite,        ///< an input (u, pose, d, psi, x_prior) had a NaN/Inf: state unchanged,
                          ///< the controller returns its safe command (minimum speed, straight wheels)
  kNumericalFailure,      ///< the update produced a non-finite value: state unchanged
  kNotInitialized,        ///< observer step() before a successful initialize()
  kInvalidParameters,     ///< gains/parameters non-finite or out of range (e.g. dt <= 0, path < 2 points)
  kPathEnd,               ///< open path: the projection reached the end of the last segment;
                          ///< the path follower commands a stop (v = 0, delta = 0)
  kMeasurementPartial,    ///< some channels of y were NaN/Inf (not sampled): those skipped, the
                          ///< others corrected (observer; docs/math.md 4.6). Last, so that the
                          ///< values above (and the C API's) are unchanged
};

/// The observer step moved the estimate (every channel, some, or none of y sampled): what a loop
/// accepts from Observer::step; any other status left the state unchanged.
constexpr bool observer_stepped(StepStatus s) noexcept {
  return s == StepStatus::kOk || s == StepStatus::kMeasurementPartial || s == StepStatus::kMeasurementNotFinite;
}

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
    case StepStatus::kMeasurementPartial: return "measurement_partial";
  }
  return "unknown";
}

}  // namespace spoofguard::runtime
