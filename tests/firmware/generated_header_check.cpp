// Compile-only check (tests/firmware/CMakeLists.txt): the generated gain headers under the
// firmware's warnings, for float and double, with the control loop instantiated on them, and the
// C API (c_api.h) defined on the heading gains as a firmware defines it.
#include <string_view>

#include "car_like_heading_gains.hpp"
#include "car_like_paper_gains.hpp"
#include "spoofguard/runtime/c_api_loop.hpp"
#include "spoofguard/runtime/control_loop.hpp"

namespace rt = spoofguard::runtime;
namespace heading = spoofguard::gains::car_like_heading;
namespace paper = spoofguard::gains::car_like_paper;

template class rt::ControlLoop<float, heading::kStates, heading::kOutputs, heading::kAttacks, 16>;
template class rt::ControlLoop<double, paper::kStates, paper::kOutputs, paper::kAttacks, 16>;
SPOOFGUARD_DEFINE_C_API(heading, 16)

// What a firmware can require of its header at compile time: which certificates hold, and that
// the gains are for the model file it expects (a SHA-256 is 64 hex digits).
static_assert(heading::kCertified && heading::kCertifiedByTheorem2 && heading::kAlphaConditionHolds &&
                  heading::kCertifiedByTheoremR,
              "the heading gains are synthesized and certified (certificate both): Theorem 2, (32) and Theorem R hold");
static_assert(sizeof(heading::kModelSha256) == 65 && sizeof(paper::kModelSha256) == 65,
              "both headers carry the SHA-256 of their model file");
static_assert(std::string_view(heading::kModelSha256) != std::string_view(paper::kModelSha256),
              "two model files, two hashes");

float generated_header_check_dt() {
  constexpr float heading_dt = heading::kGains<float>.dt;
  constexpr float paper_dt = paper::kGains<float>.dt;
  static_assert(heading_dt > 0.0f && paper_dt > 0.0f, "dt is positive");
  return heading_dt + paper_dt + heading::kGains<float>.correction_gain[0][0];
}
