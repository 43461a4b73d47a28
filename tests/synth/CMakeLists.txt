# Tests for synth/: the emitter, spoofguard-emit, and the paper's generated gains header.
spoofguard_add_test(synth_emitter_test
  SOURCES emitter_test.cpp header_literals.cpp
  LIBS spoofguard::synth nlohmann_json::nlohmann_json)

spoofguard_add_test(synth_paper_header_test
  SOURCES paper_header_test.cpp paper_header_float_test.cpp header_literals.cpp
  LIBS spoofguard::paper_gains spoofguard::models nlohmann_json::nlohmann_json)
get_target_property(_paper_header spoofguard_paper_gains SPOOFGUARD_GAINS_HEADER)
get_target_property(_paper_record spoofguard_paper_gains SPOOFGUARD_GAINS_RECORD)
target_compile_definitions(synth_paper_header_test PRIVATE
  SPOOFGUARD_PAPER_GAINS_HEADER="${_paper_header}"
  SPOOFGUARD_PAPER_GAINS_RECORD="${_paper_record}")

# Headers with a synthesis provenance (what spoofguard-synth writes), generated at build time by a
# small program around the emitter and compiled into synth_provenance_header_test.
add_executable(synth_header_generator synth_header_generator.cpp)
target_link_libraries(synth_header_generator PRIVATE spoofguard::synth)
spoofguard_warnings(synth_header_generator)
set(_synth_headers_dir "${CMAKE_BINARY_DIR}/generated/synth_provenance_headers")
set(_synth_headers
  "${_synth_headers_dir}/synth_certified_gains.hpp" "${_synth_headers_dir}/synth_certified_gains.json"
  "${_synth_headers_dir}/synth_not_certified_gains.hpp" "${_synth_headers_dir}/synth_not_certified_gains.json")
add_custom_command(
  OUTPUT ${_synth_headers}
  COMMAND synth_header_generator "${_synth_headers_dir}"
  DEPENDS synth_header_generator
  COMMENT "synth_header_generator: headers with a synthesis provenance"
  VERBATIM)
add_custom_target(synth_provenance_headers DEPENDS ${_synth_headers})
spoofguard_add_test(synth_provenance_header_test
  SOURCES synth_provenance_header_test.cpp header_literals.cpp
  LIBS spoofguard::runtime nlohmann_json::nlohmann_json)
add_dependencies(synth_provenance_header_test synth_provenance_headers)
target_include_directories(synth_provenance_header_test PRIVATE "${_synth_headers_dir}")
target_compile_options(synth_provenance_header_test PRIVATE -Wshadow)
target_compile_definitions(synth_provenance_header_test PRIVATE
  SPOOFGUARD_SYNTH_HEADERS_DIR="${_synth_headers_dir}")

spoofguard_add_test(synth_emit_tool_test
  SOURCES emit_tool_test.cpp
  LIBS spoofguard::models nlohmann_json::nlohmann_json)
target_compile_definitions(synth_emit_tool_test PRIVATE
  SPOOFGUARD_EMIT="$<TARGET_FILE:spoofguard-emit>")
add_dependencies(synth_emit_tool_test spoofguard-emit)

spoofguard_add_test(synth_q_search_test
  SOURCES q_search_test.cpp
  LIBS spoofguard::synth)

# Cross-checks of the margin problem against CSDP (Debian's coinor-csdp, scripts/install-deps),
# which reads the SDPA file synth exports.
find_program(SPOOFGUARD_CSDP csdp REQUIRED)
add_library(synth_test_support STATIC csdp_runner.cpp random_generic_models.cpp)
target_link_libraries(synth_test_support PUBLIC Eigen3::Eigen)
target_compile_definitions(synth_test_support PRIVATE SPOOFGUARD_CSDP="${SPOOFGUARD_CSDP}")
spoofguard_warnings(synth_test_support)

spoofguard_add_test(synth_margin_problem_test
  SOURCES margin_problem_test.cpp
  LIBS spoofguard::synth)

spoofguard_add_test(synth_sdpa_export_test
  SOURCES sdpa_export_test.cpp
  LIBS spoofguard::synth synth_test_support)

spoofguard_add_test(synth_solver_agreement_test
  SOURCES solver_agreement_test.cpp
  LIBS spoofguard::synth synth_test_support)

# cmake/SpoofguardGenerateGains.cmake used by a tiny project outside the tree with the built
# spoofguard-synth: generated header compiles, regenerated on a model change, a rejected model fails
# the build with synth's message.
spoofguard_add_test(synth_generate_gains_cmake_test
  SOURCES generate_gains_cmake_test.cpp)
target_compile_definitions(synth_generate_gains_cmake_test PRIVATE
  SPOOFGUARD_SYNTH="$<TARGET_FILE:spoofguard-synth>"
  SPOOFGUARD_CMAKE_COMMAND="${CMAKE_COMMAND}"
  SPOOFGUARD_CMAKE_GENERATOR="${CMAKE_GENERATOR}"
  SPOOFGUARD_CXX_COMPILER="${CMAKE_CXX_COMPILER}")
add_dependencies(synth_generate_gains_cmake_test spoofguard-synth)

spoofguard_add_test(synth_tool_test
  SOURCES synth_tool_test.cpp
  LIBS spoofguard::verify nlohmann_json::nlohmann_json)
target_compile_definitions(synth_tool_test PRIVATE
  SPOOFGUARD_SYNTH="$<TARGET_FILE:spoofguard-synth>"
  SPOOFGUARD_VERIFY="$<TARGET_FILE:spoofguard-verify>")
add_dependencies(synth_tool_test spoofguard-synth spoofguard-verify)

spoofguard_add_test(synth_leak_objective_test SOURCES leak_objective_test.cpp LIBS spoofguard::synth)
