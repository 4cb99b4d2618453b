"""``gaittool``: flash the CM-530, inspect gait tables, find and watch the servos.

This is the only layer that prints, draws progress or chooses exit codes. Every failure the user can
fix ends as one line ``gaittool: error: <port or file>: <problem>; <next step>`` and exit code 2; a
pySerial failure gets a hint about cables, permissions and drivers, because that is where it comes
from. Any other exception is a bug in gaittool and keeps its traceback.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Optional, Sequence, TextIO

import serial

from . import bootloader, cm530, dxl, table
from .errors import GaitToolError

PROG = "gaittool"
EXIT_OK = 0
EXIT_ERROR = 2  # as argparse uses for usage errors: every user-fixable failure
EXIT_INTERRUPTED = 130  # the shell's convention for SIGINT
MONITOR_INTERVAL_S = 0.5
PERCENT = 100

SERIAL_HINT = ("this comes from pySerial, not from gaittool: check that the cable is plugged in and "
               "the board powered, the port name (ls /dev/ttyUSB* /dev/ttyACM*), your permission to use "
               "it (group dialout), that no other program holds it, and the USB-serial driver")


def _parse_ids(text: str) -> list[int]:
    """``"1,2,7-18"`` to ``[1, 2, 7, ..., 18]``: the servo IDs a command talks to."""
    ids: list[int] = []
    try:
        for part in text.split(","):
            low, _, high = part.partition("-")
            ids.extend(range(int(low), int(high or low) + 1))
    except ValueError as exc:
        raise argparse.ArgumentTypeError(f"{text!r} is not a list of IDs such as 1,2,7-18") from exc
    if not ids or any(not 0 <= i <= dxl.MAX_ID for i in ids):
        raise argparse.ArgumentTypeError(f"{text!r}: Dynamixel IDs are 0..{dxl.MAX_ID}")
    return ids


def _positive_float(text: str) -> float:
    value = float(text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"{text} is not a positive number")
    return value


def build_parser() -> argparse.ArgumentParser:
    """The argument parser, with --help on every subcommand."""
    parser = argparse.ArgumentParser(
        prog=PROG,
        description="Tools for the Bioloid gait project: flash the CM-530, inspect gait tables, "
                    "scan and monitor the AX-12A servos.")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser(
        "flash", help="write a firmware .bin to the CM-530 through its bootloader",
        description="Write FILE.bin to the CM-530 at 0x08003000 through the ROBOTIS bootloader "
                    f"({cm530.BOOTLOADER_BAUD} 8N1 on the controller's PC port), then start it. Run "
                    "the command, then power-cycle or reset the CM-530 while it waits.")
    p.add_argument("file", type=Path, metavar="FILE.bin", help="raw application image (not .hex or .elf)")
    p.add_argument("--port", required=True, help="serial device (/dev/ttyUSB0) or pyserial URL")
    p.add_argument("--wait", type=_positive_float, default=cm530.ENTER_TIMEOUT_S, metavar="SECONDS",
                   help="how long to wait for the board's reset (default %(default).0f s)")
    p.add_argument("--bytesum", action="store_true",
                   help="append the low byte of the byte sum after the image (RoboPlus Terminal's "
                        "optional ByteSum; UNCONFIRMED for the CM-530, off by default)")
    p.add_argument("--no-verify-checksum", dest="verify_checksum", action="store_false",
                   help="do not stop when the checksum the bootloader prints disagrees with the image")
    p.add_argument("--no-go", dest="go", action="store_false",
                   help="stay in the bootloader after loading instead of starting the program")
    p.set_defaults(func=cmd_flash)

    p = sub.add_parser(
        "table-info", help="show the header of a gait table and check its CRC",
        description="Show the header of a gait table (shared/TABLE_FORMAT.md) and check its CRC-32. "
                    "gaitc info validates the keyframes as well.")
    p.add_argument("file", type=Path, metavar="FILE", help="gait table written by gaitc compile")
    p.set_defaults(func=cmd_table_info)

    for name, func, text in (
            ("scan", cmd_scan, "list the servos that answer a PING"),
            ("monitor", cmd_monitor, "print position, voltage and temperature of the servos periodically")):
        p = sub.add_parser(
            name, help=text,
            description=f"{text[0].upper()}{text[1:]}, over a Dynamixel Protocol 1.0 bus adapter "
                        "(USB2Dynamixel, U2D2), using the ROBOTIS dynamixel-sdk.")
        p.add_argument("--port", required=True, help="serial device or pyserial URL of the bus adapter")
        p.add_argument("--baud", type=int, default=dxl.DEFAULT_BAUD,
                       help="bus baud rate (default %(default)d, the AX-12A default)")
        p.add_argument("--reply-margin-ms", type=float, default=dxl.DEFAULT_REPLY_MARGIN_MS,
                       metavar="MS", help="extra time to wait for each reply, for slow adapters or a "
                                          "virtual robot (default %(default)s)")
        p.add_argument("--ids", type=_parse_ids, metavar="LIST",
                       help="servo IDs, e.g. 1,2,7-18 (default: 1-18"
                            + (")" if name == "scan" else ", those that answer a scan)"))
        if name == "monitor":
            p.add_argument("--interval", type=_positive_float, default=MONITOR_INTERVAL_S,
                           metavar="SECONDS", help="time between readings (default %(default)s s)")
            p.add_argument("--count", type=int, default=0, metavar="N",
                           help="stop after N readings (default 0: until Ctrl-C)")
        p.set_defaults(func=func)
    return parser


def _note(text: str) -> None:
    print(f"{PROG}: {text}", file=sys.stderr)


class _ProgressLine:
    """Draws ``flash: sent/total bytes (p%)`` on one terminal line; silent when not a terminal."""

    def __init__(self, stream: TextIO) -> None:
        self.stream = stream
        self.enabled = stream.isatty()

    def __call__(self, sent: int, total: int) -> None:
        if self.enabled:
            self.stream.write(f"\rflash: {sent}/{total} bytes ({PERCENT * sent // total}%)")
            self.stream.flush()

    def done(self) -> None:
        if self.enabled:
            self.stream.write("\n")


def cmd_flash(args: argparse.Namespace) -> int:
    """``gaittool flash``: check the image, then enter, load and (unless --no-go) start."""
    image = bootloader.read_app_image(args.file)
    started = time.monotonic()
    with bootloader.open_link(args.port) as link:
        _note(f"waiting up to {args.wait:.0f} s for the CM-530 bootloader on {args.port}: "
              "power-cycle or press reset on the board now")
        bootloader.enter(link, args.wait, log=_note)
        progress = _ProgressLine(sys.stderr)
        try:
            result = bootloader.load(link, image, progress=progress, append_bytesum=args.bytesum,
                                     verify_checksum=args.verify_checksum, log=_note)
        finally:
            progress.done()
        if args.go:
            bootloader.go(link)
    checksum = "verified" if result.checksum_verified else "not verified"
    action = "started it" if args.go else "left the board in the bootloader"
    print(f"flash: wrote {result.bytes_sent} bytes of {args.file} to {args.port} in "
          f"{time.monotonic() - started:.1f} s, checksum {checksum} ({result.reported_checksum}); {action}")
    return EXIT_OK


def cmd_table_info(args: argparse.Namespace) -> int:
    """``gaittool table-info``: print the header fields of a table."""
    info = table.read_table_info(args.file)
    ids = " ".join(str(i) for i in info.dxl_ids)
    print(f"table:     {info.path}")
    print(f"name:      {info.name or '(none)'}")
    print(f"format:    v{info.format_version}, {info.total_bytes} bytes, CRC-32 {info.crc32:#010x} ok")
    print(f"joints:    {info.joint_count} (Dynamixel IDs {ids})")
    print(f"keyframes: {info.keyframe_count}, duration {info.duration_us / table.US_PER_S:.3f} s"
          f"{', looping' if info.loops else ''}")
    print(f"tick:      {info.tick_us} us ({info.tick_hz:.0f} Hz)")
    return EXIT_OK


def _open_bus(args: argparse.Namespace) -> dxl.Bus:
    return dxl.Bus(args.port, args.baud, args.reply_margin_ms)


def _no_servo_error(args: argparse.Namespace) -> GaitToolError:
    return GaitToolError(
        f"{args.port}: no servo answered at {args.baud} baud; check that the servos are powered (the "
        "battery or a 12 V supply, not USB alone), the bus cable, and --baud")


def cmd_scan(args: argparse.Namespace) -> int:
    """``gaittool scan``: ping the IDs and list who answered."""
    ids = args.ids or list(dxl.BIOLOID_IDS)
    with _open_bus(args) as bus:
        found = dxl.scan(bus, ids)
    if not found:
        raise _no_servo_error(args)
    for dxl_id, model in found.items():
        kind = "AX-12A" if model == dxl.AX12A_MODEL_NUMBER else f"model {model}"
        print(f"id {dxl_id:3d}: {kind}")
    missing = [i for i in ids if i not in found]
    summary = f"scan: {len(found)} of {len(ids)} servos answered on {args.port}"
    print(summary + (f"; missing: {' '.join(map(str, missing))}" if missing else ""))
    return EXIT_OK


def cmd_monitor(args: argparse.Namespace) -> int:
    """``gaittool monitor``: read every servo each --interval and print one row per servo."""
    with _open_bus(args) as bus:
        ids = args.ids or list(dxl.scan(bus))
        if not ids:
            raise _no_servo_error(args)
        print("time_s   id  position  voltage_V  temp_C  status")
        start = time.monotonic()
        reading = 0
        while args.count <= 0 or reading < args.count:
            now = time.monotonic() - start
            for dxl_id in ids:
                try:
                    s = dxl.read_status(bus, dxl_id)
                except GaitToolError:
                    print(f"{now:6.2f}  {dxl_id:3d}  {'-':>8}  {'-':>9}  {'-':>6}  no reply")
                    continue
                status = bus.packets.getRxPacketError(s.error) if s.error else "ok"
                print(f"{now:6.2f}  {dxl_id:3d}  {s.position:8d}  {s.voltage_v:9.1f}  "
                      f"{s.temperature_c:6d}  {status}")
            sys.stdout.flush()
            reading += 1
            if args.count <= 0 or reading < args.count:
                time.sleep(args.interval)
    return EXIT_OK


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run the command line; return the exit code (injectable ``argv`` for tests)."""
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except GaitToolError as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        return EXIT_ERROR
    except serial.SerialException as exc:
        port = getattr(args, "port", None)
        print(f"{PROG}: error: serial port {port}: {exc}; {SERIAL_HINT}", file=sys.stderr)
        return EXIT_ERROR
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
