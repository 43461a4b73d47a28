// An image that breaks every rule check_image.py enforces (tests/firmware/firmware_test.sh,
// cortex_m4_violations): heap allocation, operator new, double-precision arithmetic on the step
// path, and a 2 KiB state object. check_image.py must fail it and name each violation.
#include <cstdlib>
#include <new>

namespace firmware {
volatile double g_spoofguard_loop[256];  // "state" of 2,048 bytes
}

extern "C" {
volatile float g_input;
volatile float g_output;
volatile unsigned g_systicks;
double* volatile g_scratch;  // volatile: the compiler may not elide the allocations below
void* volatile g_block;
void SysTick_Handler(void) { g_systicks = g_systicks + 1; }

__attribute__((noinline)) void spoofguard_tick(void) {
  g_scratch = new double[4];                          // operator new[] (and malloc underneath)
  g_scratch[0] = static_cast<double>(g_input) * 1.5;  // double multiply: __aeabi_dmul
  firmware::g_spoofguard_loop[0] = g_scratch[0];
  g_output = static_cast<float>(g_scratch[0]);
  delete[] g_scratch;
  g_block = std::malloc(16);
  std::free(g_block);
}

int main(void) {
  for (;;) spoofguard_tick();
}
}
