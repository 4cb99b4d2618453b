/* The emulator's boot stub: a few bytes at the start of flash, below the application at 0x08003000. */
ENTRY(stub_reset)
MEMORY
{
  STUB (rx) : ORIGIN = 0x08000000, LENGTH = 0x3000
}
SECTIONS
{
  .vectors : { KEEP(*(.vectors)) } > STUB
  .text : { *(.text*) } > STUB
}
