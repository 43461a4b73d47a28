# The firmware path (docs/firmware.md): the installed package, the host example against it, the
# runtime by add_subdirectory, the Cortex-M4 image and its checks, the image replaying a scenario on
# an emulated Cortex-M4F (qemu-system-arm), the float replay on ARM under qemu-arm. Each test is one
# step of firmware_test.sh; the install runs once, as a fixture.
find_program(SPOOFGUARD_BASH bash REQUIRED)
set(_firmware_work "${CMAKE_CURRENT_BINARY_DIR}/work")
set(_firmware_steps install host_app runtime_only cortex_m4 cortex_m4_violations cortex_m4_qemu replay_paper
                    replay_heading)
foreach(step IN LISTS _firmware_steps)
  add_test(NAME firmware_${step}
           COMMAND "${SPOOFGUARD_BASH}" "${CMAKE_CURRENT_SOURCE_DIR}/firmware_test.sh" ${step}
                   "${PROJECT_BINARY_DIR}" "${PROJECT_SOURCE_DIR}" "${_firmware_work}")
  set_tests_properties(firmware_${step} PROPERTIES TIMEOUT 900 LABELS firmware)
  if(step STREQUAL "install")
    set_tests_properties(firmware_${step} PROPERTIES FIXTURES_SETUP spoofguard_install_prefix)
  elseif(NOT step MATCHES "^(runtime_only|cortex_m4_violations)$")
    set_tests_properties(firmware_${step} PROPERTIES FIXTURES_REQUIRED spoofguard_install_prefix)
  endif()
endforeach()

# The generated header compiles as firmware compiles it: float, no exceptions or RTTI, and
# -Wconversion -Wdouble-promotion -Werror (kGains<float> rounds each literal once, explicitly).
add_library(firmware_generated_header_check OBJECT generated_header_check.cpp)
target_link_libraries(firmware_generated_header_check PRIVATE spoofguard_heading_gains spoofguard_paper_gains)
target_compile_options(firmware_generated_header_check PRIVATE -fno-exceptions -fno-rtti
  -Wall -Wextra -Wpedantic -Werror -Wshadow -Wconversion -Wdouble-promotion -Wold-style-cast -Wfloat-equal)

# count_instructions.py (the cycle estimate of firmware_cortex_m4_qemu) on cases worked out by hand.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME firmware_count_instructions
         COMMAND Python3::Interpreter "${CMAKE_CURRENT_SOURCE_DIR}/count_instructions_test.py")
set_tests_properties(firmware_count_instructions PROPERTIES LABELS firmware)
