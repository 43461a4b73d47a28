# synth: the LMI search (Ipopt; NLopt alternative), the Q search, the header and record emitter;
# the spoofguard-synth and spoofguard-emit tools.
add_library(spoofguard_synth
  src/emitter.cpp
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
  PUBLIC spoofguard::verify spoofguard::models Eigen3::Eigen
  PRIVATE nlohmann_json::nlohmann_json PkgConfig::IPOPT NLopt::nlopt)
target_compile_definitions(spoofguard_synth PRIVATE SPOOFGUARD_VERSION="${PROJECT_VERSION}")
spoofguard_warnings(spoofguard_synth)

add_executable(spoofguard-synth tools/synth_main.cpp)
target_link_libraries(spoofguard-synth PRIVATE spoofguard::synth spoofguard::tool_support)
spoofguard_warnings(spoofguard-synth)

add_executable(spoofguard-emit tools/emit_main.cpp)
target_link_libraries(spoofguard-emit PRIVATE spoofguard::synth spoofguard::tool_support)
spoofguard_warnings(spoofguard-emit)

# The paper's gains header, generated at build time (never typed, never committed):
# #include "car_like_paper_gains.hpp" after linking spoofguard::paper_gains.
# The paper's gains cannot be certified (rho = -10 is invalid, the heading is undetectable), so
# they are emitted as given, not synthesized.
spoofguard_generate_gains(TARGET spoofguard_paper_gains
  MODEL ${PROJECT_SOURCE_DIR}/models/car_like_paper.toml
  GAINS ${PROJECT_SOURCE_DIR}/models/gains/paper_gains.json)
add_library(spoofguard::paper_gains ALIAS spoofguard_paper_gains)

# Gains for the heading-trusted model, synthesized at build time and verified by spoofguard-synth
# (the build fails with synth's report if they cannot be): #include "car_like_heading_gains.hpp"
# after linking spoofguard::heading_gains.
spoofguard_generate_gains(TARGET spoofguard_heading_gains
  MODEL ${PROJECT_SOURCE_DIR}/models/car_like_heading.toml
  SCALAR double
  SOLVER ipopt)
add_library(spoofguard::heading_gains ALIAS spoofguard_heading_gains)
