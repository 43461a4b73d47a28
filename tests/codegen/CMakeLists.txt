# Tests for codegen/: the emitter, the paper's generated gains header, headers with a synthesis provenance.
spoofguard_add_test(codegen_emitter_test
  SOURCES emitter_test.cpp ../support/header_literals.cpp
  LIBS spoofguard::codegen nlohmann_json::nlohmann_json)

spoofguard_add_test(codegen_paper_header_test
  SOURCES paper_header_test.cpp paper_header_float_test.cpp ../support/header_literals.cpp
  LIBS spoofguard::paper_gains spoofguard::models nlohmann_json::nlohmann_json)
get_target_property(_paper_header spoofguard_paper_gains SPOOFGUARD_GAINS_HEADER)
get_target_property(_paper_record spoofguard_paper_gains SPOOFGUARD_GAINS_RECORD)
target_compile_definitions(codegen_paper_header_test PRIVATE
  SPOOFGUARD_PAPER_GAINS_HEADER="${_paper_header}"
  SPOOFGUARD_PAPER_GAINS_RECORD="${_paper_record}")

# Headers with a synthesis provenance (what spoofguard-synth writes), generated at build time by a
# small program around the emitter and compiled into codegen_provenance_header_test.
add_executable(synth_header_generator synth_header_generator.cpp)
target_include_directories(synth_header_generator PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_link_libraries(synth_header_generator PRIVATE spoofguard::codegen)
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
spoofguard_add_test(codegen_provenance_header_test
  SOURCES synth_provenance_header_test.cpp ../support/header_literals.cpp
  LIBS spoofguard::runtime nlohmann_json::nlohmann_json)
add_dependencies(codegen_provenance_header_test synth_provenance_headers)
target_include_directories(codegen_provenance_header_test PRIVATE "${_synth_headers_dir}")
target_compile_options(codegen_provenance_header_test PRIVATE -Wshadow)
target_compile_definitions(codegen_provenance_header_test PRIVATE
  SPOOFGUARD_SYNTH_HEADERS_DIR="${_synth_headers_dir}")
