# tools: every main (spoofguard-synth, -verify, -sim, -emit), their one shared error path
# (include/spoofguard/tools/command_line.hpp), and the gain headers generated at build time.

# Command-line conventions shared by every spoofguard tool (header-only).
add_library(spoofguard_tool_support INTERFACE)
add_library(spoofguard::tool_support ALIAS spoofguard_tool_support)
target_include_directories(spoofguard_tool_support INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(spoofguard_tool_support INTERFACE spoofguard::common CLI11::CLI11)
# --version of every tool (and the version campaign.json hashes): the project's version, as codegen's.
target_compile_definitions(spoofguard_tool_support INTERFACE SPOOFGUARD_VERSION="${PROJECT_VERSION}")

add_executable(spoofguard-emit src/emit_main.cpp)
target_link_libraries(spoofguard-emit PRIVATE spoofguard::codegen spoofguard::tool_support)
spoofguard_warnings(spoofguard-emit)

add_executable(spoofguard-synth src/synth_main.cpp)
target_link_libraries(spoofguard-synth PRIVATE spoofguard::synth spoofguard::tool_support)
spoofguard_warnings(spoofguard-synth)

add_executable(spoofguard-verify src/verify_main.cpp)
target_link_libraries(spoofguard-verify PRIVATE spoofguard::verify spoofguard::tool_support)
spoofguard_warnings(spoofguard-verify)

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

add_executable(spoofguard-sim src/sim_main.cpp src/sim_campaign.cpp)
# --compiled-gains: the generated gain headers above compiled in; their records beside them name
# the model SHA-256 each header was generated from.
target_link_libraries(spoofguard-sim PRIVATE spoofguard::campaign spoofguard::sim spoofguard::tool_support
  spoofguard::paper_gains spoofguard::heading_gains nlohmann_json::nlohmann_json)
target_compile_definitions(spoofguard-sim PRIVATE
  SPOOFGUARD_PAPER_GAINS_RECORD="$<TARGET_PROPERTY:spoofguard_paper_gains,SPOOFGUARD_GAINS_RECORD>"
  SPOOFGUARD_HEADING_GAINS_RECORD="$<TARGET_PROPERTY:spoofguard_heading_gains,SPOOFGUARD_GAINS_RECORD>")
spoofguard_warnings(spoofguard-sim)
