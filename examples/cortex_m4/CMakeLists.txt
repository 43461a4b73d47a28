# spoofguard on a bare-metal Cortex-M4F (docs/firmware.md). Configure with the toolchain file and
# an installed spoofguard (its host tools synthesize the float gains at build time):
#   cmake -S examples/cortex_m4 -B build/cortex_m4 \
#         -DCMAKE_TOOLCHAIN_FILE=examples/cortex_m4/arm-none-eabi.cmake -DCMAKE_PREFIX_PATH=<prefix>
#   cmake --build build/cortex_m4
#   python3 examples/cortex_m4/check_image.py build/cortex_m4/firmware.elf --map build/cortex_m4/firmware.map
cmake_minimum_required(VERSION 3.25)
project(spoofguard_cortex_m4 LANGUAGES C CXX)

find_package(spoofguard 0.1 REQUIRED)

set(FIRMWARE_MODEL "${spoofguard_MODELS_DIR}/car_like_heading.toml" CACHE FILEPATH "model file of the vehicle")
# Float gains, certified for float: what the firmware holds is what spoofguard-verify checked.
spoofguard_generate_gains(TARGET vehicle_gains MODEL "${FIRMWARE_MODEL}" SCALAR float)

# main.c is C99 against spoofguard's C API; spoofguard_c_api.cpp, the one C++ file, defines it.
add_executable(firmware main.c spoofguard_c_api.cpp startup.c)
set_source_files_properties(main.c PROPERTIES COMPILE_OPTIONS "-std=c99;-pedantic;-Wdouble-promotion;-Wconversion;-Wshadow")
set_target_properties(firmware PROPERTIES SUFFIX ".elf")
target_link_libraries(firmware PRIVATE vehicle_gains)
# -Os here, after any CMAKE_BUILD_TYPE flags: the documented sizes are for -Os whatever the build type.
target_compile_options(firmware PRIVATE -Os -Wall -Wextra -Werror
  $<$<COMPILE_LANGUAGE:CXX>:-Wdouble-promotion -Wconversion -Wshadow>)
target_link_options(firmware PRIVATE "-T${CMAKE_CURRENT_SOURCE_DIR}/stm32f4.ld"
  "-Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/firmware.map" -Wl,--print-memory-usage)
target_link_libraries(firmware PRIVATE m)

# The same build replaying a scenario on an emulated board (qemu-system-arm -M netduinoplus2,
# semihosting): qemu_replay.c (C99 on the C API, with the world in double of qemu_replay_world.cpp)
# instead of main.c, and a path capacity for the scenario's path.
add_executable(qemu_replay qemu_replay.c qemu_replay_world.cpp semihosting.c spoofguard_c_api.cpp startup.c)
set_source_files_properties(qemu_replay.c semihosting.c PROPERTIES
  COMPILE_OPTIONS "-std=c99;-pedantic;-Wdouble-promotion;-Wconversion;-Wshadow")
set_target_properties(qemu_replay PROPERTIES SUFFIX ".elf")
target_compile_definitions(qemu_replay PRIVATE FIRMWARE_PATH_CAPACITY=512)
target_link_libraries(qemu_replay PRIVATE vehicle_gains m)
target_compile_options(qemu_replay PRIVATE -Os -Wall -Wextra -Werror
  $<$<COMPILE_LANGUAGE:CXX>:-Wdouble-promotion -Wconversion -Wshadow>)
target_link_options(qemu_replay PRIVATE "-T${CMAKE_CURRENT_SOURCE_DIR}/stm32f4.ld"
  "-Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/qemu_replay.map")
