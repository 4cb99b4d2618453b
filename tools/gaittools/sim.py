"""The virtual robot of ``gaittool sim``: programs of the host build, the controller's PC link on a
pseudo-terminal.

Two robots: the firmware core on the POSIX board (gaitfw-posix) with the simulated AX-12A bus
(gait-simbus), or, with physics, ``gaitc twin`` (Bullet, servos, gyro and the firmware in real time). Either
way the PC link is a pseudo-terminal whose slave path any client (gaittool, an unmodified DynamixelSDK
script) opens as it would the CM-530's USB serial port.
"""

from __future__ import annotations

import os
import select
import subprocess
import tty
from pathlib import Path
from typing import Optional, Sequence

from . import project
from .errors import GaitToolError

#: Bound on a program printing its pseudo-terminal path.
STARTUP_S = 20.0
SHUTDOWN_S = 10.0
#: The table tools/run demo compiles, the default of ``sim``.
DEFAULT_TABLE = project.HOST_BUILD / "gaits" / "builtin.gtbl"


def _first_line(process: subprocess.Popen[str], name: str) -> str:
    assert process.stdout is not None
    ready, _, _ = select.select([process.stdout], [], [], STARTUP_S)
    line = process.stdout.readline().strip() if ready else ""
    if not line.startswith("/dev/"):
        process.kill()
        _, err = process.communicate()
        raise GaitToolError(f"{name} did not start ({(err or '').strip() or 'no pseudo-terminal path'}); "
                            f"run it by hand to see why")
    return line


class VirtualRobot:
    """Starts the programs, exposes ``port`` (the PC link's path), and stops them on ``close``."""

    def __init__(self, table: Path, physics: bool = False, build_dir: Optional[Path] = None,
                 twin_args: Sequence[str] = ()) -> None:
        if not table.is_file():
            raise GaitToolError(f"{table}: no such table; compile one (tools/run demo writes "
                                f"{DEFAULT_TABLE}) or give --table")
        self.processes: list[tuple[str, subprocess.Popen[str]]] = []
        self._fds: list[int] = []
        self.port = ""
        try:
            if physics:
                self._start_twin(table, build_dir, twin_args)
            else:
                self._start_posix(table, build_dir)
        except BaseException:
            self.close()
            raise

    def _spawn(self, name: str, args: list[str], **kwargs: object) -> subprocess.Popen[str]:
        process = subprocess.Popen(args, text=True, **kwargs)  # type: ignore[call-overload]
        self.processes.append((name, process))
        return process

    def _start_twin(self, table: Path, build_dir: Optional[Path], twin_args: Sequence[str]) -> None:
        gaitc = project.program("gaitc", build_dir=build_dir)
        twin = self._spawn("gaitc twin", [str(gaitc), "twin", str(table), *twin_args],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        self.port = _first_line(twin, "gaitc twin")

    def _start_posix(self, table: Path, build_dir: Optional[Path]) -> None:
        simbus = project.program("gait-simbus", build_dir=build_dir)
        firmware = project.program("gaitfw-posix", build_dir=build_dir)
        bus = self._spawn("gait-simbus", [str(simbus)], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        bus_path = _first_line(bus, "gait-simbus")
        master, slave = os.openpty()
        self._fds += [master, slave]
        tty.setraw(slave)  # no echo or line discipline, even before a client opens it
        # The slave stays open here, so the firmware's side never sees a hang-up between clients.
        self._spawn("gaitfw-posix",
                    [str(firmware), "--table", str(table), "--dxl", bus_path, "--pc-fd", str(master),
                     "--realtime", "--no-autostart", "--servo-poll", "--quiet"],
                    pass_fds=(master,))
        self.port = os.ttyname(slave)

    def exited(self) -> Optional[str]:
        """The name and exit code of a program that has stopped, or None while all run."""
        for name, process in self.processes:
            if process.poll() is not None:
                return f"{name} exited with code {process.returncode}"
        return None

    def close(self) -> str:
        """Stop the programs (SIGTERM, then SIGKILL); return what they printed on exit (the twin's
        summary)."""
        output = []
        for name, process in reversed(self.processes):
            if process.poll() is None:
                process.terminate()
            try:
                out, _ = process.communicate(timeout=SHUTDOWN_S)
            except subprocess.TimeoutExpired:
                process.kill()
                out, _ = process.communicate()
            if out:
                output.append(out.strip())
        self.processes.clear()
        for fd in self._fds:
            os.close(fd)
        self._fds.clear()
        return "\n".join(output)

    def __enter__(self) -> "VirtualRobot":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
