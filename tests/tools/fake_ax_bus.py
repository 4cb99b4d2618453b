"""A minimal fake Dynamixel Protocol 1.0 bus of AX-12A servos on a pty, for the scan/monitor tests.

Why a fake here: ``gaittool scan`` and ``monitor`` use the real dynamixel-sdk, which needs something
that answers on a serial device. The project's full simulated bus (issue 2, item 10) is a C++ program
of another stage; this test double answers just what the tools send (PING, READ, SYNC_WRITE) from a
control table with the documented AX-12A addresses (../shared/reference/cm530-and-dynamixel.md §3),
so the Python tests do not depend on that build. It is deliberately not a servo model: no timing, no
error bits except those a test sets, no other instructions.
"""

from __future__ import annotations

import os
import select
import threading
import tty
from typing import Iterable, Optional

HEADER = b"\xff\xff"
INST_PING = 0x01
INST_READ = 0x02
INST_SYNC_WRITE = 0x83
BROADCAST_ID = 0xFE
CONTROL_TABLE_BYTES = 50
ADDR_MODEL = 0
ADDR_ID = 3
ADDR_GOAL_POSITION = 30
ADDR_PRESENT_POSITION = 36
ADDR_PRESENT_VOLTAGE = 42
ADDR_PRESENT_TEMPERATURE = 43
AX12A_MODEL = 12
CENTRE = 512
BYTE_MASK = 0xFF
_POLL_S = 0.01
_READ_BYTES = 4096
_LENGTH_INDEX = 3  # FF FF ID LEN ...: LEN counts the bytes after itself


def checksum(body: bytes) -> int:
    """Protocol 1.0 checksum over ID..last parameter."""
    return ~sum(body) & BYTE_MASK


class FakeAxBus:
    """AX-12A servos with the given IDs behind the master side of a pty; clients open ``port``."""

    def __init__(self, ids: Iterable[int], voltage_decivolts: int = 120, temperature_c: int = 35) -> None:
        self.tables: dict[int, bytearray] = {}
        for dxl_id in ids:
            table = bytearray(CONTROL_TABLE_BYTES)
            table[ADDR_MODEL] = AX12A_MODEL
            table[ADDR_ID] = dxl_id
            position = CENTRE + dxl_id  # distinct per servo, so a test can tell them apart
            table[ADDR_PRESENT_POSITION:ADDR_PRESENT_POSITION + 2] = position.to_bytes(2, "little")
            table[ADDR_PRESENT_VOLTAGE] = voltage_decivolts
            table[ADDR_PRESENT_TEMPERATURE] = temperature_c
            self.tables[dxl_id] = table
        self.error_bits: dict[int, int] = {}
        self.port = ""
        self._master: Optional[int] = None
        self._slave: Optional[int] = None
        self._rx = bytearray()
        self._stop = threading.Event()
        self._thread: Optional[threading.Thread] = None

    def __enter__(self) -> "FakeAxBus":
        self._master, self._slave = os.openpty()
        tty.setraw(self._slave)
        self.port = os.ttyname(self._slave)
        self._thread = threading.Thread(target=self._run, name="fake-ax-bus", daemon=True)
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        if self._thread:
            self._thread.join()
        for fd in (self._master, self._slave):
            if fd is not None:
                os.close(fd)

    def goal_position(self, dxl_id: int) -> int:
        """The Goal Position register of one servo."""
        return int.from_bytes(self.tables[dxl_id][ADDR_GOAL_POSITION:ADDR_GOAL_POSITION + 2], "little")

    def _run(self) -> None:
        assert self._master is not None
        while not self._stop.is_set():
            readable, _, _ = select.select([self._master], [], [], _POLL_S)
            if not readable:
                continue
            try:
                self._rx += os.read(self._master, _READ_BYTES)
            except OSError:
                continue
            self._parse()

    def _parse(self) -> None:
        while True:
            start = self._rx.find(HEADER)
            if start < 0:
                self._rx.clear()
                return
            del self._rx[:start]
            if len(self._rx) <= _LENGTH_INDEX:
                return
            end = _LENGTH_INDEX + 1 + self._rx[_LENGTH_INDEX]
            if len(self._rx) < end:
                return
            packet = bytes(self._rx[:end])
            del self._rx[:end]
            if checksum(packet[2:-1]) == packet[-1]:
                self._handle(packet[2], packet[4], packet[5:-1])

    def _reply(self, dxl_id: int, params: bytes = b"") -> None:
        assert self._master is not None
        body = bytes([dxl_id, len(params) + 2, self.error_bits.get(dxl_id, 0)]) + params
        os.write(self._master, HEADER + body + bytes([checksum(body)]))

    def _handle(self, dxl_id: int, instruction: int, params: bytes) -> None:
        if instruction == INST_SYNC_WRITE and dxl_id == BROADCAST_ID:
            address, size = params[0], params[1]
            for offset in range(2, len(params), size + 1):
                target = params[offset]
                if target in self.tables:
                    self.tables[target][address:address + size] = params[offset + 1:offset + 1 + size]
            return
        table = self.tables.get(dxl_id)
        if table is None:
            return  # an absent servo stays silent, so the SDK times out
        if instruction == INST_PING:
            self._reply(dxl_id)
        elif instruction == INST_READ:
            address, size = params[0], params[1]
            self._reply(dxl_id, bytes(table[address:address + size]))
