"""Thin helpers over the real ROBOTIS ``dynamixel_sdk`` for the Bioloid's 18 AX-12A servos.

Why thin: Protocol 1.0 framing, checksums and timeouts are the SDK's job (and the firmware's controller
protocol is tested against that same SDK, issue 4), so nothing here builds or parses a packet. This
module only names the AX-12A control-table addresses, turns SDK result codes into ``GaitToolError``
messages and adds two things the SDK lacks: opening pyserial URLs (``socket://``), since
``PortHandler`` only opens device paths (../shared/reference/cm530-and-dynamixel.md §3.2), and a margin
on its reply timeouts for slow adapters and virtual robots.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, Mapping, Optional

import serial
from dynamixel_sdk import (COMM_SUCCESS, DXL_HIBYTE, DXL_LOBYTE, DXL_MAKEWORD, GroupSyncWrite,
                           PacketHandler, PortHandler)

from .errors import GaitToolError

PROTOCOL_VERSION = 1.0
#: The AX-12A default (control table address 4, value 1 = 1 Mbps).
DEFAULT_BAUD = 1_000_000
#: Bioloid Premium convention: servos 1..18 (1..6 arms, 7..18 legs).
BIOLOID_IDS = range(1, 19)
#: Model number the AX-12A reports at address 0.
AX12A_MODEL_NUMBER = 12

# AX-12A control table (§3.3, ROBOTIS e-manual ax-12a.md).
ADDR_GOAL_POSITION = 30
ADDR_PRESENT_POSITION = 36  # 2 bytes, 0..1023 over 300 degrees
ADDR_PRESENT_VOLTAGE = 42  # 1 byte, volts x 10
ADDR_PRESENT_TEMPERATURE = 43  # 1 byte, degrees Celsius
GOAL_POSITION_BYTES = 2
#: One READ covers Present Position .. Present Temperature (36..43), so a servo costs one transaction.
STATUS_READ_BYTES = ADDR_PRESENT_TEMPERATURE - ADDR_PRESENT_POSITION + 1
POSITION_MAX = 1023
#: The status packet's error bits (AX-12A e-manual, Status Packet), as a controller's fault log holds them.
STATUS_ERROR_BITS = {1 << 0: "input voltage", 1 << 1: "angle limit", 1 << 2: "overheating",
                     1 << 3: "range", 1 << 4: "checksum", 1 << 5: "overload", 1 << 6: "instruction"}
VOLTAGE_SCALE = 10.0  # Present Voltage is in units of 0.1 V
#: Highest unicast ID of Protocol 1.0 (0xFE is broadcast).
MAX_ID = 253
#: For the SDK's transmit time per byte at 8N1, in ms, which PortHandler derives from the baud rate.
_MS_PER_S = 1000.0
_UART_BITS_PER_BYTE = 10
#: Extra reply time on top of the SDK's own timeout: none by default, as the SDK's is right for a
#: USB2Dynamixel/U2D2 with its default latency timer.
DEFAULT_REPLY_MARGIN_MS = 0.0
#: PINGs per ID in a scan: a second try keeps one lost reply from reporting a present servo missing.
SCAN_ATTEMPTS = 2
_URL_MARK = "://"


@dataclass(frozen=True)
class ServoStatus:
    """Present position (servo units), input voltage (V) and temperature (deg C) of one servo.

    ``error`` is the status packet's error byte (bit 0 input voltage, 2 overheating, 5 overload, ...):
    the reply is valid even when it is set, and a monitor must keep showing it rather than stop.
    """

    dxl_id: int
    position: int
    voltage_v: float
    temperature_c: int
    error: int = 0


class _PortHandler(PortHandler):
    """The SDK's ``PortHandler`` plus two things it lacks.

    It opens pyserial URLs (the SDK calls ``serial.Serial`` directly), and it adds ``reply_margin_ms``
    to every reply timeout. The SDK assumes a 16 ms USB latency timer; adapters configured otherwise,
    and virtual robots on a pty in a busy process, answer later than that, and a late reply is
    indistinguishable from a missing servo.
    """

    reply_margin_ms: float = 0.0

    def setPacketTimeout(self, packet_length: int) -> None:  # noqa: N802 (the SDK's name)
        super().setPacketTimeout(packet_length)
        self.packet_timeout += self.reply_margin_ms

    def setupPort(self, cflag_baud: int) -> bool:  # noqa: N802 (the SDK's name)
        if self.port_name is None or _URL_MARK not in self.port_name:
            return super().setupPort(cflag_baud)
        if self.is_open:
            self.closePort()
        self.ser = serial.serial_for_url(self.port_name, baudrate=self.baudrate,
                                         bytesize=serial.EIGHTBITS, timeout=0)
        self.is_open = True
        self.ser.reset_input_buffer()
        self.tx_time_per_byte = _MS_PER_S / self.baudrate * _UART_BITS_PER_BYTE  # as PortHandler does
        return True


class Bus:
    """An open Dynamixel bus: the SDK's port and Protocol 1.0 packet handler, and the port's name."""

    def __init__(self, port: str, baud: int = DEFAULT_BAUD,
                 reply_margin_ms: float = DEFAULT_REPLY_MARGIN_MS) -> None:
        """Open ``port`` (device path or pyserial URL) at ``baud``; ``reply_margin_ms`` lengthens
        every reply timeout (see ``_PortHandler``).

        pySerial errors propagate (the CLI turns them into a cable/driver hint); a baud rate the SDK
        does not support becomes a ``GaitToolError``.
        """
        self.name = port
        self.port = _PortHandler(port)
        self.port.reply_margin_ms = reply_margin_ms
        self.packets = PacketHandler(PROTOCOL_VERSION)
        self.port.baudrate = baud
        if not self.port.setBaudRate(baud):
            raise GaitToolError(
                f"{port}: the Dynamixel SDK does not support {baud} baud; use a standard rate such "
                f"as {DEFAULT_BAUD} (the AX-12A default)")

    def close(self) -> None:
        """Close the port."""
        if self.port.is_open:
            self.port.closePort()

    def __enter__(self) -> "Bus":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def describe(self, comm_result: int, error: int = 0) -> str:
        """The SDK's text for a result code and a status packet's error byte."""
        text = self.packets.getTxRxResult(comm_result)
        if error:
            text += f", {self.packets.getRxPacketError(error)}"
        return text


def ping(bus: Bus, dxl_id: int) -> Optional[int]:
    """Return the model number of servo ``dxl_id``, or None when it does not answer."""
    model, comm_result, _error = bus.packets.ping(bus.port, dxl_id)
    return model if comm_result == COMM_SUCCESS else None


def scan(bus: Bus, ids: Iterable[int] = BIOLOID_IDS) -> dict[int, int]:
    """Ping every ID in ``ids`` (up to ``SCAN_ATTEMPTS`` times); return ``{id: model}`` of those
    that answered."""
    found: dict[int, int] = {}
    for dxl_id in ids:
        for _attempt in range(SCAN_ATTEMPTS):
            model = ping(bus, dxl_id)
            if model is not None:
                found[dxl_id] = model
                break
    return found


def read_status(bus: Bus, dxl_id: int) -> ServoStatus:
    """Read present position, voltage and temperature of one servo in a single READ."""
    data, comm_result, error = bus.packets.readTxRx(bus.port, dxl_id, ADDR_PRESENT_POSITION,
                                                    STATUS_READ_BYTES)
    if comm_result != COMM_SUCCESS or len(data) != STATUS_READ_BYTES:
        raise GaitToolError(
            f"{bus.name}: servo {dxl_id} did not report its status ({bus.describe(comm_result)}); "
            "check its cable and power, and run gaittool scan to see which servos answer")
    position = DXL_MAKEWORD(data[0], data[1])
    voltage = data[ADDR_PRESENT_VOLTAGE - ADDR_PRESENT_POSITION]
    temperature = data[ADDR_PRESENT_TEMPERATURE - ADDR_PRESENT_POSITION]
    return ServoStatus(dxl_id=dxl_id, position=position, voltage_v=voltage / VOLTAGE_SCALE,
                       temperature_c=temperature, error=error)


def sync_write_goal_positions(bus: Bus, goals: Mapping[int, int]) -> None:
    """Send the goal positions ``{id: servo units}`` to all servos in one SYNC_WRITE."""
    group = GroupSyncWrite(bus.port, bus.packets, ADDR_GOAL_POSITION, GOAL_POSITION_BYTES)
    for dxl_id, position in goals.items():
        if not 0 <= position <= POSITION_MAX:
            raise GaitToolError(
                f"goal position {position} for servo {dxl_id} is outside 0..{POSITION_MAX}; "
                "give positions in AX-12A servo units")
        group.addParam(dxl_id, [DXL_LOBYTE(position), DXL_HIBYTE(position)])
    comm_result = group.txPacket()
    if comm_result != COMM_SUCCESS:
        raise GaitToolError(
            f"{bus.name}: SYNC_WRITE of goal positions failed ({bus.describe(comm_result)}); "
            "check the port and run the command again")
