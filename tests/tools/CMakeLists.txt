# Tests for tools/: each tool run as a process (exit codes, messages, outputs), and the CMake function.
spoofguard_add_test(tools_sim_tool_test SOURCES sim_tool_test.cpp LIBS spoofguard::sim)
target_compile_definitions(tools_sim_tool_test PRIVATE SPOOFGUARD_SIM="$<TARGET_FILE:spoofguard-sim>")
add_dependencies(tools_sim_tool_test spoofguard-sim)

spoofguard_add_test(tools_verify_tool_test SOURCES verify_tool_test.cpp LIBS spoofguard::verify)
target_compile_definitions(tools_verify_tool_test PRIVATE SPOOFGUARD_VERIFY="$<TARGET_FILE:spoofguard-verify>")
add_dependencies(tools_verify_tool_test spoofguard-verify)

spoofguard_add_test(tools_emit_tool_test
  SOURCES emit_tool_test.cpp
  LIBS spoofguard::models nlohmann_json::nlohmann_json)
target_compile_definitions(tools_emit_tool_test PRIVATE
  SPOOFGUARD_EMIT="$<TARGET_FILE:spoofguard-emit>")
add_dependencies(tools_emit_tool_test spoofguard-emit)

spoofguard_add_test(tools_synth_tool_test
  SOURCES synth_tool_test.cpp
  LIBS spoofguard::verify nlohmann_json::nlohmann_json)
target_compile_definitions(tools_synth_tool_test PRIVATE
  SPOOFGUARD_SYNTH="$<TARGET_FILE:spoofguard-synth>"
  SPOOFGUARD_VERIFY="$<TARGET_FILE:spoofguard-verify>")
add_dependencies(tools_synth_tool_test spoofguard-synth spoofguard-verify)

# The shipped vehicles (models/vehicles/, docs/vehicles.md) run through the tools as a user runs them:
# synth certifies each, verify passes on the record, each scenario and campaign runs on it.
spoofguard_add_test(tools_vehicles_test
  SOURCES vehicles_test.cpp
  LIBS spoofguard::models nlohmann_json::nlohmann_json)
target_compile_definitions(tools_vehicles_test PRIVATE
  SPOOFGUARD_SYNTH="$<TARGET_FILE:spoofguard-synth>"
  SPOOFGUARD_VERIFY="$<TARGET_FILE:spoofguard-verify>"
  SPOOFGUARD_SIM="$<TARGET_FILE:spoofguard-sim>")
add_dependencies(tools_vehicles_test spoofguard-synth spoofguard-verify spoofguard-sim)

# cmake/SpoofguardGenerateGains.cmake used by a tiny project outside the tree with the built
# spoofguard-synth: generated header compiles, regenerated on a model change, a rejected model fails
# the build with synth's message.
spoofguard_add_test(tools_generate_gains_cmake_test
  SOURCES generate_gains_cmake_test.cpp)
target_compile_definitions(tools_generate_gains_cmake_test PRIVATE
  SPOOFGUARD_SYNTH="$<TARGET_FILE:spoofguard-synth>"
  SPOOFGUARD_CMAKE_COMMAND="${CMAKE_COMMAND}"
  SPOOFGUARD_CMAKE_GENERATOR="${CMAKE_GENERATOR}"
  SPOOFGUARD_CXX_COMPILER="${CMAKE_CXX_COMPILER}")
add_dependencies(tools_generate_gains_cmake_test spoofguard-synth)

# tools::run_main (each exception kind -> its line and exit status, options fields -> flags) and
# every tool's --version (the project version).
spoofguard_add_test(tools_error_path_test SOURCES error_path_test.cpp LIBS spoofguard::tool_support)
target_compile_definitions(tools_error_path_test PRIVATE
  SPOOFGUARD_PROJECT_VERSION="${PROJECT_VERSION}"
  SPOOFGUARD_SYNTH="$<TARGET_FILE:spoofguard-synth>"
  SPOOFGUARD_VERIFY="$<TARGET_FILE:spoofguard-verify>"
  SPOOFGUARD_SIM="$<TARGET_FILE:spoofguard-sim>"
  SPOOFGUARD_EMIT="$<TARGET_FILE:spoofguard-emit>")
add_dependencies(tools_error_path_test spoofguard-synth spoofguard-verify spoofguard-sim spoofguard-emit)

# The tools under LC_ALL=C and under the comma-decimal de_DE.UTF-8 (scripts/install-deps generates
# it) write byte-identical files.
spoofguard_add_test(tools_locale_test SOURCES locale_test.cpp)
target_compile_definitions(tools_locale_test PRIVATE
  SPOOFGUARD_SYNTH="$<TARGET_FILE:spoofguard-synth>"
  SPOOFGUARD_VERIFY="$<TARGET_FILE:spoofguard-verify>"
  SPOOFGUARD_SIM="$<TARGET_FILE:spoofguard-sim>"
  SPOOFGUARD_EMIT="$<TARGET_FILE:spoofguard-emit>")
add_dependencies(tools_locale_test spoofguard-synth spoofguard-verify spoofguard-sim spoofguard-emit)
