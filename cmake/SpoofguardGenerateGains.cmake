# spoofguard_generate_gains(<target> MODEL <model.toml> GAINS <record.json> [NAME <model name>])
#
# Generates <model name>_gains.hpp and <model name>_gains.json at build time with spoofguard-emit
# into ${CMAKE_BINARY_DIR}/generated/<target>/ and defines an INTERFACE library <target> whose
# include directory is that folder and which links spoofguard::runtime. A target that links
# <target> can `#include "<model name>_gains.hpp"`; the header is regenerated whenever the model
# file, the gains record or spoofguard-emit change.
#
# The output file names depend on the model's [model] name. It is read from the model file at
# configure time (the file is a configure dependency, so renaming the model re-runs CMake);
# NAME overrides that. The gains are emitted as given, not verified (see spoofguard-emit --help).
function(spoofguard_generate_gains target)
  cmake_parse_arguments(PARSE_ARGV 1 ARG "" "MODEL;GAINS;NAME" "")
  if(ARG_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "spoofguard_generate_gains(${target}): unexpected arguments: ${ARG_UNPARSED_ARGUMENTS}")
  endif()
  if(NOT ARG_MODEL OR NOT ARG_GAINS)
    message(FATAL_ERROR "spoofguard_generate_gains(${target}): MODEL <toml> and GAINS <json> are required")
  endif()
  get_filename_component(model "${ARG_MODEL}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
  get_filename_component(gains "${ARG_GAINS}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")

  set(name "${ARG_NAME}")
  if(NOT name)
    if(NOT EXISTS "${model}")
      message(FATAL_ERROR "spoofguard_generate_gains(${target}): model file ${model} does not exist")
    endif()
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${model}")
    # name = "..." inside the [model] table (a C++ identifier, docs/model-format.md).
    file(STRINGS "${model}" lines)
    set(table "")
    foreach(line IN LISTS lines)
      if(line MATCHES "^[ \t]*\\[([^]]*)\\]")
        string(STRIP "${CMAKE_MATCH_1}" table)
      elseif(table STREQUAL "model" AND line MATCHES "^[ \t]*name[ \t]*=[ \t]*[\"']([A-Za-z_][A-Za-z0-9_]*)[\"']")
        set(name "${CMAKE_MATCH_1}")
        break()
      endif()
    endforeach()
    if(NOT name)
      message(FATAL_ERROR "spoofguard_generate_gains(${target}): no name = \"...\" in the [model] "
                          "table of ${model}; pass NAME <model name>")
    endif()
  endif()

  set(out_dir "${CMAKE_BINARY_DIR}/generated/${target}")
  set(header "${out_dir}/${name}_gains.hpp")
  set(record "${out_dir}/${name}_gains.json")
  # Inputs inside the source tree are passed relative to it, so the provenance comment of the
  # generated header names "models/..." and does not depend on where the checkout lives.
  set(model_arg "${model}")
  set(gains_arg "${gains}")
  file(RELATIVE_PATH model_relative "${PROJECT_SOURCE_DIR}" "${model}")
  file(RELATIVE_PATH gains_relative "${PROJECT_SOURCE_DIR}" "${gains}")
  if(NOT model_relative MATCHES "^\\.\\.")
    set(model_arg "${model_relative}")
  endif()
  if(NOT gains_relative MATCHES "^\\.\\.")
    set(gains_arg "${gains_relative}")
  endif()
  add_custom_command(
    OUTPUT "${header}" "${record}"
    COMMAND spoofguard-emit "${model_arg}" --gains "${gains_arg}" --out "${out_dir}"
    WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}"
    DEPENDS "${model}" "${gains}" spoofguard-emit
    COMMENT "spoofguard-emit: ${name}_gains.hpp from ${model} and ${gains}"
    VERBATIM)
  add_custom_target(${target}_generate DEPENDS "${header}" "${record}")

  add_library(${target} INTERFACE)
  # The folder must exist at configure time: CMake rejects a missing INTERFACE include directory
  # of an imported target, and some tools scan include paths early.
  file(MAKE_DIRECTORY "${out_dir}")
  target_include_directories(${target} INTERFACE "$<BUILD_INTERFACE:${out_dir}>")
  target_link_libraries(${target} INTERFACE spoofguard::runtime)
  # Followed transitively by everything that links ${target}: the header exists before they compile.
  add_dependencies(${target} ${target}_generate)
  set_target_properties(${target} PROPERTIES
    SPOOFGUARD_GAINS_HEADER "${header}"
    SPOOFGUARD_GAINS_RECORD "${record}")
endfunction()
