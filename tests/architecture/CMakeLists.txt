# The layer rule of docs/design.md: no area depends on one above it (includes and CMake links).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME architecture_layers
  COMMAND Python3::Interpreter "${CMAKE_CURRENT_SOURCE_DIR}/check_layers.py" "${PROJECT_SOURCE_DIR}")
add_test(NAME architecture_layers_check_catches_backward_arrows
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/check_layers_catches.sh" "${CMAKE_CURRENT_SOURCE_DIR}/check_layers.py")

# No function of the shipped code runs past 100 lines (docs/design.md, conventions).
add_test(NAME architecture_function_length
  COMMAND Python3::Interpreter "${CMAKE_CURRENT_SOURCE_DIR}/check_function_length.py" "${PROJECT_SOURCE_DIR}" 100)
add_test(NAME architecture_function_length_check_catches_long_functions
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/check_function_length_catches.sh" "${CMAKE_CURRENT_SOURCE_DIR}/check_function_length.py")

# Library code never names a command-line flag; the tools translate fields to flags (docs/design.md).
add_test(NAME architecture_library_flags
  COMMAND Python3::Interpreter "${CMAKE_CURRENT_SOURCE_DIR}/check_library_flags.py" "${PROJECT_SOURCE_DIR}")
add_test(NAME architecture_library_flags_check_catches_flags
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/check_library_flags_catches.sh" "${CMAKE_CURRENT_SOURCE_DIR}/check_library_flags.py")

# Scans of the source tree: they run no compiled project code, so the sanitizer preset skips them.
set_tests_properties(architecture_layers architecture_layers_check_catches_backward_arrows
                     architecture_function_length architecture_function_length_check_catches_long_functions
                     architecture_library_flags architecture_library_flags_check_catches_flags
                     PROPERTIES LABELS source_checks)
