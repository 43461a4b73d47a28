# tests for runtime/ (one executable per unit)
spoofguard_add_test(runtime_car_like_test SOURCES car_like_test.cpp LIBS spoofguard::runtime)
spoofguard_add_test(runtime_controller_test SOURCES controller_test.cpp LIBS spoofguard::runtime)
spoofguard_add_test(runtime_path_test SOURCES path_test.cpp LIBS spoofguard::runtime)
spoofguard_add_test(runtime_observer_test SOURCES observer_test.cpp LIBS spoofguard::runtime Eigen3::Eigen)
spoofguard_add_test(runtime_alarm_test SOURCES alarm_test.cpp LIBS spoofguard::runtime)
spoofguard_add_test(runtime_nan_test SOURCES nan_test.cpp LIBS spoofguard::runtime)
spoofguard_add_test(runtime_allocation_test SOURCES allocation_test.cpp LIBS spoofguard::runtime)
# Compiled on its own, not through a unity batch: GCC takes a .cpp that a batch includes for a header
# and then reports its typed-test fixture in an anonymous namespace (-Wsubobject-linkage).
set_source_files_properties(allocation_test.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
spoofguard_add_test(runtime_control_loop_test SOURCES control_loop_test.cpp LIBS spoofguard::runtime)

# compile-only: the runtime as firmware builds it (no exceptions, no RTTI, stricter warnings)
add_library(runtime_freestanding_check OBJECT freestanding_check.cpp)
target_link_libraries(runtime_freestanding_check PRIVATE spoofguard::runtime)
target_compile_options(runtime_freestanding_check PRIVATE -fno-exceptions -fno-rtti
  -Wall -Wextra -Wpedantic -Werror -Wshadow -Wconversion -Wdouble-promotion -Wold-style-cast -Wfloat-equal)

# The C API (c_api.h) from C99, as a C firmware compiles it, against the C++ ControlLoop.
enable_language(C)
add_library(runtime_c_api_client OBJECT c_api_client.c)
target_include_directories(runtime_c_api_client PRIVATE "${PROJECT_SOURCE_DIR}/runtime/include")
target_compile_options(runtime_c_api_client PRIVATE -std=c99 -Wall -Wextra -Werror -pedantic)
spoofguard_add_test(runtime_c_api_test SOURCES c_api_test.cpp $<TARGET_OBJECTS:runtime_c_api_client>
                    LIBS spoofguard::runtime spoofguard::paper_gains)
# Before any set_path or start, in an executable of its own (no other test touches its loop).
spoofguard_add_test(runtime_c_api_before_anything_test SOURCES c_api_before_anything_test.cpp
                    LIBS spoofguard::runtime spoofguard::paper_gains)

# Static analysis of the runtime, zero findings (docs/firmware.md, "Static analysis"); the
# _catches tests run the same configuration on planted findings, which it must name.
find_program(SPOOFGUARD_CLANG_TIDY NAMES clang-tidy clang-tidy-14)
find_program(SPOOFGUARD_CPPCHECK NAMES cppcheck)
set(_static_analysis "${CMAKE_CURRENT_SOURCE_DIR}/static_analysis")
foreach(tool clang-tidy cppcheck)
  set(executable "${SPOOFGUARD_CLANG_TIDY}")
  set(planted bugprone-integer-division cert-flp30-c performance-move-const-arg cppcoreguidelines-no-malloc
              cppcoreguidelines-init-variables)
  if(tool STREQUAL "cppcheck")
    set(executable "${SPOOFGUARD_CPPCHECK}")
    set(planted uninitvar arrayIndexOutOfBounds)
  endif()
  if(NOT executable)  # the test then fails, naming what is missing
    set(executable "${tool}-not-found-run-scripts-install-deps")
  endif()
  string(REPLACE "-" "_" name "${tool}")
  add_test(NAME runtime_${name}
           COMMAND bash "${_static_analysis}/run.sh" ${tool} "${PROJECT_SOURCE_DIR}" "${executable}")
  add_test(NAME runtime_${name}_catches
           COMMAND bash "${_static_analysis}/run.sh" ${tool} "${PROJECT_SOURCE_DIR}" "${executable}"
                   "${_static_analysis}/planted_findings.cpp" ${planted})
  set_tests_properties(runtime_${name} runtime_${name}_catches PROPERTIES LABELS static_analysis)
endforeach()
# Bounded loops: no while, do or goto in the runtime; the planted file's while loop must be found.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME runtime_bounded_loops
         COMMAND Python3::Interpreter "${_static_analysis}/check_loops.py" "${PROJECT_SOURCE_DIR}/runtime/include")
add_test(NAME runtime_bounded_loops_catches
         COMMAND Python3::Interpreter "${_static_analysis}/check_loops.py" "${_static_analysis}/planted_findings.cpp")
set_tests_properties(runtime_bounded_loops_catches PROPERTIES
                     PASS_REGULAR_EXPRESSION "planted_findings.cpp:[0-9]+: 'while': a loop bounded by a condition")
set_tests_properties(runtime_bounded_loops runtime_bounded_loops_catches PROPERTIES LABELS static_analysis)
