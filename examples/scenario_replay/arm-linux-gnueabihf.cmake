# CMake toolchain file: 32-bit ARM Linux, hard-float ABI (Debian g++-arm-linux-gnueabihf: ARMv7-A,
# VFPv3-D16), statically linked so that qemu-arm (Debian qemu-user) runs it without a sysroot.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_CXX_COMPILER arm-linux-gnueabihf-g++)
set(CMAKE_EXE_LINKER_FLAGS_INIT "-static")
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-arm)
set(CMAKE_FIND_ROOT_PATH /usr/arm-linux-gnueabihf)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
# spoofguard's package is architecture-independent (header-only runtime, host tools).
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
