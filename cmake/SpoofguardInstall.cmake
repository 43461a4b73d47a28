# `cmake --install <build> --prefix P` (docs/firmware.md):
#   P/include/spoofguard/runtime/*.hpp, c_api.h   the header-only runtime and its C API
#   P/bin/spoofguard-{synth,verify,sim,emit}      the tools
#   P/share/cmake/spoofguard/                     spoofguardConfig.cmake + version file, exporting
#                                                 spoofguard::runtime and spoofguard_generate_gains()
#   P/share/spoofguard/models/                    the model files, scenarios, paths and gain records
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# share/, not lib/<multiarch>/: the package is architecture-independent (a header-only runtime and
# host tools), and a cross build for another architecture searches share/cmake but not the
# host's multiarch libdir.
set(SPOOFGUARD_INSTALL_CMAKEDIR "${CMAKE_INSTALL_DATADIR}/cmake/spoofguard" CACHE STRING
    "Where spoofguardConfig.cmake is installed, relative to the prefix")

install(TARGETS spoofguard_runtime EXPORT spoofguardTargets INCLUDES DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")
install(DIRECTORY "${PROJECT_SOURCE_DIR}/runtime/include/" DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}"
        FILES_MATCHING PATTERN "*.hpp" PATTERN "*.h")
install(TARGETS spoofguard-synth spoofguard-verify spoofguard-sim spoofguard-emit
        RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
install(DIRECTORY "${PROJECT_SOURCE_DIR}/models/" DESTINATION "${CMAKE_INSTALL_DATADIR}/spoofguard/models"
        FILES_MATCHING PATTERN "*.toml" PATTERN "*.json"
        PATTERN "include" EXCLUDE PATTERN "src" EXCLUDE)
install(EXPORT spoofguardTargets NAMESPACE spoofguard:: DESTINATION "${SPOOFGUARD_INSTALL_CMAKEDIR}")
install(FILES "${PROJECT_SOURCE_DIR}/cmake/SpoofguardGenerateGains.cmake"
        DESTINATION "${SPOOFGUARD_INSTALL_CMAKEDIR}")

configure_package_config_file("${PROJECT_SOURCE_DIR}/cmake/spoofguardConfig.cmake.in"
  "${PROJECT_BINARY_DIR}/package/spoofguardConfig.cmake"
  INSTALL_DESTINATION "${SPOOFGUARD_INSTALL_CMAKEDIR}"
  PATH_VARS CMAKE_INSTALL_BINDIR CMAKE_INSTALL_DATADIR)
# 0.x: a minor version may change the runtime's API, so only the same minor version is compatible.
# ARCH_INDEPENDENT: the runtime is header-only, a cross build (arm-none-eabi) may use this package.
write_basic_package_version_file("${PROJECT_BINARY_DIR}/package/spoofguardConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
install(FILES "${PROJECT_BINARY_DIR}/package/spoofguardConfig.cmake"
              "${PROJECT_BINARY_DIR}/package/spoofguardConfigVersion.cmake"
        DESTINATION "${SPOOFGUARD_INSTALL_CMAKEDIR}")
