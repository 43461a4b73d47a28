include(GoogleTest)

# spoofguard_add_test(<name> SOURCES ... LIBS ...): one GoogleTest executable, tests discovered
# at test time (so the asan build does not run binaries while building).
function(spoofguard_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gmock GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    SPOOFGUARD_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SPOOFGUARD_BINARY_DIR="${PROJECT_BINARY_DIR}")
  target_include_directories(${name} PRIVATE "${PROJECT_SOURCE_DIR}/tests/support")
  spoofguard_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(common)
add_subdirectory(runtime)
add_subdirectory(models)
add_subdirectory(sim)
add_subdirectory(campaign)
add_subdirectory(verify)
add_subdirectory(codegen)
add_subdirectory(synth)
add_subdirectory(tools)
add_subdirectory(architecture)
add_subdirectory(firmware)
add_subdirectory(fuzz)
