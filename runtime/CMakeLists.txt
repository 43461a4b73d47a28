# Header-only runtime: C++17, standard library only, no heap, no exceptions, no I/O.
add_library(spoofguard_runtime INTERFACE)
add_library(spoofguard::runtime ALIAS spoofguard_runtime)
target_compile_features(spoofguard_runtime INTERFACE cxx_std_17)
# The installed include directory comes from install(TARGETS ... INCLUDES DESTINATION) in
# cmake/SpoofguardInstall.cmake (it follows CMAKE_INSTALL_INCLUDEDIR).
target_include_directories(spoofguard_runtime INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
# Installed as spoofguard::runtime (cmake/SpoofguardInstall.cmake): the target's exported name.
set_target_properties(spoofguard_runtime PROPERTIES EXPORT_NAME runtime)
