include(GoogleTest)

# The test code's own optimization, after the build type's flags (the presets set it: -O1 in
# release). A test exercises the libraries, which keep the build type's flags; what the test code
# instantiates itself (GoogleTest, Eigen, the header-only runtime) at -O3 costs a third of the
# build's compile time and makes no test stricter. The optimization level does not change a result:
# nothing enables -ffast-math, and the project's -std=c++17 (no GNU extensions) keeps GCC from
# contracting a*b+c into a fused multiply-add, so the tests that compare a library's result with the
# test's own loop bit for bit still compare like with like.
set(SPOOFGUARD_TEST_COMPILE_OPTIONS "" CACHE STRING "Compile options of the test code, after the build type's")
separate_arguments(test_compile_options UNIX_COMMAND "${SPOOFGUARD_TEST_COMPILE_OPTIONS}")
add_compile_options(${test_compile_options})

# spoofguard_add_test(<name> SOURCES ... LIBS ...): one GoogleTest executable, tests discovered
# at test time (so the asan build does not run binaries while building).
function(spoofguard_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_compile_features(${name} PRIVATE cxx_std_17)
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gmock GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    SPOOFGUARD_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SPOOFGUARD_BINARY_DIR="${PROJECT_BINARY_DIR}")
  target_include_directories(${name} PRIVATE "${PROJECT_SOURCE_DIR}/tests/support")
  spoofguard_warnings(${name})
  if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    # GoogleTest's TYPED_TEST_SUITE(Name, Types) leaves its macro's variadic argument empty, which
    # clang's -Wpedantic reports (the asan preset builds with clang); after the warning flags.
    target_compile_options(${name} PRIVATE -Wno-gnu-zero-variadic-macro-arguments)
  endif()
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
