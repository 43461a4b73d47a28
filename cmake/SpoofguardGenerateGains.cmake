# spoofguard_generate_gains(TARGET <target> MODEL <model.toml>
#                           [SCALAR float|double] [SOLVER ipopt|nlopt]
#                           [GAINS <record.json>] [NAME <model name>])
#
# Generates <model name>_gains.hpp and <model name>_gains.json at build time into
# ${CMAKE_BINARY_DIR}/generated/<target>/ and defines an INTERFACE library <target> whose include
# directory is that folder and which links spoofguard::runtime. A target that links <target> can
# `#include "<model name>_gains.hpp"` (namespace spoofguard::gains::<model name>, kGains<Scalar>).
#
# Without GAINS the gains are synthesized: spoofguard-synth <model> --out <dir> --scalar <SCALAR>
# --solver <SOLVER> --json <dir>/<model name>_synth_report.json (defaults: double, ipopt). The
# header exists only when synth verified what it wrote; when synth exits 1 (infeasible, a check
# failed) or 2 (bad input) the build fails with synth's table or message, and no header of an
# earlier run is left behind. The whole output of synth is kept in <dir>/<model name>_synth.log.
#
# With GAINS the given gains are emitted as they are, not verified (spoofguard-emit --help); this
# is for gains that cannot be certified but whose header is still needed (the paper's).
#
# The header is regenerated whenever the model file, the gains record, the tool or this file
# change. The output names depend on the model's [model] name: it is read from the model file at
# configure time (the file is a configure dependency, so renaming the model re-runs CMake); NAME
# overrides that. Inputs inside the project's source tree are passed relative to it, so the
# provenance of the header names "models/..." wherever the checkout lives.
#
# The tools: the cache variables SPOOFGUARD_SYNTH_EXECUTABLE and SPOOFGUARD_EMIT_EXECUTABLE name
# installed tools; empty (the default) means the targets spoofguard-synth and spoofguard-emit of
# this build. A project outside this tree sets them, provides spoofguard::runtime, and includes
# this file (it is self-contained: the build step runs it again in script mode).
#
# Target properties of <target>: SPOOFGUARD_GAINS_HEADER, SPOOFGUARD_GAINS_RECORD (absolute paths),
# SPOOFGUARD_GAINS_REPORT (synth's JSON report; empty with GAINS), SPOOFGUARD_GAINS_MODEL (the
# model file, absolute), SPOOFGUARD_GAINS_NAME (the model name).

if(CMAKE_SCRIPT_MODE_FILE AND CMAKE_SCRIPT_MODE_FILE STREQUAL CMAKE_CURRENT_LIST_FILE)
  # ---- build step (cmake -P this file): run the tool, keep its output, fail with its message ----
  foreach(var SG_TOOL SG_TOOL_NAME SG_MODEL SG_OUT_DIR SG_HEADER SG_RECORD SG_LOG)
    if(NOT DEFINED ${var})
      message(FATAL_ERROR "SpoofguardGenerateGains.cmake: -D${var}=... is required in script mode")
    endif()
  endforeach()
  # A header of an earlier run must not survive a failed one (the build would otherwise be able to
  # pick it up later); the tools write atomically, so this leaves either a complete pair or none.
  file(REMOVE "${SG_HEADER}" "${SG_RECORD}")
  if(SG_GAINS)
    set(command "${SG_TOOL}" "${SG_MODEL}" --gains "${SG_GAINS}" --out "${SG_OUT_DIR}")
  else()
    set(command "${SG_TOOL}" "${SG_MODEL}" --out "${SG_OUT_DIR}" --scalar "${SG_SCALAR}"
                --solver "${SG_SOLVER}" --json "${SG_REPORT}")
  endif()
  execute_process(COMMAND ${command}
                  RESULT_VARIABLE status
                  OUTPUT_VARIABLE tool_stdout
                  ERROR_VARIABLE tool_stderr)
  string(JOIN " " command_line ${command})
  file(WRITE "${SG_LOG}" "$ ${command_line}\n${tool_stdout}${tool_stderr}exit status: ${status}\n")
  if(NOT status STREQUAL "0")
    file(REMOVE "${SG_HEADER}" "${SG_RECORD}")
    if(status STREQUAL "1")
      set(meaning "no gains that pass: invalid constants, infeasible or a check failed; nothing was written")
    elseif(status STREQUAL "2")
      set(meaning "bad input")
    else()
      set(meaning "unexpected status")
    endif()
    # The tool's own words and the verdict, unformatted (FATAL_ERROR re-wraps text, which would
    # break a table and the line a user searches for); then the error that stops the build.
    message(NOTICE "${tool_stdout}${tool_stderr}\n"
                   "${SG_TOOL_NAME} failed on ${SG_MODEL} (exit status ${status}: ${meaning})\n"
                   "command: ${command_line}\n"
                   "log: ${SG_LOG}")
    message(FATAL_ERROR "${SG_TOOL_NAME} failed on ${SG_MODEL} (exit status ${status})")
  endif()
  foreach(file IN ITEMS "${SG_HEADER}" "${SG_RECORD}")
    if(NOT EXISTS "${file}")
      message(NOTICE "${tool_stdout}${tool_stderr}")
      message(FATAL_ERROR
              "${SG_TOOL_NAME} exited 0 on ${SG_MODEL} but did not write ${file} (does NAME match the "
              "model's [model] name?)")
    endif()
  endforeach()
  return()
endif()

set(SPOOFGUARD_SYNTH_EXECUTABLE "" CACHE FILEPATH
    "spoofguard-synth used by spoofguard_generate_gains (empty: the spoofguard-synth target of this build)")
set(SPOOFGUARD_EMIT_EXECUTABLE "" CACHE FILEPATH
    "spoofguard-emit used by spoofguard_generate_gains (empty: the spoofguard-emit target of this build)")

# Inside the project's source tree: relative to it (stable provenance); elsewhere: absolute.
function(_spoofguard_source_relative out path)
  file(RELATIVE_PATH relative "${PROJECT_SOURCE_DIR}" "${path}")
  if(relative MATCHES "^\\.\\.")
    set(${out} "${path}" PARENT_SCOPE)
  else()
    set(${out} "${relative}" PARENT_SCOPE)
  endif()
endfunction()

# ARG_<keyword> of the caller if given, else the first of the allowed values; anything else is fatal.
function(_spoofguard_choice out where keyword default)
  set(value "${default}")
  if(DEFINED ARG_${keyword})
    set(value "${ARG_${keyword}}")
  endif()
  if(NOT value IN_LIST ARGN AND NOT value STREQUAL default)
    string(JOIN " or " allowed ${default} ${ARGN})
    message(FATAL_ERROR "${where}: ${keyword}: expected ${allowed}, got \"${value}\"")
  endif()
  set(${out} "${value}" PARENT_SCOPE)
endfunction()

function(spoofguard_generate_gains)
  set(where "spoofguard_generate_gains")
  if(NOT ARGV0 STREQUAL "TARGET")
    string(JOIN " " ARGV ${ARGV})
    message(FATAL_ERROR "${where}: expected TARGET <target> MODEL <file> [SCALAR float|double] "
                        "[SOLVER ipopt|nlopt] [GAINS <record>] [NAME <name>], got: ${ARGV}")
  endif()
  cmake_parse_arguments(PARSE_ARGV 0 ARG "" "TARGET;MODEL;SCALAR;SOLVER;GAINS;NAME" "")
  if(ARG_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "${where}(${ARG_TARGET}): unexpected arguments: ${ARG_UNPARSED_ARGUMENTS}")
  endif()
  if(ARG_KEYWORDS_MISSING_VALUES)
    message(FATAL_ERROR "${where}(${ARG_TARGET}): no value for ${ARG_KEYWORDS_MISSING_VALUES}")
  endif()
  set(target "${ARG_TARGET}")
  set(where "${where}(${target})")
  if(NOT target)
    message(FATAL_ERROR "${where}: TARGET <name> is required")
  endif()
  if(NOT ARG_MODEL)
    message(FATAL_ERROR "${where}: MODEL <toml> is required")
  endif()
  if(ARG_GAINS AND (DEFINED ARG_SCALAR OR DEFINED ARG_SOLVER))
    message(FATAL_ERROR "${where}: SCALAR and SOLVER are for synthesized gains; GAINS are emitted "
                        "as given (drop SCALAR/SOLVER or GAINS)")
  endif()
  _spoofguard_choice(scalar "${where}" SCALAR double float)
  _spoofguard_choice(solver "${where}" SOLVER ipopt nlopt)

  get_filename_component(model "${ARG_MODEL}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
  if(NOT EXISTS "${model}")
    message(FATAL_ERROR "${where}: model file ${model} does not exist")
  endif()
  set(gains "")
  if(ARG_GAINS)
    get_filename_component(gains "${ARG_GAINS}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
    if(NOT EXISTS "${gains}")
      message(FATAL_ERROR "${where}: gains record ${gains} does not exist")
    endif()
  endif()

  set(name "${ARG_NAME}")
  if(NOT name)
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
      message(FATAL_ERROR "${where}: no name = \"...\" in the [model] table of ${model}; "
                          "pass NAME <model name>")
    endif()
  endif()

  # The tool: an installed executable (cache variable) or this build's target.
  if(gains)
    set(tool_name spoofguard-emit)
    set(tool_override "${SPOOFGUARD_EMIT_EXECUTABLE}")
    set(tool_variable SPOOFGUARD_EMIT_EXECUTABLE)
  else()
    set(tool_name spoofguard-synth)
    set(tool_override "${SPOOFGUARD_SYNTH_EXECUTABLE}")
    set(tool_variable SPOOFGUARD_SYNTH_EXECUTABLE)
  endif()
  if(tool_override)
    if(NOT EXISTS "${tool_override}")
      message(FATAL_ERROR "${where}: ${tool_variable} = ${tool_override} does not exist")
    endif()
    set(tool "${tool_override}")
    set(tool_dependency "${tool_override}")
  elseif(TARGET ${tool_name})
    set(tool "$<TARGET_FILE:${tool_name}>")
    set(tool_dependency ${tool_name})  # target-level and file-level: rebuilt tool, new header
  else()
    message(FATAL_ERROR "${where}: no ${tool_name} target in this build; set ${tool_variable} to an "
                        "installed ${tool_name}")
  endif()

  set(out_dir "${CMAKE_BINARY_DIR}/generated/${target}")
  set(header "${out_dir}/${name}_gains.hpp")
  set(record "${out_dir}/${name}_gains.json")
  set(log "${out_dir}/${name}_synth.log")
  set(report "")
  set(outputs "${header}" "${record}")
  _spoofguard_source_relative(model_arg "${model}")
  if(gains)
    set(log "${out_dir}/${name}_emit.log")
    _spoofguard_source_relative(gains_arg "${gains}")
    set(mode_args "-DSG_GAINS=${gains_arg}")
    set(comment "${tool_name}: ${name}_gains.hpp from ${model_arg} and ${gains_arg} (as given, not verified)")
  else()
    set(report "${out_dir}/${name}_synth_report.json")
    list(APPEND outputs "${report}")
    set(mode_args "-DSG_SCALAR=${scalar}" "-DSG_SOLVER=${solver}" "-DSG_REPORT=${report}")
    set(comment "${tool_name}: ${name}_gains.hpp from ${model_arg} (${solver}, ${scalar})")
  endif()

  add_custom_command(
    OUTPUT ${outputs}
    COMMAND "${CMAKE_COMMAND}"
            "-DSG_TOOL=${tool}" "-DSG_TOOL_NAME=${tool_name}" "-DSG_MODEL=${model_arg}"
            "-DSG_OUT_DIR=${out_dir}" "-DSG_HEADER=${header}" "-DSG_RECORD=${record}" "-DSG_LOG=${log}"
            ${mode_args}
            -P "${CMAKE_CURRENT_FUNCTION_LIST_FILE}"
    BYPRODUCTS "${log}"
    WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}"
    DEPENDS "${model}" ${gains} ${tool_dependency} "${CMAKE_CURRENT_FUNCTION_LIST_FILE}"
    COMMENT "${comment}"
    VERBATIM)
  add_custom_target(${target}_generate DEPENDS ${outputs})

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
    SPOOFGUARD_GAINS_RECORD "${record}"
    SPOOFGUARD_GAINS_REPORT "${report}"
    SPOOFGUARD_GAINS_MODEL "${model}"
    SPOOFGUARD_GAINS_NAME "${name}")
endfunction()
