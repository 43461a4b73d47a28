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

spoofguard_add_test(synth_emit_tool_test
  SOURCES emit_tool_test.cpp
  LIBS spoofguard::models nlohmann_json::nlohmann_json)
target_compile_definitions(synth_emit_tool_test PRIVATE
  SPOOFGUARD_EMIT="$<TARGET_FILE:spoofguard-emit>")
add_dependencies(synth_emit_tool_test spoofguard-emit)

spoofguard_add_test(synth_q_search_test
  SOURCES q_search_test.cpp
  LIBS spoofguard::synth)
