"""Target constants for the ROBOTIS CM-530 (STM32F103RE) and its ROBOTIS bootloader.

Sources are in ../shared/reference/cm530-and-dynamixel.md: §1.1 (memory map), §2 (bootloader), §3
(Dynamixel). What is confirmed and what is not is said next to each value, because the bootloader's
sources are not public and some of its behaviour is known only from working third-party tools.
"""

import re

# --- Memory map (§1.1: tician/cm530 stm32.ld, EMB530 "starting address is 0X8003000") ---------------
FLASH_BASE = 0x0800_0000
#: The bootloader occupies the first 12 KiB; applications are linked to start here, vector table first.
APP_BASE = 0x0800_3000
#: End of the 512 KiB of flash of the STM32F103RE (exclusive).
FLASH_END = 0x0808_0000
APP_MAX_BYTES = FLASH_END - APP_BASE
SRAM_BASE = 0x2000_0000
#: End of the 64 KiB of SRAM (exclusive); the linker's _estack, the usual initial SP, equals it.
SRAM_END = 0x2001_0000

# --- Cortex-M vector table ---------------------------------------------------------------------------
VECTOR_BYTES = 4  # each entry is a little-endian u32
VECTOR_INITIAL_SP = 0  # entry 0: initial main stack pointer
VECTOR_RESET = 1  # entry 1: reset handler address
#: Bit 0 of a Cortex-M exception vector must be 1 (Thumb state); an even reset vector hard-faults.
THUMB_BIT = 0x1
#: The first bytes of an Intel HEX file, used only to say "you gave me the .hex" in the error.
INTEL_HEX_START = b":"
#: The first bytes of an ELF file (the linker's output, before objcopy makes the .bin).
ELF_MAGIC = b"\x7fELF"

# --- Bootloader link (§2: EMB530; ROBOTIS e-manual RoboPlus Terminal page; Daniil-Budnik loader) -----
BOOTLOADER_BAUD = 57600  # 8N1, no flow control (confirmed: e-manual terminal page, Daniil's loader)
#: Sent repeatedly while the user resets the board: the bootloader stays in charge only if it sees
#: '#' right after reset (confirmed: EMB530 "while pressing the '#' button ... press the reset switch").
ENTER_CHAR = b"#"
#: The load command. The leading newline ends whatever '#' characters the bootloader has buffered as
#: a command line, so that "L" arrives on a line of its own (Daniil's working loader sends exactly this).
LOAD_COMMAND = b"\nL\n"
#: Answer to the load command (confirmed by Daniil's loader, which waits for it).
READY_TOKEN = "Ready.."
#: Printed after the image has been received (confirmed by Daniil's loader, which waits for it). What
#: follows it is UNCONFIRMED: we expect a number, read as hexadecimal, see ``parse_checksum``.
CHECKSUM_TOKEN = "Checksum:"
#: Runs the loaded program (confirmed: EMB530 "GO"; Daniil's loader sends exactly this).
GO_COMMAND = b"\nGO\n"
#: The banner. Its wording comes from an older Python flasher for "a Robotis control board" and is
#: UNCONFIRMED for the CM-530, so the client reports it when it matches but does not require it.
BANNER_RE = re.compile(r"SYSTEM O\.K\. \((?P<name>.*?) Boot loader V(?P<version>[0-9.]+)\)")
#: Width of the optional trailing ByteSum byte (e-manual RoboPlus Terminal page). Whether the CM-530
#: bootloader wants it is UNCONFIRMED; Daniil's working loader sends none, so it is off by default.
BYTESUM_MASK = 0xFF

# --- Timeouts (each bounds one wait; named so that a failure can say which wait ran out) ------------
#: How long ``enter`` spams '#' waiting for the bootloader: the user must power-cycle or reset the
#: board within it. Daniil's loader waits 10 s.
ENTER_TIMEOUT_S = 10.0
#: Interval between '#' characters. Daniil's loader sends one per millisecond; the length of the
#: bootloader's window after reset is unknown, so we stay as dense as it.
ENTER_CHAR_INTERVAL_S = 0.001
#: The banner is taken as complete once the line has been silent this long. Daniil's loader waits
#: for a single empty 1 ms poll; USB-serial adapters deliver in bursts, so we allow more.
BANNER_QUIET_S = 0.1
#: Bound on reading the banner, so that a board that never stops talking cannot hang the entry.
BANNER_MAX_S = 2.0
#: From the load command to "Ready..". The bootloader answers at once; Daniil's loader allows 10 s
#: for the whole entry, we allow a few seconds for this step alone.
READY_TIMEOUT_S = 3.0
#: After the last image byte has been transmitted, how long we wait for "Checksum:". The bootloader
#: ends the transfer when the line goes idle (ASSUMED: there is no length field in the protocol);
#: Daniil's loader allows 5 s for the whole load.
CHECKSUM_TIMEOUT_S = 5.0
#: After "Checksum:", the value is taken as complete at the end of its line or after this silence.
CHECKSUM_LINE_QUIET_S = 0.2
#: Bound on reading the rest of the checksum line.
CHECKSUM_LINE_MAX_S = 1.0
#: Polling granularity of reads: the serial read timeout used by every wait.
READ_POLL_S = 0.01
#: Bound on one write call, so that a stalled adapter cannot hang the flasher forever.
WRITE_TIMEOUT_S = 10.0
#: Image bytes per write call: small enough for a fluent progress display, large enough to keep
#: the line busy so that the bootloader never sees an idle gap mid-image.
LOAD_CHUNK_BYTES = 256
#: One start bit, eight data bits, one stop bit: the bits a UART sends per byte at 8N1.
UART_BITS_PER_BYTE = 10
