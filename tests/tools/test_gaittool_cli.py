"""tools/gaittool run as a user runs it: help, messages, exit codes, and the four subcommands."""

from __future__ import annotations

import subprocess
from pathlib import Path
from typing import Callable

import pytest
from bootloader_emulator import BootloaderEmulator
from conftest import SimulatedBus, make_app_image

from gaittools import cm530

Run = Callable[..., subprocess.CompletedProcess[str]]
EXIT_ERROR = 2
SUBCOMMANDS = ["flash", "table-info", "scan", "monitor"]
#: --wait for a board that will not answer: short, so the test is quick.
SHORT_WAIT = "0.3"
SERVO_IDS = [1, 2, 9]
#: gait-simbus answers in real time on a pseudo-terminal; give its replies slack under ctest -j.
REPLY_MARGIN = ["--reply-margin-ms", "200"]
#: Enough for the emulator thread to notice GO after the CLI has written it and exited.
GO_WAIT_S = 2.0


def _one_error_line(done: subprocess.CompletedProcess[str]) -> str:
    """The one error line of a failed run: the last line of stderr, after any progress notes."""
    assert done.returncode == EXIT_ERROR, done
    lines = done.stderr.splitlines()
    errors = [line for line in lines if line.startswith("gaittool: error: ")]
    assert len(errors) == 1 and lines[-1] == errors[0], done.stderr
    return errors[0]


@pytest.fixture
def app_bin(tmp_path: Path) -> Path:
    """A synthetic application image (valid vector table) written to a .bin file."""
    path = tmp_path / "app.bin"
    path.write_bytes(make_app_image())
    return path


@pytest.mark.parametrize("command", SUBCOMMANDS)
def test_every_subcommand_has_help(command: str, gaittool: Run) -> None:
    """--help works on every subcommand and exits 0."""
    done = gaittool(command, "--help")
    assert done.returncode == 0 and f"usage: gaittool {command}" in done.stdout


def test_gaittool_runs_from_any_directory(tmp_path: Path, gaittool: Run) -> None:
    """The wrapper finds the venv and the package whatever the working directory."""
    done = gaittool("--help", cwd=tmp_path)
    assert done.returncode == 0 and "flash" in done.stdout


def test_usage_error_exits_2(gaittool: Run) -> None:
    """A missing required option is an argparse usage error naming the option, exit 2."""
    done = gaittool("flash", "app.bin")
    assert done.returncode == EXIT_ERROR
    assert "gaittool flash: error:" in done.stderr and "--port" in done.stderr


def test_flash_through_the_emulator(app_bin: Path, gaittool: Run) -> None:
    """gaittool flash delivers the .bin byte for byte, verifies the checksum, sends GO, exits 0."""
    with BootloaderEmulator(reset_delay_s=0.2) as emu:
        done = gaittool("flash", str(app_bin), "--port", emu.port)
        assert done.returncode == 0, done.stderr
        assert emu.go_received.wait(GO_WAIT_S)
    assert emu.images == [app_bin.read_bytes()]
    assert "checksum verified" in done.stdout and f"{app_bin.stat().st_size} bytes" in done.stdout


def test_flash_no_go_stays_in_the_bootloader(app_bin: Path, gaittool: Run) -> None:
    """--no-go loads the image but does not start it."""
    with BootloaderEmulator() as emu:
        done = gaittool("flash", str(app_bin), "--port", emu.port, "--no-go")
        assert done.returncode == 0, done.stderr
        assert not emu.go_received.is_set()
    assert emu.image == app_bin.read_bytes()


def test_flash_refuses_a_bad_image_before_touching_the_port(tmp_path: Path, gaittool: Run) -> None:
    """An image linked for 0x08000000 is refused by file name, and not one byte reaches the board."""
    bad = tmp_path / "no-bootloader.bin"
    bad.write_bytes(make_app_image(reset_vector=cm530.FLASH_BASE + 0x201))
    with BootloaderEmulator() as emu:
        line = _one_error_line(gaittool("flash", str(bad), "--port", emu.port))
    assert line.startswith(f"gaittool: error: {bad}: not a CM-530 application image")
    assert "0x08003000" in line
    assert emu.hashes_seen == 0 and emu.images == []


def test_flash_missing_file(tmp_path: Path, gaittool: Run) -> None:
    """A missing .bin is named, with the next step, exit 2."""
    missing = tmp_path / "missing.bin"
    line = _one_error_line(gaittool("flash", str(missing), "--port", "/dev/null"))
    assert f"{missing}: no such file" in line and "build the firmware" in line


def test_flash_missing_port_gives_the_pyserial_hint(app_bin: Path, tmp_path: Path, gaittool: Run) -> None:
    """A port that cannot be opened names the port and points at cables, permissions and drivers."""
    port = str(tmp_path / "ttyUSB9")
    line = _one_error_line(gaittool("flash", str(app_bin), "--port", port))
    assert f"serial port {port}" in line and "pySerial" in line and "dialout" in line


def test_flash_silent_board_times_out(app_bin: Path, gaittool: Run) -> None:
    """A board that never answers '#' ends after --wait with a reset hint naming the port."""
    with BootloaderEmulator(silent=True) as emu:
        line = _one_error_line(gaittool("flash", str(app_bin), "--port", emu.port, "--wait", SHORT_WAIT))
    assert f"{emu.port}: no answer from the CM-530 bootloader" in line and "reset" in line


def test_flash_checksum_mismatch_exits_2(app_bin: Path, gaittool: Run) -> None:
    """A bootloader reporting another checksum makes flash fail with the override named, no GO."""
    wrong = (sum(app_bin.read_bytes()) + 1) & cm530.BYTESUM_MASK
    with BootloaderEmulator(checksum_line=lambda image: f"Checksum: {wrong:02X}") as emu:
        line = _one_error_line(gaittool("flash", str(app_bin), "--port", emu.port))
        assert not emu.go_received.is_set()
    assert "corrupted" in line and "--no-verify-checksum" in line


def test_scan_lists_the_servos_that_answer(gaittool: Run) -> None:
    """scan pings the IDs through the real dynamixel-sdk and lists present and missing ones."""
    with SimulatedBus(SERVO_IDS) as bus:
        done = gaittool("scan", "--port", bus.port, "--ids", "1-5", *REPLY_MARGIN)
    assert done.returncode == 0, done.stderr
    for dxl_id in SERVO_IDS[:2]:
        assert f"id {dxl_id:3d}: AX-12A" in done.stdout
    assert "id   9" not in done.stdout
    assert "2 of 5 servos answered" in done.stdout and "missing: 3 4 5" in done.stdout


def test_scan_without_servos_exits_2(gaittool: Run) -> None:
    """An empty bus is an error naming the port and what to check (power, cable, baud)."""
    with SimulatedBus([1], absent=[1]) as bus:
        line = _one_error_line(gaittool("scan", "--port", bus.port, "--ids", "1-3"))
    assert f"{bus.port}: no servo answered" in line and "--baud" in line


def test_monitor_prints_position_voltage_temperature(gaittool: Run) -> None:
    """monitor prints one row per servo per reading, with present position, voltage and temperature."""
    with SimulatedBus(SERVO_IDS, voltage_dv=118, temperature_c=41) as bus:
        done = gaittool("monitor", "--port", bus.port, "--ids", "1,9", "--count", "2",
                        "--interval", "0.05", *REPLY_MARGIN)
    assert done.returncode == 0, done.stderr
    rows = [line.split() for line in done.stdout.splitlines()[1:]]
    assert len(rows) == 4
    # A fresh simulated servo rests at the centre, 512.
    assert ["9", "512", "11.8", "41", "ok"] == rows[1][1:]


def test_monitor_reports_a_silent_servo_and_goes_on(gaittool: Run) -> None:
    """A servo that stops answering shows as 'no reply' while the others keep being monitored."""
    with SimulatedBus([1, 2], absent=[2]) as bus:
        done = gaittool("monitor", "--port", bus.port, "--ids", "1,2", "--count", "1", *REPLY_MARGIN)
    assert done.returncode == 0, done.stderr
    assert "no reply" in done.stdout.splitlines()[2] and "ok" in done.stdout.splitlines()[1]


def test_scan_finds_all_18_servos_of_the_simulated_robot(gaittool: Run) -> None:
    """On the project's simulated bus, scan finds the Bioloid's 18 AX-12As, IDs 1..18."""
    with SimulatedBus() as bus:
        done = gaittool("scan", "--port", bus.port, *REPLY_MARGIN)
    assert done.returncode == 0, done.stderr
    assert "18 of 18 servos answered" in done.stdout


def test_monitor_reads_the_simulated_robot(gaittool: Run) -> None:
    """On the simulated bus, monitor reads a position in 0..1023 and a plausible voltage per servo."""
    with SimulatedBus() as bus:
        done = gaittool("monitor", "--port", bus.port, "--ids", "7-8", "--count", "1", *REPLY_MARGIN)
    assert done.returncode == 0, done.stderr
    rows = [line.split() for line in done.stdout.splitlines()[1:]]
    assert [row[1] for row in rows] == ["7", "8"]
    assert all(0 <= int(row[2]) <= 1023 and float(row[3]) > 0 for row in rows)
