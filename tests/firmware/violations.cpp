// An image that breaks every rule check_image.py enforces (tests/firmware/firmware_test.sh,
// cortex_m4_violations): heap allocation and operator new/delete; on the step path double-precision
// arithmetic in a callee reached by a tail call, a double-precision libm call, an indirect
// call, a function that calls itself, two that call each other and two that tail-call each other;
// off the step path, from the start, another function that calls itself and an indirect call; a 2 KiB state object; and, in violations_eh.cpp, exceptions and RTTI. check_image.py must
// fail it and name each violation.
#include <cmath>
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
int spoofguard_eh_probe(int value);  // violations_eh.cpp

void SysTick_Handler(void) { g_systicks = g_systicks + 1; }

__attribute__((noinline)) void hook(void) { g_output = 0.0f; }
void (*volatile g_hook)(void) = hook;

// Reached only by a tail call from spoofguard_tick: a double multiply (__aeabi_dmul) and a
// double sqrt (libm's sqrt, not sqrtf).
__attribute__((noinline)) void finish_in_double(void) {
  const double scaled = static_cast<double>(g_input) * 1.5;
  g_output = static_cast<float>(std::sqrt(scaled));
}

// Recursion on the step path: a function calling itself, and a cycle of two. The work after
// each call keeps it a call (no tail call the compiler could turn into a loop).
__attribute__((noinline)) void walk_tree(int depth) {
  if (depth > 0) {
    walk_tree(depth - 1);
    g_output = g_output + 1.0f;
  }
}
__attribute__((noinline)) void pong(int depth);
__attribute__((noinline)) void ping(int depth) {
  if (depth > 0) {
    pong(depth - 1);
    g_output = g_output + 2.0f;
  }
}
__attribute__((noinline)) void pong(int depth) {
  if (depth > 0) {
    ping(depth - 1);
    g_output = g_output + 3.0f;
  }
}

// A cycle through tail calls: each calls the other last, and -Os turns those calls into b.w (the
// firmware test checks the disassembly for it), so the cycle has no bl in it.
__attribute__((noinline, noclone)) void countdown_even(int n);
__attribute__((noinline, noclone)) void countdown_odd(int n) {
  g_output = g_output + 5.0f;
  if (n > 0) countdown_even(n - 1);
}
__attribute__((noinline, noclone)) void countdown_even(int n) {
  g_output = g_output * 0.5f;
  if (n > 0) countdown_odd(n - 1);
}

__attribute__((noinline)) void spoofguard_tick(void) {
  g_scratch = new double[4];  // operator new[] (and malloc underneath)
  firmware::g_spoofguard_loop[0] = 1.0;
  delete[] g_scratch;
  g_block = std::malloc(16);
  std::free(g_block);
  walk_tree(static_cast<int>(g_input));
  ping(static_cast<int>(g_input));
  countdown_odd(static_cast<int>(g_input));
  g_hook();            // an indirect call: blx rN
  finish_in_double();  // a tail call: b.w
}

// Off the step path, reached from the start (check_image.py --no-recursion-from spoofguard_start):
// a recursion of its own, and an indirect call that only the start reaches.
__attribute__((noinline)) void load_waypoints(int count) {
  if (count > 0) {
    load_waypoints(count - 1);
    g_output = g_output + 4.0f;
  }
}
void (*volatile g_start_hook)(void) = hook;
__attribute__((noinline)) void run_start_hook(void) {
  g_start_hook();
  g_output = g_output + 6.0f;
}
__attribute__((noinline)) void spoofguard_start(void) {
  load_waypoints(static_cast<int>(g_input));
  run_start_hook();
}

int main(void) {
  spoofguard_start();
  for (;;) {
    spoofguard_tick();
    g_output = static_cast<float>(spoofguard_eh_probe(static_cast<int>(g_input)));
  }
}
}
