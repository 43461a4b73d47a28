# common: what every layer above shares: the error kinds, atomic output, input files, SHA-256,
# number text, gnuplot. Standard library and OpenSSL only.
find_package(OpenSSL REQUIRED)  # SHA-256 of model files for provenance

spoofguard_add_area(common
  SOURCES
  src/atomic_write.cpp
  src/gnuplot.cpp
  src/input_file.cpp
  src/number_text.cpp
  src/sha256.cpp
  PRIVATE OpenSSL::Crypto
)
