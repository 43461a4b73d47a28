# Fuzz targets (docs/fuzzing.md): the model-file parser, the gains-record parser, the runtime
# step. Two builds of the same sources:
# - SPOOFGUARD_BUILD_FUZZERS=ON (preset "fuzz", clang): libFuzzer executables fuzz_<target>, and
#   one ctest test per target that fuzzes for SPOOFGUARD_FUZZ_SECONDS from the seed corpus;
# - otherwise (the GCC presets): fuzz_<target>_replay executables and one test per target that
#   runs every seed and every kept crash input (regressions/<target>/) through the target.
set(SPOOFGUARD_FUZZ_SECONDS 20 CACHE STRING "seconds each fuzz target runs in ctest (preset fuzz)")
set(_fuzz_dir "${CMAKE_CURRENT_SOURCE_DIR}")

# target -> sources, libraries, seed folders
set(_fuzz_model_file_seeds "${PROJECT_SOURCE_DIR}/models" "${PROJECT_SOURCE_DIR}/tests/models/bad_models")
set(_fuzz_gains_record_seeds "${PROJECT_SOURCE_DIR}/models/gains")
set(_fuzz_runtime_step_seeds "${_fuzz_dir}/seeds/runtime_step")

function(_spoofguard_fuzz_target name)
  set(sources "${_fuzz_dir}/fuzz_${name}.cpp")
  if(SPOOFGUARD_BUILD_FUZZERS)
    set(exe fuzz_${name})
  else()
    set(exe fuzz_${name}_replay)
    list(APPEND sources "${_fuzz_dir}/replay_main.cpp")
  endif()
  add_executable(${exe} ${sources})
  target_compile_definitions(${exe} PRIVATE SPOOFGUARD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(name STREQUAL "runtime_step")
    target_link_libraries(${exe} PRIVATE spoofguard::runtime)
  else()
    target_link_libraries(${exe} PRIVATE spoofguard::models nlohmann_json::nlohmann_json)
  endif()
  set(regressions "${_fuzz_dir}/regressions/${name}")
  if(SPOOFGUARD_BUILD_FUZZERS)
    target_compile_options(${exe} PRIVATE -fsanitize=fuzzer)
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
    # The corpus grows in the build tree; seeds and regressions are read, never written.
    set(corpus "${CMAKE_CURRENT_BINARY_DIR}/corpus/${name}")
    file(MAKE_DIRECTORY "${corpus}" "${CMAKE_CURRENT_BINARY_DIR}/artifacts")
    add_test(NAME fuzz_${name}
             COMMAND ${exe} -max_total_time=${SPOOFGUARD_FUZZ_SECONDS} -timeout=10 -rss_limit_mb=2048
                     -print_final_stats=1 -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/artifacts/${name}-
                     "${corpus}" ${_fuzz_${name}_seeds} "${regressions}")
    set_tests_properties(fuzz_${name} PROPERTIES TIMEOUT 600 LABELS fuzz)
  else()
    spoofguard_warnings(${exe})
    add_test(NAME fuzz_${name}_regressions COMMAND ${exe} ${_fuzz_${name}_seeds} "${regressions}")
    set_tests_properties(fuzz_${name}_regressions PROPERTIES LABELS fuzz)
  endif()
  add_dependencies(fuzzers ${exe})
endfunction()

add_custom_target(fuzzers)
foreach(name IN ITEMS model_file gains_record runtime_step)
  _spoofguard_fuzz_target(${name})
endforeach()
