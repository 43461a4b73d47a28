# common: what every layer above shares: the error kinds, atomic output, input files, SHA-256,
# number text, gnuplot. Standard library and OpenSSL only.
find_package(OpenSSL REQUIRED)  # SHA-256 of model files for provenance

add_library(spoofguard_common
  src/atomic_write.cpp
  src/gnuplot.cpp
  src/input_file.cpp
  src/number_text.cpp
  src/sha256.cpp
)
add_library(spoofguard::common ALIAS spoofguard_common)
target_compile_features(spoofguard_common PUBLIC cxx_std_17)
target_include_directories(spoofguard_common PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(spoofguard_common PRIVATE OpenSSL::Crypto)
spoofguard_warnings(spoofguard_common)
