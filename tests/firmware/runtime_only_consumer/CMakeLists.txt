# A firmware-style project that adds the spoofguard repository as a subdirectory with only the
# runtime (tests/firmware/firmware_test.sh runtime_only): it must configure without Ipopt, NLopt,
# SuiteSparse or any tool dependency being looked for.
cmake_minimum_required(VERSION 3.25)
project(runtime_only_consumer LANGUAGES CXX)
set(SPOOFGUARD_SOURCE_DIR "" CACHE PATH "the spoofguard repository")
set(SPOOFGUARD_RUNTIME_ONLY ON CACHE BOOL "" FORCE)
add_subdirectory("${SPOOFGUARD_SOURCE_DIR}" spoofguard)
add_executable(runtime_only_consumer main.cpp)
target_link_libraries(runtime_only_consumer PRIVATE spoofguard::runtime)
target_compile_options(runtime_only_consumer PRIVATE -fno-exceptions -fno-rtti -Wall -Wextra -Werror)
