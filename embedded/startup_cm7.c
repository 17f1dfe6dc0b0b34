// SPDX-License-Identifier: MIT
/* embedded/startup_cm7.c: reset handler and vector table of the Cortex-M7 image (after the
 * structure of gcc-arm-none-eabi's startup_ARMCM7.S example): copies .data from flash, clears
 * .bss, enables the FPU (SystemInit: CPACR CP10/CP11 full access), paints the stack with a
 * pattern so the image can measure its high-water mark, runs the static constructors and
 * calls main(). */
#include <stdint.h>

extern uint32_t __etext, __data_start__, __data_end__, __bss_start__, __bss_end__;
extern uint32_t __StackLimit, __StackTop;
extern void (*__preinit_array_start[])(void), (*__preinit_array_end[])(void);
extern void (*__init_array_start[])(void), (*__init_array_end[])(void);
int main(void);
void s3gaze_exit(int code);

/* The C++ ABI's shared-object handle (crtbegin.o, not linked here, defines it elsewhere). */
void* __dso_handle = 0;

#define STACK_PAINT 0x5A5AA5A5u

void SystemInit(void) {
  volatile uint32_t* cpacr = (volatile uint32_t*)0xE000ED88u;
  *cpacr |= (0xFu << 20); /* CP10, CP11: full access (single and double precision FPU) */
  __asm__ volatile("dsb\n\tisb" ::: "memory");
}

void Reset_Handler(void) {
  for (uint32_t *s = &__etext, *d = &__data_start__; d < &__data_end__;) *d++ = *s++;
  for (uint32_t* d = &__bss_start__; d < &__bss_end__;) *d++ = 0;
  SystemInit();
  {
    /* Paint the stack below the current frame (leaving 64 bytes of margin). */
    uint32_t* sp;
    __asm__ volatile("mov %0, sp" : "=r"(sp));
    for (uint32_t* p = &__StackLimit; p < sp - 16; ++p) *p = STACK_PAINT;
  }
  for (void (**f)(void) = __preinit_array_start; f < __preinit_array_end; ++f) (*f)();
  for (void (**f)(void) = __init_array_start; f < __init_array_end; ++f) (*f)();
  s3gaze_exit(main());
}

/* Bytes of the stack region written since reset (the painted words not overwritten, counted
 * from the bottom). */
uint32_t s3gaze_stack_used(void) {
  const uint32_t* p = &__StackLimit;
  while (p < &__StackTop && *p == STACK_PAINT) ++p;
  return (uint32_t)((const char*)&__StackTop - (const char*)p);
}
uint32_t s3gaze_stack_reserved(void) { return (uint32_t)((const char*)&__StackTop - (const char*)&__StackLimit); }

static void Default_Handler(void) {
  for (;;) {
  }
}
void NMI_Handler(void) __attribute__((weak, alias("Default_Handler")));
void HardFault_Handler(void) __attribute__((weak, alias("Default_Handler")));
void MemManage_Handler(void) __attribute__((weak, alias("Default_Handler")));
void BusFault_Handler(void) __attribute__((weak, alias("Default_Handler")));
void UsageFault_Handler(void) __attribute__((weak, alias("Default_Handler")));
void SVC_Handler(void) __attribute__((weak, alias("Default_Handler")));
void DebugMon_Handler(void) __attribute__((weak, alias("Default_Handler")));
void PendSV_Handler(void) __attribute__((weak, alias("Default_Handler")));
void SysTick_Handler(void) __attribute__((weak, alias("Default_Handler")));

__attribute__((section(".isr_vector"), used)) void (*const s3gaze_vectors[16])(void) = {
    (void (*)(void))(&__StackTop), Reset_Handler, NMI_Handler, HardFault_Handler,
    MemManage_Handler, BusFault_Handler, UsageFault_Handler, 0, 0, 0, 0, SVC_Handler,
    DebugMon_Handler, 0, PendSV_Handler, SysTick_Handler};
