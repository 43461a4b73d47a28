// The C API's C++ side (c_api_loop.hpp over c_api.h) instantiated for the static analysis of the
// runtime (run.sh): SPOOFGUARD_DEFINE_C_API needs a gains namespace with kGains<float>; these gains
// are zero, so every call reports kInvalidParameters, which is all the analysis needs (it reads the
// code, it runs nothing). Compiled only by the analyzers.
#include "spoofguard/runtime/c_api_loop.hpp"

namespace analysed_gains {
template <typename Scalar>
inline constexpr spoofguard::runtime::Gains<Scalar, 3, 3, 2> kGains{};
}  // namespace analysed_gains

// The C API's one loop is a mutable global by design (one vehicle behind free functions).
SPOOFGUARD_DEFINE_C_API(analysed_gains, 16)  // NOLINT(cppcoreguidelines-avoid-non-const-global-variables)
