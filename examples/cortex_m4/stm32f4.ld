/* Minimal linker script for a Cortex-M4F with 512 KiB flash at 0x08000000 and 128 KiB SRAM at
   0x20000000 (an STM32F4-class part). Vector table first, then code and constants in flash;
   .data is copied from flash and .bss zeroed by startup.c; the stack grows down from the top. */
ENTRY(Reset_Handler)

MEMORY
{
  FLASH (rx)  : ORIGIN = 0x08000000, LENGTH = 512K
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 128K
}

_estack = ORIGIN(RAM) + LENGTH(RAM);

SECTIONS
{
  .isr_vector : { KEEP(*(.isr_vector)) } > FLASH

  .text :
  {
    *(.text .text.*)
    *(.rodata .rodata.*)
    . = ALIGN(4);
  } > FLASH

  /* Unwind tables: empty for code built with -fno-exceptions; the bounds are what libgcc's
     unwinder looks for if a library with exceptions is linked in (check_image.py then fails). */
  .ARM.exidx :
  {
    __exidx_start = .;
    *(.ARM.exidx* .gnu.linkonce.armexidx.*)
    __exidx_end = .;
  } > FLASH

  .init_array :
  {
    . = ALIGN(4);
    __init_array_start = .;
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    __init_array_end = .;
  } > FLASH

  _sidata = LOADADDR(.data);
  .data :
  {
    . = ALIGN(4);
    _sdata = .;
    *(.data .data.*)
    . = ALIGN(4);
    _edata = .;
  } > RAM AT > FLASH

  .bss (NOLOAD) :
  {
    . = ALIGN(4);
    _sbss = .;
    *(.bss .bss.* COMMON)
    . = ALIGN(4);
    _ebss = .;
  } > RAM
  /* The heap's start for newlib's _sbrk; the firmware uses no heap (check_image.py proves it). */
  PROVIDE(end = _ebss);
  /* crtbegin's DSO handle, for a library that registers static destructors (not this firmware). */
  PROVIDE(__dso_handle = 0);

  /DISCARD/ : { *(.ARM.attributes) *(.comment) }
}
