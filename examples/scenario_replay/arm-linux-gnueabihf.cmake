# CMake toolchain file: 32-bit ARM Linux, hard-float ABI (Debian g++-arm-linux-gnueabihf, ARMv7-A),
# statically linked so that qemu-arm (Debian qemu-user) runs it without a sysroot. The FPU is VFPv4
# (-mfpu=vfpv4-d16), not Debian's default VFPv3: VFPv4 has the fused multiply-add the Cortex-M4F's
# FPv4-SP has, so the float replay contracts a*b+c into vfma.f32 where the firmware does.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_CXX_COMPILER arm-linux-gnueabihf-g++)
set(CMAKE_CXX_FLAGS_INIT "-mfpu=vfpv4-d16 -mfloat-abi=hard")
set(CMAKE_EXE_LINKER_FLAGS_INIT "-static")
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-arm)
set(CMAKE_FIND_ROOT_PATH /usr/arm-linux-gnueabihf)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
# spoofguard's package is architecture-independent (header-only runtime, host tools).
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
