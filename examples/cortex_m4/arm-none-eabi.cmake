# CMake toolchain file: bare-metal Cortex-M4F with the FPU (Debian gcc-arm-none-eabi,
# libnewlib-arm-none-eabi, libstdc++-arm-none-eabi-newlib).
#   cmake -S examples/cortex_m4 -B build/cortex_m4 \
#         -DCMAKE_TOOLCHAIN_FILE=examples/cortex_m4/arm-none-eabi.cmake -DCMAKE_PREFIX_PATH=<spoofguard prefix>
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
# No operating system to run a test program on: CMake's compiler checks build a library instead.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

# Single-precision FPU, hard-float calling convention; size-optimized; no exceptions or RTTI (the
# runtime uses neither); every function and object in its own section so --gc-sections drops the
# unused ones and the size report attributes what remains.
set(_cortex_m4_flags "-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard -Os -ffunction-sections -fdata-sections")
set(CMAKE_C_FLAGS_INIT "${_cortex_m4_flags}")
set(CMAKE_CXX_FLAGS_INIT "${_cortex_m4_flags} -fno-exceptions -fno-rtti -fno-threadsafe-statics -fno-use-cxa-atexit")
# Our own startup (startup.c) instead of crt0; newlib-nano for the little of libc that libm needs.
set(CMAKE_EXE_LINKER_FLAGS_INIT "-nostartfiles --specs=nano.specs -Wl,--gc-sections")

# Libraries and headers of the target only; programs (spoofguard-synth runs on the build host) and
# CMake packages (spoofguard's is architecture-independent: a header-only runtime and host tools)
# from the host.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
