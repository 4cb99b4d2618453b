"""gait-simbus driven by the real DynamixelSDK (PyPI dynamixel-sdk) over its pseudo-terminal.

This is how the Python tools and the POSIX firmware meet the simulated bus: a program starts
gait-simbus, reads the terminal path from its first stdout line, and opens that path as a serial port.
ctest passes the program as the environment variable GAIT_SIMBUS.
"""

import os
import select
import subprocess
import time

import pytest
from dynamixel_sdk import COMM_RX_TIMEOUT, COMM_SUCCESS, GroupSyncWrite, PacketHandler, PortHandler
from dynamixel_sdk.protocol1_packet_handler import ERRBIT_RANGE

# AX-12A control table addresses and values, as in shared/include/gait/dxl.h.
ADDR_GOAL_POSITION = 30
ADDR_PRESENT_POSITION = 36
ADDR_MOVING = 46
GOAL_POSITION_BYTES = 2
AX12A_MODEL_NUMBER = 12
AX12A_POSITION_MAX = 1023
BIOLOID_IDS = range(1, 19)
MISSING_ID = 30

PROTOCOL_VERSION = 1.0
BAUD_RATE_BPS = 1_000_000
# Bounds for a loaded CI machine; a healthy exchange takes about a millisecond.
STARTUP_TIMEOUT_S = 10.0
SHUTDOWN_TIMEOUT_S = 5.0
# A full-speed move across the whole range takes under a second (59 rpm = 354 deg/s over 300 deg).
MOTION_TIMEOUT_S = 3.0
POLL_PERIOD_S = 0.02
EXIT_USAGE = 2


def simbus_program():
    program = os.environ.get("GAIT_SIMBUS")
    if not program:
        pytest.fail("GAIT_SIMBUS is not set: run this test through ctest, which passes the gait-simbus path")
    return program


def read_first_line(process, timeout_s):
    ready, _, _ = select.select([process.stdout], [], [], timeout_s)
    if not ready:
        process.kill()
        pytest.fail(f"gait-simbus printed no terminal path within {timeout_s} s")
    return process.stdout.readline().strip()


@pytest.fixture
def simbus(tmp_path):
    """A running gait-simbus with a traffic log; yields (terminal path, log path)."""
    log_path = tmp_path / "simbus.log"
    process = subprocess.Popen(
        [simbus_program(), "--log", str(log_path)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    path = read_first_line(process, STARTUP_TIMEOUT_S)
    try:
        yield path, log_path
    finally:
        process.terminate()
        try:
            assert process.wait(timeout=SHUTDOWN_TIMEOUT_S) == 0, "gait-simbus should exit 0 on SIGTERM"
        finally:
            if process.poll() is None:
                process.kill()
                process.wait()
            process.stdout.close()
            process.stderr.close()


@pytest.fixture
def sdk(simbus):
    """(PortHandler, PacketHandler) connected to the simulated bus."""
    path, _ = simbus
    port = PortHandler(path)
    assert port.openPort(), f"DynamixelSDK could not open {path}"
    assert port.setBaudRate(BAUD_RATE_BPS)
    try:
        yield port, PacketHandler(PROTOCOL_VERSION)
    finally:
        port.closePort()


# ping() sends PING then READs the model number: every Bioloid servo answers as an AX-12A.
def test_ping_reports_ax12a_model_number(sdk):
    port, packets = sdk
    for dxl_id in BIOLOID_IDS:
        model, result, error = packets.ping(port, dxl_id)
        assert (model, result, error) == (AX12A_MODEL_NUMBER, COMM_SUCCESS, 0), f"ID {dxl_id}"


# An ID that is not on the bus stays silent and the SDK reports a receive timeout.
def test_ping_of_a_missing_id_times_out(sdk):
    port, packets = sdk
    _, result, _ = packets.ping(port, MISSING_ID)
    assert result == COMM_RX_TIMEOUT


# A Goal Position written with write2ByteTxRx reads back with read2ByteTxRx.
def test_goal_position_write_then_read(sdk):
    port, packets = sdk
    goal = 700
    assert packets.write2ByteTxRx(port, 7, ADDR_GOAL_POSITION, goal) == (COMM_SUCCESS, 0)
    assert packets.read2ByteTxRx(port, 7, ADDR_GOAL_POSITION) == (goal, COMM_SUCCESS, 0)


# A Goal Position beyond 1023 comes back with the Range error bit and is not taken.
def test_out_of_range_goal_reports_range_error(sdk):
    port, packets = sdk
    result, error = packets.write2ByteTxRx(port, 3, ADDR_GOAL_POSITION, AX12A_POSITION_MAX + 1)
    assert result == COMM_SUCCESS
    assert error & ERRBIT_RANGE
    goal, _, _ = packets.read2ByteTxRx(port, 3, ADDR_GOAL_POSITION)
    assert goal != AX12A_POSITION_MAX + 1


# One GroupSyncWrite sets all 18 goals (the firmware's per-tick frame), and the log records each one.
def test_group_sync_write_sets_every_goal(sdk, simbus):
    port, packets = sdk
    _, log_path = simbus
    sync = GroupSyncWrite(port, packets, ADDR_GOAL_POSITION, GOAL_POSITION_BYTES)
    goals = {dxl_id: 300 + 20 * dxl_id for dxl_id in BIOLOID_IDS}
    for dxl_id, goal in goals.items():
        assert sync.addParam(dxl_id, [goal & 0xFF, goal >> 8])
    assert sync.txPacket() == COMM_SUCCESS
    for dxl_id, goal in goals.items():
        assert packets.read2ByteTxRx(port, dxl_id, ADDR_GOAL_POSITION) == (goal, COMM_SUCCESS, 0), f"ID {dxl_id}"

    logged = {}
    for line in log_path.read_text().splitlines():
        fields = line.split()
        if len(fields) == 5 and fields[1] == "goal":
            logged[int(fields[2])] = int(fields[3])
    assert logged == goals


# A commanded horn really travels: Present Position reaches the goal and Moving drops to 0.
def test_horn_reaches_the_goal(sdk):
    port, packets = sdk
    goal = 900
    assert packets.write2ByteTxRx(port, 12, ADDR_GOAL_POSITION, goal) == (COMM_SUCCESS, 0)
    deadline = time.monotonic() + MOTION_TIMEOUT_S
    position = None
    while time.monotonic() < deadline:
        position, result, _ = packets.read2ByteTxRx(port, 12, ADDR_PRESENT_POSITION)
        assert result == COMM_SUCCESS
        if position == goal:
            break
        time.sleep(POLL_PERIOD_S)
    assert position == goal
    assert packets.read1ByteTxRx(port, 12, ADDR_MOVING) == (0, COMM_SUCCESS, 0)


# --seconds makes the program stop on its own with exit status 0.
def test_exits_after_the_requested_seconds():
    process = subprocess.run(
        [simbus_program(), "--seconds", "0.2"], capture_output=True, text=True, timeout=SHUTDOWN_TIMEOUT_S
    )
    assert process.returncode == 0
    assert process.stdout.startswith("/dev/pts/")


# A bad --ids value is refused with a one-line reason and the usage exit status.
def test_rejects_an_invalid_id_list():
    process = subprocess.run(
        [simbus_program(), "--ids", "1-300"], capture_output=True, text=True, timeout=SHUTDOWN_TIMEOUT_S
    )
    assert process.returncode == EXIT_USAGE
    assert process.stderr.splitlines()[0] == "gait-simbus: --ids: '300' is not a servo ID (0..253)"
    assert process.stdout == ""
