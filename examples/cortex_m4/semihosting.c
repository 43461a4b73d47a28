/* ARM semihosting calls (semihosting.h), by the operation numbers of the ARM semihosting
   specification: r0 = operation, r1 = its parameter block, bkpt 0xab, r0 = result. */
#include "semihosting.h"

enum {
  SYS_OPEN = 0x01,
  SYS_CLOSE = 0x02,
  SYS_WRITE0 = 0x04,
  SYS_WRITE = 0x05,
  SYS_READ = 0x06,
  SYS_EXIT_EXTENDED = 0x20,
  ADP_STOPPED_APPLICATION_EXIT = 0x20026
};

static int32_t semihosting_call(int32_t operation, const void* parameters) {
  register int32_t r0 __asm("r0") = operation;
  register const void* r1 __asm("r1") = parameters;
  __asm volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

static size_t text_length(const char* text) {
  size_t length = 0;
  while (text[length] != '\0') ++length;
  return length;
}

int32_t semihosting_open(const char* name, int32_t mode) {
  const uint32_t parameters[3] = {(uint32_t)(uintptr_t)name, (uint32_t)mode, (uint32_t)text_length(name)};
  return semihosting_call(SYS_OPEN, parameters);
}

/* SYS_READ and SYS_WRITE return the number of bytes NOT transferred. */
int semihosting_read_all(int32_t handle, void* buffer, size_t size) {
  const uint32_t parameters[3] = {(uint32_t)handle, (uint32_t)(uintptr_t)buffer, (uint32_t)size};
  return semihosting_call(SYS_READ, parameters) == 0;
}

int semihosting_write_all(int32_t handle, const void* buffer, size_t size) {
  const uint32_t parameters[3] = {(uint32_t)handle, (uint32_t)(uintptr_t)buffer, (uint32_t)size};
  return semihosting_call(SYS_WRITE, parameters) == 0;
}

int semihosting_close(int32_t handle) {
  const uint32_t parameters[1] = {(uint32_t)handle};
  return semihosting_call(SYS_CLOSE, parameters) == 0;
}

void semihosting_write_text(const char* text) { (void)semihosting_call(SYS_WRITE0, text); }

void semihosting_exit(int32_t status) {
  const uint32_t parameters[2] = {ADP_STOPPED_APPLICATION_EXIT, (uint32_t)status};
  (void)semihosting_call(SYS_EXIT_EXTENDED, parameters);
  for (;;) {
  }
}
