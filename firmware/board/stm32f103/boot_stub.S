/* Stand-in for the ROBOTIS bootloader, for the emulator only (never flashed to a CM-530): a vector
 * table at 0x08000000 whose reset handler does what the bootloader's jump does, load the application's
 * stack pointer and reset vector from 0x08003000 and branch there. */
  .syntax unified
  .cpu cortex-m3
  .thumb

  .equ APP_BASE, 0x08003000     /* CM530_APP_BASE */
  .equ RAM_TOP, 0x20002000      /* top of the 8 KiB the application uses */

  .section .vectors, "a"
  .word RAM_TOP
  .word stub_reset              /* a Thumb function: the linker sets bit 0 */

  .text
  .global stub_reset
  .type stub_reset, %function
  .thumb_func
stub_reset:
  ldr r0, =APP_BASE
  ldr r1, [r0]                  /* the application's initial stack pointer */
  msr msp, r1
  ldr r1, [r0, #4]              /* its reset vector */
  bx r1
  .ltorg
