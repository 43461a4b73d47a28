# synth: the margin and leak problems, the Ipopt and NLopt adapters, the Q search, synthesis.
add_library(spoofguard_synth
  src/margin_problem.cpp
  src/margin_solver.cpp
  src/ipopt_solver.cpp
  src/nlopt_solver.cpp
  src/sdpa_export.cpp
  src/q_search.cpp
  src/synthesis.cpp
  src/synthesis_report.cpp
  src/leak_objective.cpp
)
add_library(spoofguard::synth ALIAS spoofguard_synth)
target_compile_features(spoofguard_synth PUBLIC cxx_std_17)
target_include_directories(spoofguard_synth PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(spoofguard_synth
  PUBLIC spoofguard::verify spoofguard::codegen spoofguard::models Eigen3::Eigen
  PRIVATE nlohmann_json::nlohmann_json PkgConfig::IPOPT NLopt::nlopt)
spoofguard_warnings(spoofguard_synth)

