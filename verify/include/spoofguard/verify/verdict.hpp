#pragma once
// The verdict of one check of spoofguard-verify (docs/verify.md, "Verdicts").
#include <string_view>

namespace spoofguard::verify {

enum class Verdict {
  kPass,          ///< the condition holds (for the LMI: certified despite rounding)
  kFail,          ///< the condition is violated; the check carries a witness
  kInconclusive,  ///< the numbers cannot decide (e.g. |lambda_max| within the rounding bound)
  kNotChecked,    ///< spoofguard cannot check it for this model (said so, never a silent pass)
};

/// "pass", "fail", "inconclusive", "not_checked": the strings of the JSON report.
constexpr std::string_view to_string(Verdict verdict) {
  switch (verdict) {
    case Verdict::kPass: return "pass";
    case Verdict::kFail: return "fail";
    case Verdict::kInconclusive: return "inconclusive";
    case Verdict::kNotChecked: return "not_checked";
  }
  return "not_checked";
}

}  // namespace spoofguard::verify
