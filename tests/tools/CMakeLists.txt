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
