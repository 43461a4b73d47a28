/* Minimal Cortex-M4F startup: vector table, FPU enable, .data copy, .bss zero, C++ static
   constructors, then main(). Every unused interrupt goes to Default_Handler (a loop). */
#include <stdint.h>

extern uint32_t _estack, _sidata, _sdata, _edata, _sbss, _ebss;
extern void (*__init_array_start[])(void);
extern void (*__init_array_end[])(void);
int main(void);
void SysTick_Handler(void);

void Default_Handler(void) {
  for (;;) {
  }
}

/* Runs before .data and .bss exist: GCC must not turn the copy loops into memcpy/memset calls. */
__attribute__((optimize("no-tree-loop-distribute-patterns"))) void Reset_Handler(void) {
  /* CPACR: full access to coprocessors 10 and 11 (the FPU) before any floating-point instruction. */
  volatile uint32_t* const cpacr = (volatile uint32_t*)0xE000ED88u;
  *cpacr |= (0xFu << 20);
  __asm volatile("dsb\n\tisb" ::: "memory");
  for (uint32_t *src = &_sidata, *dst = &_sdata; dst < &_edata;) *dst++ = *src++;
  for (uint32_t* dst = &_sbss; dst < &_ebss;) *dst++ = 0;
  for (void (**ctor)(void) = __init_array_start; ctor < __init_array_end; ++ctor) (*ctor)();
  main();
  Default_Handler();
}

/* The first 16 entries of the Cortex-M vector table (no vendor interrupts are used). */
__attribute__((section(".isr_vector"), used)) void (*const g_vector_table[16])(void) = {
    (void (*)(void))(&_estack), Reset_Handler, Default_Handler, Default_Handler, /* SP, reset, NMI, HardFault */
    Default_Handler, Default_Handler, Default_Handler, 0, 0, 0, 0,              /* MemManage, BusFault, UsageFault */
    Default_Handler, Default_Handler, 0, Default_Handler, SysTick_Handler,      /* SVC, DebugMon, PendSV, SysTick */
};
