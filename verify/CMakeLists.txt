# verify: the checks only: (27) and its certificate, Assumption 3, detectability, alpha (32),
# the simulation evidence on runtime::Observer, identifiability.
add_library(spoofguard_verify
  src/lmi.cpp
  src/negative_definite.cpp
  src/cholmod_cholesky.cpp
  src/multiplier_search.cpp
  src/assumption3.cpp
  src/structure_check.cpp
  src/detectability.cpp
  src/alpha_check.cpp
  src/error_simulation.cpp
  src/identifiability.cpp
  src/verification.cpp
  src/verification_report.cpp
)
add_library(spoofguard::verify ALIAS spoofguard_verify)
target_compile_features(spoofguard_verify PUBLIC cxx_std_17)
target_include_directories(spoofguard_verify PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(spoofguard_verify
  PUBLIC spoofguard::sim spoofguard::models spoofguard::runtime spoofguard::common Eigen3::Eigen
  PRIVATE nlohmann_json::nlohmann_json NLopt::nlopt CHOLMOD::CHOLMOD)
spoofguard_warnings(spoofguard_verify)

