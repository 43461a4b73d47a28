# spoofguard_add_area(<area> SOURCES <src...> [PUBLIC <deps...>] [PRIVATE <deps...>])
#
# One area of docs/design.md as a library: spoofguard_<area> with the alias spoofguard::<area>,
# C++17, the public headers of <area>/include, the project's warnings. PUBLIC and PRIVATE are the
# links (tests/architecture/check_layers.py reads them: an area links only areas below it).
function(spoofguard_add_area area)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  set(target spoofguard_${area})
  add_library(${target} ${ARG_SOURCES})
  add_library(spoofguard::${area} ALIAS ${target})
  target_compile_features(${target} PUBLIC cxx_std_17)
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:include>)
  target_link_libraries(${target} PUBLIC ${ARG_PUBLIC} PRIVATE ${ARG_PRIVATE})
  spoofguard_warnings(${target})
endfunction()
