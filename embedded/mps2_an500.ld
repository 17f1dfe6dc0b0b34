/* embedded/mps2_an500.ld: a microcontroller-sized memory map for qemu's mps2-an500 (Cortex-M7).
 * Exactly 1 MB of flash (code + read-only data, incl. the network tables, and the initial
 * values of .data) and 512 KB of RAM (.data + .bss + the stack): an image that does not fit a
 * 512 KB-RAM / 1 MB-flash part fails to link. The board has more memory (4 MB SSRAM at 0x0,
 * 4 MB at 0x20000000); these regions use the start of each. No heap: nothing may allocate. */
MEMORY
{
  FLASH (rx) : ORIGIN = 0x00000000, LENGTH = 1024K
  RAM (rwx)  : ORIGIN = 0x20000000, LENGTH = 512K
}

/* Reserved for the stack (top of RAM); the image measures what it used (stack painting). */
__stack_size = 32K;

ENTRY(Reset_Handler)

SECTIONS
{
  .text :
  {
    KEEP(*(.isr_vector))
    *(.text*)
    KEEP(*(.init))
    KEEP(*(.fini))
    *(.rodata*)
    . = ALIGN(4);
  } > FLASH

  .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > FLASH
  .ARM.exidx : { *(.ARM.exidx* .gnu.linkonce.armexidx.*) } > FLASH

  .init_arrays :
  {
    . = ALIGN(4);
    PROVIDE_HIDDEN(__preinit_array_start = .);
    KEEP(*(.preinit_array))
    PROVIDE_HIDDEN(__preinit_array_end = .);
    PROVIDE_HIDDEN(__init_array_start = .);
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    PROVIDE_HIDDEN(__init_array_end = .);
    . = ALIGN(4);
  } > FLASH

  __etext = .;

  .data : AT (__etext)
  {
    . = ALIGN(4);
    __data_start__ = .;
    *(.data*)
    . = ALIGN(4);
    __data_end__ = .;
  } > RAM

  .bss (NOLOAD) :
  {
    . = ALIGN(8);
    __bss_start__ = .;
    *(.bss*)
    *(COMMON)
    . = ALIGN(8);
    __bss_end__ = .;
  } > RAM

  .stack (NOLOAD) :
  {
    . = ALIGN(8);
    __StackLimit = .;
    . = . + __stack_size;
    . = ALIGN(8);
    __StackTop = .;
  } > RAM

  ASSERT(__StackTop <= ORIGIN(RAM) + LENGTH(RAM), "RAM (512 KB) overflowed: .data + .bss + stack")
  /DISCARD/ : { *(.ARM.attributes.dummy) }
}
