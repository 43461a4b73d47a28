cmake_minimum_required(VERSION 3.25)
project(spoofguard VERSION 0.1.0 LANGUAGES CXX)

# Layers (docs/design.md), each folder owning its CMakeLists, arrows only downward:
# common, runtime <- models <- sim <- campaign; models, sim <- verify; models <- codegen;
# verify, codegen <- synth; everything <- tools.
# SPOOFGUARD_RUNTIME_ONLY: only the header-only runtime (spoofguard::runtime), for a firmware build
# that adds this repository with add_subdirectory: no Ipopt, NLopt, SuiteSparse, Eigen or tools are
# looked for (docs/firmware.md).
option(SPOOFGUARD_RUNTIME_ONLY "Only the header-only runtime: find no solver library, build no tool" OFF)
option(SPOOFGUARD_BUILD_TESTS "Build the GoogleTest suites" ${PROJECT_IS_TOP_LEVEL})
option(SPOOFGUARD_BUILD_BENCHMARKS "Build the Google Benchmark programs" ${PROJECT_IS_TOP_LEVEL})
# libFuzzer targets (clang; preset "fuzz"): tests/fuzz/CMakeLists.txt.
option(SPOOFGUARD_BUILD_FUZZERS "Build the libFuzzer targets instead of the test suites (needs clang)" OFF)

set(CMAKE_CXX_EXTENSIONS OFF)
if(PROJECT_IS_TOP_LEVEL)
  set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
endif()
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)

add_subdirectory(runtime)
if(SPOOFGUARD_RUNTIME_ONLY)
  return()
endif()

include(SpoofguardWarnings)
include(SpoofguardGenerateGains)
include(SpoofguardArea)

find_package(Eigen3 3.4 REQUIRED CONFIG)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
find_package(NLopt REQUIRED CONFIG)
find_package(CHOLMOD REQUIRED)
find_package(tomlplusplus REQUIRED CONFIG)
find_package(nlohmann_json REQUIRED CONFIG)
find_package(CLI11 REQUIRED CONFIG)

add_subdirectory(common)
add_subdirectory(models)
add_subdirectory(sim)
add_subdirectory(campaign)
add_subdirectory(verify)
add_subdirectory(codegen)
add_subdirectory(synth)
add_subdirectory(tools)
include(SpoofguardInstall)

if(SPOOFGUARD_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SPOOFGUARD_BUILD_FUZZERS: expected clang++ (libFuzzer), got ${CMAKE_CXX_COMPILER_ID}")
  endif()
  enable_testing()
  add_subdirectory(tests/fuzz)
elseif(SPOOFGUARD_BUILD_TESTS)
  find_package(GTest REQUIRED CONFIG)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SPOOFGUARD_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED CONFIG)
  add_subdirectory(benchmarks)
endif()
