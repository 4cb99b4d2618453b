"""Client of the CM-530's ROBOTIS bootloader: put a raw application image into flash and run it.

The bootloader speaks plain text at 57600 8N1 and has "no data transmission protocol" (ROBOTIS): the
image goes over the line as raw bytes and ends when the line goes quiet. The sequence below is the one
of the working Daniil-Budnik CM-530 loader (../shared/reference/cm530-and-dynamixel.md §2):

1. ``enter``: send '#' continuously while the user resets the board, until the bootloader's banner has
   arrived and the line has gone quiet;
2. ``load``: send ``\\nL\\n``, wait for ``Ready..``, stream the .bin, wait for ``Checksum:``;
3. ``go``: send ``\\nGO\\n``.

Confirmed by that loader: the baud rate, the three commands and the two tokens. UNCONFIRMED, and
therefore never required: the banner's wording, the form of the number after ``Checksum:`` (we read it
as hexadecimal, a byte sum truncated to as many hex digits as are printed), and the optional trailing
ByteSum byte (off by default, as in that loader).

Layers (STYLE.md §3): ``BootloaderLink`` is the wire; constants are in ``cm530``; ``enter``, ``load``,
``go`` and ``flash`` are the typed commands, taking the link first; ``cli`` draws progress and maps
errors to exit codes. Nothing here prints: progress and notes go to callbacks.
"""

from __future__ import annotations

import re
import struct
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Optional, Protocol

import serial

from . import cm530
from .errors import GaitToolError

#: ``progress(bytes_sent, bytes_total)``, called after every chunk of the image.
ProgressFn = Callable[[int, int], None]
#: ``log(text)``, for notes worth showing to the user (banner seen, checksum not verifiable, ...).
LogFn = Callable[[str], None]

#: How many characters of the board's last output an error message quotes, so it stays one line.
_QUOTE_CHARS = 60
#: The number after "Checksum:", optionally 0x-prefixed: a whole word of up to 8 hex digits (a 32-bit
#: sum at most), so that a word such as "Done" is not read as the hex digit D.
_CHECKSUM_VALUE_RE = re.compile(r"Checksum:\s*(?:0[xX])?(?P<value>[0-9A-Fa-f]{1,8})(?![0-9A-Za-z_])")
_HEX_DIGIT_BITS = 4


class SerialLike(Protocol):
    """What the link needs from a port: satisfied by ``serial.Serial`` and pyserial URL handlers."""

    in_waiting: int

    def read(self, size: int = 1) -> bytes: ...
    def write(self, data: bytes) -> Optional[int]: ...
    def flush(self) -> None: ...
    def reset_input_buffer(self) -> None: ...
    def close(self) -> None: ...


# ---------------------------------------------------------------------------------------------------
# Layer 1: the wire
# ---------------------------------------------------------------------------------------------------


class BootloaderLink:
    """Bytes out, text tokens in, on one serial port, with every wait bounded.

    Received bytes are kept until a wait consumes them, so that text arriving in several reads (or
    together with the next message) is never lost between two waits. Bytes are decoded as Latin-1,
    which maps every byte to one character, so a stray binary byte cannot break a token search.
    """

    def __init__(self, port: SerialLike, name: str) -> None:
        """Wrap an open ``port``; ``name`` (device path or URL) is what error messages call it."""
        self.port = port
        self.name = name
        self._rx = bytearray()

    def close(self) -> None:
        """Close the port."""
        self.port.close()

    def __enter__(self) -> "BootloaderLink":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def write(self, data: bytes) -> None:
        """Send ``data``; a write that does not complete within ``WRITE_TIMEOUT_S`` raises."""
        try:
            self.port.write(data)
        except serial.SerialTimeoutException as exc:
            raise GaitToolError(
                f"{self.name}: writing to the port timed out after {cm530.WRITE_TIMEOUT_S:.0f} s; "
                "unplug and replug the USB-serial cable, then run the command again"
            ) from exc

    def flush(self) -> None:
        """Wait until the operating system has handed every written byte to the port."""
        self.port.flush()

    def discard_input(self) -> None:
        """Drop everything received so far, buffered here or in the driver."""
        self._rx.clear()
        self.port.reset_input_buffer()

    def has_input(self) -> bool:
        """True when bytes are waiting, buffered here or in the driver; never blocks."""
        return bool(self._rx) or self.port.in_waiting > 0

    def poll(self) -> bytes:
        """Append whatever has arrived, waiting at most one read timeout; return the new bytes."""
        waiting = self.port.in_waiting
        data = self.port.read(waiting if waiting > 0 else 1)
        self._rx += data
        return data

    def received_text(self) -> str:
        """The unconsumed input as text (for error messages and reports)."""
        return self._rx.decode("latin-1")

    def take(self, count: Optional[int] = None) -> str:
        """Consume and return the first ``count`` buffered characters (all when None)."""
        count = len(self._rx) if count is None else count
        text = bytes(self._rx[:count]).decode("latin-1")
        del self._rx[:count]
        return text

    def wait_for(self, token: str, timeout_s: float, what: str, next_step: str) -> str:
        """Consume input up to and including ``token``; return that text.

        ``what`` names the step ("answer to the load command"), ``next_step`` what the user should do,
        so that a timeout produces a complete one-line error.
        """
        needle = token.encode("latin-1")
        deadline = time.monotonic() + timeout_s
        while True:
            found = self._rx.find(needle)
            if found >= 0:
                return self.take(found + len(needle))
            if time.monotonic() >= deadline:
                raise GaitToolError(
                    f"{self.name}: no {what} ({token!r}) within {timeout_s:.1f} s "
                    f"(the board said {self._quote()}); {next_step}"
                )
            self.poll()

    def read_until_quiet(self, quiet_s: float, limit_s: float, stop_at: Optional[bytes] = None) -> str:
        """Consume input until the line has been silent for ``quiet_s`` (or ``stop_at`` arrived).

        ``limit_s`` bounds the whole call, so that a board that never stops talking cannot hang it.
        """
        start = time.monotonic()
        last_rx = start
        while True:
            now = time.monotonic()
            if stop_at is not None and stop_at in self._rx:
                break
            if now - last_rx >= quiet_s or now - start >= limit_s:
                break
            if self.poll():
                last_rx = time.monotonic()
        return self.take()

    def _quote(self) -> str:
        text = self.received_text()
        if not text:
            return "nothing"
        return repr(text[-_QUOTE_CHARS:])


def open_link(port: str, baud: int = cm530.BOOTLOADER_BAUD) -> BootloaderLink:
    """Open ``port`` (a device path such as /dev/ttyUSB0, or a pyserial URL) at 8N1 for the bootloader.

    pySerial's ``SerialException`` (missing device, no permission, busy) is left to the caller: the
    command line maps it to a hint about cables and drivers.
    """
    ser = serial.serial_for_url(
        port,
        baudrate=baud,
        bytesize=serial.EIGHTBITS,
        parity=serial.PARITY_NONE,
        stopbits=serial.STOPBITS_ONE,
        timeout=cm530.READ_POLL_S,
        write_timeout=cm530.WRITE_TIMEOUT_S,
    )
    return BootloaderLink(ser, port)


# ---------------------------------------------------------------------------------------------------
# The image: refuse anything that is not a plausible CM-530 application
# ---------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class AppImage:
    """A raw application image that passed ``check_app_image``."""

    name: str
    data: bytes
    initial_sp: int
    reset_vector: int

    @property
    def byte_sum(self) -> int:
        """Plain sum of all bytes: what a byte-sum checksum of the transfer is taken from."""
        return sum(self.data)


def check_app_image(data: bytes, name: str) -> AppImage:
    """Check that ``data`` looks like an STM32F103 application linked for the CM-530 bootloader.

    Why: the bootloader writes whatever it receives to 0x08003000, and a wrong file (an .elf, a .hex,
    a gait table, an image linked for 0x08000000) leaves a board that no longer boots an application
    until it is re-flashed. The vector table at offset 0 tells them apart: entry 0, the initial stack
    pointer, must lie in SRAM (the top of SRAM, 0x20010000, included, since that is the usual _estack);
    entry 1, the reset handler, must be a Thumb address (odd) inside the application flash and inside
    the image itself.
    """
    def refuse(problem: str, next_step: str) -> GaitToolError:
        return GaitToolError(f"{name}: {problem}; {next_step}")

    bin_hint = "flash the .bin the firmware build writes, linked for the bootloader at 0x08003000"
    if not data:
        raise refuse("empty file, not a CM-530 application image", bin_hint)
    if data.startswith(cm530.INTEL_HEX_START):
        raise refuse("looks like an Intel HEX file, but the bootloader takes the raw image", bin_hint)
    if data.startswith(cm530.ELF_MAGIC):
        raise refuse("is an ELF file, but the bootloader takes the raw image", bin_hint)
    table_bytes = (cm530.VECTOR_RESET + 1) * cm530.VECTOR_BYTES
    if len(data) < table_bytes:
        raise refuse(f"{len(data)} bytes are too short to hold a vector table", bin_hint)
    if len(data) > cm530.APP_MAX_BYTES:
        raise refuse(
            f"{len(data)} bytes do not fit the {cm530.APP_MAX_BYTES} bytes of application flash "
            f"from {cm530.APP_BASE:#010x}", bin_hint)
    initial_sp, reset_vector = struct.unpack_from("<II", data, 0)
    if not cm530.SRAM_BASE < initial_sp <= cm530.SRAM_END:
        raise refuse(
            f"not a CM-530 application image: initial stack pointer {initial_sp:#010x} at offset 0 is "
            f"outside SRAM {cm530.SRAM_BASE:#010x}..{cm530.SRAM_END:#010x}", bin_hint)
    if not reset_vector & cm530.THUMB_BIT:
        raise refuse(
            f"not a CM-530 application image: reset vector {reset_vector:#010x} at offset 4 is even, "
            "not a Thumb address", bin_hint)
    reset_address = reset_vector & ~cm530.THUMB_BIT
    if not cm530.APP_BASE <= reset_address < cm530.FLASH_END:
        raise refuse(
            f"not a CM-530 application image: reset vector {reset_vector:#010x} at offset 4 is outside "
            f"the application flash {cm530.APP_BASE:#010x}..{cm530.FLASH_END:#010x} (linked for "
            "0x08000000, without the bootloader?)", bin_hint)
    if reset_address - cm530.APP_BASE >= len(data):
        raise refuse(
            f"reset vector {reset_vector:#010x} points past the end of the {len(data)}-byte image, "
            "so the file is truncated", "rebuild the firmware and flash the new .bin")
    return AppImage(name=name, data=data, initial_sp=initial_sp, reset_vector=reset_vector)


def read_app_image(path: Path) -> AppImage:
    """Read ``path`` and check it with ``check_app_image``."""
    try:
        data = path.read_bytes()
    except FileNotFoundError as exc:
        raise GaitToolError(
            f"{path}: no such file; build the firmware (tools/run test) and give the path of its .bin"
        ) from exc
    except OSError as exc:
        raise GaitToolError(
            f"{path}: cannot read it ({exc.strerror}); check the path and its permissions") from exc
    return check_app_image(data, str(path))


# ---------------------------------------------------------------------------------------------------
# Layer 3: the commands
# ---------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class BootloaderInfo:
    """What ``enter`` heard from the board. ``name``/``version`` are None when the banner was not
    the expected (UNCONFIRMED) ``SYSTEM O.K. (<name> Boot loader V<version>)``."""

    banner: str
    name: Optional[str]
    version: Optional[str]


@dataclass(frozen=True)
class LoadResult:
    """Outcome of ``load``: bytes sent (ByteSum byte included), and the checksum check."""

    bytes_sent: int
    byte_sum: int
    reported_checksum: Optional[str]
    checksum_verified: bool


def parse_checksum(text: str) -> Optional[tuple[int, int]]:
    """Read the number after ``Checksum:`` as ``(value, hex digits)``, or None when there is none.

    UNCONFIRMED format: no source shows what the CM-530 bootloader prints there. We accept an optional
    ``0x`` and 1..8 hexadecimal digits, and compare them with the byte sum truncated to that many hex
    digits (two digits: the low byte). Anything else yields None, and the caller reports the checksum
    as not verified instead of guessing.
    """
    match = _CHECKSUM_VALUE_RE.search(text)
    if match is None:
        return None
    digits = match.group("value")
    return int(digits, 16), len(digits)


def checksum_matches(reported: tuple[int, int], byte_sums: list[int]) -> bool:
    """True when the reported value equals one of ``byte_sums`` truncated to the printed width."""
    value, digits = reported
    modulus = 1 << (_HEX_DIGIT_BITS * digits)
    return any(value == total % modulus for total in byte_sums)


def enter(link: BootloaderLink, timeout_s: float = cm530.ENTER_TIMEOUT_S,
          log: Optional[LogFn] = None) -> BootloaderInfo:
    """Catch the bootloader while the board resets: send '#' until it answers, then await quiet.

    The user has to power-cycle or reset the CM-530 during ``timeout_s``; the bootloader only stays
    (instead of starting the application) when it sees '#' right after reset. The '#' stream stops
    at the first byte from the board, and the banner is complete once the line has been silent for
    ``BANNER_QUIET_S``; that is the moment Daniil's loader sends the load command.
    """
    link.discard_input()
    deadline = time.monotonic() + timeout_s
    while not link.has_input():
        if time.monotonic() >= deadline:
            raise GaitToolError(
                f"{link.name}: no answer from the CM-530 bootloader within {timeout_s:g} s; "
                "power-cycle or press reset on the CM-530 while the command waits (run it again), "
                "and check that this is the CM-530's port"
            )
        link.write(cm530.ENTER_CHAR)
        time.sleep(cm530.ENTER_CHAR_INTERVAL_S)
    banner = link.read_until_quiet(cm530.BANNER_QUIET_S, limit_s=cm530.BANNER_MAX_S)
    match = cm530.BANNER_RE.search(banner)
    if match is None:
        if log:
            log(f"the board answered {banner.strip()[:_QUOTE_CHARS]!r}, not the expected banner; "
                "going on, as the reference loader does")
        return BootloaderInfo(banner=banner, name=None, version=None)
    if log:
        log(f"bootloader: {match.group(0)}")
    return BootloaderInfo(banner=banner, name=match.group("name"), version=match.group("version"))


def load(link: BootloaderLink, image: AppImage, *, progress: Optional[ProgressFn] = None,
         append_bytesum: bool = False, verify_checksum: bool = True,
         baud: int = cm530.BOOTLOADER_BAUD, log: Optional[LogFn] = None) -> LoadResult:
    """Send the load command, stream ``image`` and check the checksum the bootloader prints.

    Args:
        link: a link on which ``enter`` has succeeded.
        image: the checked application image.
        progress: called as ``progress(sent, total)`` after every chunk.
        append_bytesum: also send the low byte of the byte sum after the image (the e-manual's
            optional ByteSum; UNCONFIRMED for the CM-530, so off by default as in Daniil's loader).
        verify_checksum: raise when the printed checksum, once parsed, disagrees with the image.
            Turn it off only for a bootloader that prints some other kind of checksum.
        baud: the line's rate, used only to know how long the bytes take to leave the adapter.
    """
    link.discard_input()
    link.write(cm530.LOAD_COMMAND)
    link.wait_for(cm530.READY_TOKEN, cm530.READY_TIMEOUT_S, "answer to the load command",
                  "reset the board and run flash again")
    payload = image.data
    if append_bytesum:
        payload = payload + bytes([image.byte_sum & cm530.BYTESUM_MASK])
    total = len(payload)
    for offset in range(0, total, cm530.LOAD_CHUNK_BYTES):
        link.write(payload[offset:offset + cm530.LOAD_CHUNK_BYTES])
        if progress:
            progress(min(offset + cm530.LOAD_CHUNK_BYTES, total), total)
    # write() returns once the driver holds the bytes; at 57600 baud they need seconds to leave.
    transmit_s = total * cm530.UART_BITS_PER_BYTE / baud
    link.wait_for(cm530.CHECKSUM_TOKEN, cm530.CHECKSUM_TIMEOUT_S + transmit_s,
                  "end-of-transfer report from the bootloader",
                  "check the cable, reset the board and run flash again")
    rest = link.read_until_quiet(cm530.CHECKSUM_LINE_QUIET_S, limit_s=cm530.CHECKSUM_LINE_MAX_S,
                                 stop_at=b"\n")
    report = f"{cm530.CHECKSUM_TOKEN}{rest}"
    parsed = parse_checksum(report)
    # With a ByteSum byte the bootloader may have summed it as data or treated it as a trailer.
    sums = [image.byte_sum, sum(payload)]
    printed = report.strip()
    if parsed is None:
        if log:
            log(f"the bootloader printed {printed[:_QUOTE_CHARS]!r}; no checksum to verify in it")
        return LoadResult(total, image.byte_sum, printed, checksum_verified=False)
    matches = checksum_matches(parsed, sums)
    if not matches and verify_checksum:
        digits = parsed[1]
        expected = image.byte_sum % (1 << (_HEX_DIGIT_BITS * digits))
        raise GaitToolError(
            f"{link.name}: the bootloader reported {printed!r} but {image.name} sums to "
            f"{expected:0{digits}X} (in {digits} hex digits), so the transfer was corrupted and "
            "the program was not started; check the cable and flash again (or pass "
            "--no-verify-checksum if your bootloader prints another kind of checksum)"
        )
    return LoadResult(total, image.byte_sum, printed, checksum_verified=matches)


def go(link: BootloaderLink) -> None:
    """Tell the bootloader to start the loaded application."""
    link.write(cm530.GO_COMMAND)
    link.flush()


def flash(link: BootloaderLink, image: AppImage, *, enter_timeout_s: float = cm530.ENTER_TIMEOUT_S,
          progress: Optional[ProgressFn] = None, append_bytesum: bool = False,
          verify_checksum: bool = True, start: bool = True,
          log: Optional[LogFn] = None) -> LoadResult:
    """The whole sequence: ``enter``, ``load`` and (unless ``start`` is False) ``go``."""
    enter(link, enter_timeout_s, log=log)
    result = load(link, image, progress=progress, append_bytesum=append_bytesum,
                  verify_checksum=verify_checksum, log=log)
    if start:
        go(link)
    return result
