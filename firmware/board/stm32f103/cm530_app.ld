/* CM-530 application image, linked behind the ROBOTIS bootloader.
 *
 * Flash: the bootloader owns 0x08000000..0x08002FFF and jumps to the vector table at 0x08003000
 * (ROBOTIS "Embedded C (CM-530)": "The firmware starting address is 0X8003000"). The code region is the
 * firmware budget, 32 KiB, so the linker itself refuses a larger image; after it come the two 18 KiB gait
 * table banks (a 16 KiB table, GT_TABLE_BYTES_MAX, and a 2 KiB page for the bank header; core/bank.h),
 * bank 0 holding the compiled-in table. All of it, 0x08003000 to 0x08014000, also fits the 128 KiB of
 * QEMU's stm32vldiscovery. The STM32F103RE's 2 KiB flash pages divide every boundary, so a bank can be
 * erased without touching code; flash.c refuses any address outside BANK0..BANK1.
 *
 * RAM: the STM32F103RE has 64 KiB, but only the first 8 KiB are used, so that the same binary runs
 * unchanged in QEMU's stm32vldiscovery (STM32F100RB, 8 KiB of SRAM). The stack grows down from the top
 * of those 8 KiB; the .stack section reserves STACK_BYTES for it, so data + bss + stack overflowing the
 * 8 KiB is a link error. */
ENTRY(Reset_Handler)

MEMORY
{
  FLASH (rx) : ORIGIN = 0x08003000, LENGTH = 32K
  BANK0 (r)  : ORIGIN = 0x0800B000, LENGTH = 18K
  BANK1 (r)  : ORIGIN = 0x0800F800, LENGTH = 18K
  RAM (rwx)  : ORIGIN = 0x20000000, LENGTH = 8K
}

STACK_BYTES = 2K;
FLASH_PAGE_BYTES = 2K;
/* flash.c programs and erases only between these (board.h: BOARD_BANK_BYTES each). */
gait_bank0_base = ORIGIN(BANK0);
gait_bank1_base = ORIGIN(BANK1);
gait_banks_end = ORIGIN(BANK1) + LENGTH(BANK1);
__stack_top = ORIGIN(RAM) + LENGTH(RAM);

SECTIONS
{
  .isr_vector :
  {
    KEEP(*(.isr_vector))
  } > FLASH

  .text :
  {
    *(.text .text.*)
    *(.rodata .rodata.*)
    . = ALIGN(4);
  } > FLASH

  /* Unwind tables that libgcc helpers may carry; C code here never unwinds. */
  .ARM.exidx :
  {
    *(.ARM.exidx* .gnu.linkonce.armexidx.*)
  } > FLASH

  .data :
  {
    . = ALIGN(4);
    __data_start = .;
    *(.data .data.*)
    . = ALIGN(4);
    __data_end = .;
  } > RAM AT > FLASH
  __data_load = LOADADDR(.data);

  .bss (NOLOAD) :
  {
    . = ALIGN(4);
    __bss_start = .;
    *(.bss .bss.*)
    *(COMMON)
    . = ALIGN(4);
    __bss_end = .;
  } > RAM

  .stack (NOLOAD) : ALIGN(8)
  {
    . = . + STACK_BYTES;
  } > RAM

  .gait_bank0 :
  {
    KEEP(*(.gait_bank0))
  } > BANK0

  /* No heap: nothing may pull in malloc. */
  /DISCARD/ :
  {
    *(.heap .heap.*)
  }
}

ASSERT(ADDR(.isr_vector) == ORIGIN(FLASH), "the vector table must sit where the bootloader jumps: 0x08003000")
ASSERT(ORIGIN(BANK0) >= ORIGIN(FLASH) + LENGTH(FLASH), "the banks lie after the code: erasing one never touches code")
ASSERT(ORIGIN(BANK1) == ORIGIN(BANK0) + LENGTH(BANK0), "bank 1 follows bank 0")
ASSERT(ORIGIN(BANK0) % FLASH_PAGE_BYTES == 0 && LENGTH(BANK0) % FLASH_PAGE_BYTES == 0, "banks are whole pages")
ASSERT(LENGTH(BANK0) == 18K && LENGTH(BANK1) == 18K, "BOARD_BANK_BYTES: a 16 KiB table and a header page")
ASSERT(SIZEOF(.gait_bank0) <= 16K, "the compiled-in table leaves bank 0's header page free")
ASSERT(__stack_top % 8 == 0, "AAPCS wants an 8-byte aligned stack")
