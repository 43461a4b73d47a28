// Fuzz target: the gains-record parser (models::parse_gains_record) against the paper's model.
// Any input must either be accepted with the shapes and finiteness the reader promises or be
// refused with common::InputError naming the file; anything else is a bug.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "spoofguard/common/error.hpp"
#include "spoofguard/models/model.hpp"
#include "spoofguard/models/gains_record.hpp"

namespace {
void require(bool condition, const char* what) {
  if (!condition) {
    std::fprintf(stderr, "fuzz_gains_record: %s\n", what);
    std::abort();
  }
}

const spoofguard::models::Model& paper_model() {
  static const spoofguard::models::Model model =
      spoofguard::models::load_model(SPOOFGUARD_SOURCE_DIR "/models/car_like_paper.toml");
  return model;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const spoofguard::models::Model& model = paper_model();
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const spoofguard::models::GainsRecord record = spoofguard::models::parse_gains_record(text, "fuzz.json", model);
    const auto p = static_cast<Eigen::Index>(model.p());
    require(record.K.rows() == p && record.K.cols() == p, "accepted a K of the wrong shape");
    require(record.L.rows() == model.C.rows() && record.L.cols() == p, "accepted an L of the wrong shape");
    require(record.Q.rows() == p && record.Q.cols() == p, "accepted a Q of the wrong shape");
    require(record.K.allFinite() && record.L.allFinite() && record.Q.allFinite(), "accepted a non-finite gain");
  } catch (const spoofguard::common::InputError& error) {
    const std::string message = error.what();
    require(message.find("fuzz.json") != std::string::npos, "an error that does not name the file");
  }
  return 0;
}
