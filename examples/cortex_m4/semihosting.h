/* ARM semihosting (the debugger, or qemu-system-arm -semihosting, services a bkpt 0xab): the few
   calls an emulated image needs to read its input and write its output as host files. Not for a
   production image: without a debugger attached, bkpt 0xab stops the core (HardFault). */
#ifndef SPOOFGUARD_EXAMPLE_SEMIHOSTING_H
#define SPOOFGUARD_EXAMPLE_SEMIHOSTING_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

enum { SEMIHOSTING_READ_BINARY = 1, SEMIHOSTING_WRITE_BINARY = 5 }; /* fopen modes "rb", "wb" */

/* Opens a host file (a path relative to the emulator's working directory): a handle, or -1. */
int32_t semihosting_open(const char* name, int32_t mode);
/* Reads exactly size bytes: 1 when all were read, 0 on a short read or an error. */
int semihosting_read_all(int32_t handle, void* buffer, size_t size);
/* Writes exactly size bytes: 1 when all were written, 0 otherwise. */
int semihosting_write_all(int32_t handle, const void* buffer, size_t size);
/* Closes a host file: 1 on success. */
int semihosting_close(int32_t handle);
/* Writes a NUL-terminated text to the host's stderr (the debug console). */
void semihosting_write_text(const char* text);
/* Ends the emulation with the exit status (SYS_EXIT_EXTENDED, application exit). */
void semihosting_exit(int32_t status) __attribute__((noreturn));

#ifdef __cplusplus
}
#endif

#endif
