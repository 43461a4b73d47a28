# clang-tidy over the runtime (tests/runtime/static_analysis/run.sh; docs/firmware.md, "Static
# analysis"): bugprone, cert, performance and cppcoreguidelines, every finding an error. The
# cppcoreguidelines checks left out, and why:
#   pro-bounds-constant-array-index  the runtime's indices are not all constants, but each is
#       bounded before the access: loops over vectors and matrices run to their compile-time size
#       (for i < N on std::array<Scalar, N>); Path::push_back writes segments_[size_] only when
#       size_ < Capacity, the tracker reads segment(i) only for i below segment_count(); the C
#       API's accesses run below a count it has checked against the gains' or the path's sizes.
#       The remedy the check asks for, gsl::at, is a checked access from the GSL, which the runtime
#       does not depend on and which would add a branch per access.
#   avoid-c-arrays  runtime::Gains and the path's segment storage are aggregates of built-in arrays
#       on purpose: the generated gain header is a brace-initialized constexpr literal of them.
#   avoid-magic-numbers  (an alias of readability-magic-numbers) the literals it flags are the
#       coefficients of formulas (the Taylor series of sinc in controller.hpp), named in comments.
#   pro-bounds-pointer-arithmetic  the C API (c_api_loop.hpp) reads and writes the C arrays its
#       caller passes as a pointer and a count (C++17 has no std::span); each count is checked
#       against the gains' sizes before the first access.
#   pro-type-union-access  the one union of the runtime is the C API's storage (c_api_loop.hpp):
#       one byte or the loop, constant-initialized with the byte active, the loop made active once
#       by placement new; std::variant, the check's remedy, would add an index and its checks.
#   prefer-member-initializer  it asks for Observer::valid_ = check_gains() in the initializer list,
#       where it would depend on the declaration order of the members check_gains() reads.
# And from bugprone:
#   easily-swappable-parameters  the math takes coordinates and scalars (x, y; dt, wheelbase) in
#       the order of the paper's notation; a strong type for each would change every caller.
Checks: >-
  -*,
  bugprone-*,
  cert-*,
  performance-*,
  cppcoreguidelines-*,
  -cppcoreguidelines-pro-bounds-constant-array-index,
  -cppcoreguidelines-avoid-c-arrays,
  -cppcoreguidelines-avoid-magic-numbers,
  -cppcoreguidelines-prefer-member-initializer,
  -cppcoreguidelines-pro-bounds-pointer-arithmetic,
  -cppcoreguidelines-pro-type-union-access,
  -bugprone-easily-swappable-parameters
WarningsAsErrors: '*'
CheckOptions:
  # A class that deletes its copies has no implicit moves either: saying so again adds nothing.
  - key: cppcoreguidelines-special-member-functions.AllowMissingMoveFunctionsWhenCopyIsDeleted
    value: true
HeaderFilterRegex: 'runtime/include/spoofguard/runtime/'
