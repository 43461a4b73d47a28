# Benchmark programs (docs/performance.md). Not run by ctest: timings are not tests.
add_executable(runtime_step_benchmark runtime_step_benchmark.cpp)
target_link_libraries(runtime_step_benchmark PRIVATE spoofguard::runtime spoofguard::paper_gains benchmark::benchmark)
spoofguard_warnings(runtime_step_benchmark)

add_executable(scenario_benchmark scenario_benchmark.cpp)
target_link_libraries(scenario_benchmark PRIVATE spoofguard::verify benchmark::benchmark)
target_compile_definitions(scenario_benchmark PRIVATE SPOOFGUARD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
spoofguard_warnings(scenario_benchmark)

add_executable(verify_benchmark verify_benchmark.cpp)
target_link_libraries(verify_benchmark PRIVATE spoofguard::verify benchmark::benchmark)
target_compile_definitions(verify_benchmark PRIVATE SPOOFGUARD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
spoofguard_warnings(verify_benchmark)

# spoofguard-synth against CSDP (docs/performance.md): a plain timing program, since CSDP runs as a
# process; it uses the tests' CSDP runner (tests/support), so it exists only when the tests are built.
# Run: build/release/bin/synth_vs_csdp (--help for the options).
if(TARGET synth_test_support)
  add_executable(synth_vs_csdp synth_vs_csdp.cpp)
  target_link_libraries(synth_vs_csdp PRIVATE spoofguard::synth synth_test_support)
  target_include_directories(synth_vs_csdp PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  target_compile_definitions(synth_vs_csdp PRIVATE SPOOFGUARD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  spoofguard_warnings(synth_vs_csdp)
endif()
