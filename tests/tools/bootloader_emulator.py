"""An emulator of the CM-530's ROBOTIS bootloader on a pseudo-terminal, for the flasher's tests.

It models the sequence documented in ../shared/reference/cm530-and-dynamixel.md §2, as far as it is
known, and records what it receives so that a test can compare the image byte for byte:

- At "power-on" (``reset_delay_s`` after ``start``, standing in for the user pressing reset while the
  flasher waits) the bootloader looks for a '#' during ``hash_window_s``. With one, it prints the
  banner; without, it "starts the application" and ignores the line from then on. Before the reset the
  application runs and ignores the line too.
- At the prompt, input is split into lines at CR/LF. '#' characters are dropped, so the '#'s still in
  flight after the banner cannot turn "L" into "###L". ``L``/``LOAD`` answers ``Ready..``; ``GO``
  records the start and ends the bootloader; anything else is recorded and ignored.
- After ``Ready..`` every byte is image data; the image ends when the line has been idle for
  ``idle_s``. The bootloader then prints ``Checksum: XX``, the low byte of the byte sum in hex.

ASSUMED (not confirmed by any source): the exact banner text (taken from an older Python flasher), the
'#' window, that the bootloader echoes nothing and shows no prompt, that an idle line ends the image,
and the form of the checksum line. Confirmed: 57600 8N1, '#' to enter, "\\nL\\n" → "Ready..", raw .bin,
"Checksum:" after the transfer, "\\nGO\\n" (the Daniil-Budnik loader works against the real board so).
The emulator ignores the pty's baud rate: bytes arrive as fast as the client writes them.
"""

from __future__ import annotations

import enum
import os
import select
import threading
import time
import tty
from typing import Callable, Optional

DEFAULT_BANNER = "SYSTEM O.K. (CM-530 Boot loader V1.00)"
#: Time without a byte after which the emulated bootloader takes the image as complete (ASSUMED).
DEFAULT_IDLE_S = 0.5
#: How long after reset the emulated bootloader looks for '#' before starting the application.
DEFAULT_HASH_WINDOW_S = 1.0
_POLL_S = 0.01
_READ_BYTES = 4096
_LINE_ENDS = b"\r\n"
BYTE_MASK = 0xFF


def default_checksum_line(image: bytes) -> str:
    """``Checksum: XX``: the low byte of the byte sum, two upper-case hex digits (ASSUMED form)."""
    return f"Checksum: {sum(image) & BYTE_MASK:02X}"


class State(enum.Enum):
    """Where the emulated board is."""

    APPLICATION_BEFORE_RESET = "app running, waiting for the user's reset"
    RESET_WINDOW = "just reset, looking for '#'"
    PROMPT = "bootloader, reading command lines"
    LOAD_WAIT = "sent Ready.., waiting for the first image byte"
    LOADING = "receiving the image"
    APPLICATION = "application started (by GO or for want of '#')"


class BootloaderEmulator:
    """A CM-530 bootloader on the master side of a pty; clients open ``self.port``.

    Use as a context manager. ``images`` holds every image received, ``commands`` every command line
    other than L/GO, and ``go_received`` is set when GO arrives.
    """

    def __init__(self, *, banner: str = DEFAULT_BANNER, reset_delay_s: float = 0.0,
                 hash_window_s: float = DEFAULT_HASH_WINDOW_S, idle_s: float = DEFAULT_IDLE_S,
                 checksum_line: Callable[[bytes], str] = default_checksum_line,
                 answer_load: bool = True, silent: bool = False) -> None:
        """``silent`` models a board that never answers (wrong port, board off); ``answer_load``
        False a bootloader that ignores the load command; ``checksum_line`` lets a test print a wrong
        or differently formatted checksum."""
        self.banner = banner
        self.reset_delay_s = reset_delay_s
        self.hash_window_s = hash_window_s
        self.idle_s = idle_s
        self.checksum_line = checksum_line
        self.answer_load = answer_load
        self.silent = silent
        self.images: list[bytes] = []
        self.commands: list[str] = []
        self.hashes_seen = 0
        self.go_received = threading.Event()
        self.state = State.APPLICATION_BEFORE_RESET
        self._master: Optional[int] = None
        self._slave: Optional[int] = None
        self.port = ""
        self._thread: Optional[threading.Thread] = None
        self._stop = threading.Event()
        self._line = bytearray()
        self._image = bytearray()
        self._last_rx = 0.0
        self._state_since = 0.0

    # --- lifecycle ----------------------------------------------------------------------------------

    def start(self) -> "BootloaderEmulator":
        """Open the pty and run the board in a thread."""
        self._master, self._slave = os.openpty()
        # Raw at once: a cooked pty would echo our own output back to us and translate newlines.
        tty.setraw(self._slave)
        self.port = os.ttyname(self._slave)
        self._state_since = time.monotonic()
        self._thread = threading.Thread(target=self._run, name="cm530-bootloader", daemon=True)
        self._thread.start()
        return self

    def stop(self) -> None:
        """Stop the thread and close the pty."""
        self._stop.set()
        if self._thread:
            self._thread.join()
        for fd in (self._master, self._slave):
            if fd is not None:
                os.close(fd)
        self._master = self._slave = None

    def __enter__(self) -> "BootloaderEmulator":
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()

    @property
    def image(self) -> Optional[bytes]:
        """The last image received, or None."""
        return self.images[-1] if self.images else None

    # --- the board ----------------------------------------------------------------------------------

    def _run(self) -> None:
        assert self._master is not None
        while not self._stop.is_set():
            readable, _, _ = select.select([self._master], [], [], _POLL_S)
            data = b""
            if readable:
                try:
                    data = os.read(self._master, _READ_BYTES)
                except OSError:  # the client closed its side; wait for the next one
                    data = b""
                if data:
                    self._last_rx = time.monotonic()
            self._step(data, time.monotonic())

    def _enter(self, state: State, now: float) -> None:
        self.state = state
        self._state_since = now

    def _say(self, text: str) -> None:
        assert self._master is not None
        os.write(self._master, f"\r\n{text}\r\n".encode("ascii"))

    def _step(self, data: bytes, now: float) -> None:
        self.hashes_seen += data.count(b"#")
        if self.silent:
            return
        state = self.state
        if state is State.APPLICATION_BEFORE_RESET:
            if now - self._state_since >= self.reset_delay_s:
                self._enter(State.RESET_WINDOW, now)
        elif state is State.RESET_WINDOW:
            if b"#" in data:
                self._say(self.banner)
                self._line.clear()
                self._enter(State.PROMPT, now)
            elif now - self._state_since >= self.hash_window_s:
                self._enter(State.APPLICATION, now)
        elif state is State.PROMPT:
            self._read_commands(data, now)
        elif state is State.LOAD_WAIT:
            if data:
                self._image += data
                self._enter(State.LOADING, now)
        elif state is State.LOADING:
            self._image += data
            if not data and now - self._last_rx >= self.idle_s:
                image = bytes(self._image)
                self.images.append(image)
                self._image.clear()
                self._say(self.checksum_line(image))
                self._line.clear()
                self._enter(State.PROMPT, now)

    def _read_commands(self, data: bytes, now: float) -> None:
        for position, byte in enumerate(data):
            char = bytes([byte])
            if char == b"#":
                continue
            if char not in _LINE_ENDS:
                self._line += char
                continue
            command = self._line.decode("latin-1").strip().upper()
            self._line.clear()
            if not command:
                continue
            if command in ("L", "LOAD"):
                if not self.answer_load:
                    self.commands.append(command)
                    continue
                self._say("Ready..")
                self._image.clear()
                rest = data[position + 1:]
                # Bytes after the command line in the same read already belong to the image.
                self._enter(State.LOADING if rest else State.LOAD_WAIT, now)
                self._image += rest
                return
            if command == "GO":
                self.go_received.set()
                self._enter(State.APPLICATION, now)
                return
            self.commands.append(command)
