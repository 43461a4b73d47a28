// Fuzz target: the model-file parser (models::parse_model). Any input must either parse into a
// model that passed validation or be refused with common::InputError naming the file (the
// documented contract of parse_model: model.hpp); any other exception, including NumericalError,
// a crash, a leak or a sanitizer report is a bug.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstdio>
#include <string>
#include <string_view>

#include "spoofguard/common/error.hpp"
#include "spoofguard/models/model.hpp"

namespace {
void require(bool condition, const char* what) {
  if (!condition) {
    std::fprintf(stderr, "fuzz_model_file: %s\n", what);
    std::abort();
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const spoofguard::models::Model model = spoofguard::models::parse_model(text, "fuzz.toml");
    // Accepted: the invariants docs/model-format.md promises.
    require(model.dt > 0, "accepted a model with dt <= 0");
    require(model.A.rows() == model.A.cols() && model.C.cols() == model.A.rows(), "accepted inconsistent shapes");
    require(model.Phi.rows() == model.C.rows(), "accepted a Phi that does not match C");
    require(model.A.allFinite() && model.C.allFinite() && model.Phi.allFinite(), "accepted a non-finite matrix");
    require(model.vehicle.wheelbase > 0 || model.kind != spoofguard::models::ModelKind::kCarLike,
            "accepted a car without a positive wheelbase");
    require(model.alarm.on_steps >= 1 && model.alarm.off_steps >= 1 &&
                model.alarm.clear_threshold <= model.alarm.threshold,
            "accepted an alarm the runtime cannot run");
  } catch (const spoofguard::common::InputError& error) {
    const std::string message = error.what();
    require(!message.empty() && message.find("fuzz.toml") != std::string::npos, "an error that does not name the file");
  }
  return 0;
}
