"""The digital twin through the PyPI dynamixel-sdk Protocol 1.0 client, used unchanged: `gaitc twin` runs the
physics robot with the firmware in real time and serves the firmware's PC link on a pseudo-terminal; the SDK
opens it as it would the CM-530's serial port, waits for READY, tells the robot to WALK, watches it walk, STOPs
it, and the twin reports a robot that stayed up. Control-table addresses and state values are read from the
firmware's headers (through gaittool's reader), so the test cannot drift from them."""
import os
import signal
import subprocess
import time

import dynamixel_sdk.port_handler
from dynamixel_sdk import COMM_SUCCESS, PacketHandler, PortHandler
from gaittools import protocol  # the firmware headers' constants, as gaittool reads them

# The twin answers at its next control tick (8 ms) in real time, but a loaded test host may schedule it late;
# only the client's patience grows (as in tests/firmware/test_controller_sdk.py).
dynamixel_sdk.port_handler.LATENCY_TIMER = 100

GAITC = os.environ["GAITC_PROGRAM"]
MTN = os.environ["GAIT_STOCK_MTN"]
STOCK_COMPLIANCE = "1:128,2:128,15:64,16:64,17:64,18:64"


ID = protocol.value("CT_CONTROLLER_ID")
CT_STATE, CT_COMMAND = protocol.value("CT_STATE"), protocol.value("CT_COMMAND")
READY, WALK = protocol.value("APP_STATE_READY"), protocol.value("APP_STATE_WALK")


def wait_for_state(packets, port, state, timeout_s):
    deadline = time.monotonic() + timeout_s
    seen = None
    while time.monotonic() < deadline:
        value, result, _ = packets.read1ByteTxRx(port, ID, CT_STATE)
        if result == COMM_SUCCESS:
            seen = value
            if value == state:
                return
        time.sleep(0.05)
    raise AssertionError(f"the twin's firmware did not reach state {state} (last seen {seen})")


def test_sdk_walks_and_stops_the_twin(tmp_path):
    table = tmp_path / "walk.gtbl"
    subprocess.run([GAITC, "import-mtn", MTN, "--pages", "5,6", "-o", str(table)], check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    twin = subprocess.Popen([GAITC, "twin", str(table), "--seconds", "60", "--slope", STOCK_COMPLIANCE],
                            stdout=subprocess.PIPE, text=True)
    try:
        path = twin.stdout.readline().strip()
        assert path.startswith("/dev/"), path
        port = PortHandler(path)
        assert port.openPort()
        assert port.setBaudRate(57600)
        packets = PacketHandler(1.0)
        wait_for_state(packets, port, READY, 20.0)
        # READY reads positions and moves to the first key; a WALK before it stands there waits.
        time.sleep(3.0)
        assert packets.write1ByteTxRx(port, ID, CT_COMMAND, protocol.value("CT_COMMAND_WALK"))[1] == COMM_SUCCESS
        wait_for_state(packets, port, WALK, 5.0)
        time.sleep(2.0)  # about ten strides of the stock walk
        value, result, _ = packets.read1ByteTxRx(port, ID, CT_STATE)
        assert result == COMM_SUCCESS and value == WALK, "still walking after 2 s"
        assert packets.write1ByteTxRx(port, ID, CT_COMMAND, protocol.value("CT_COMMAND_STOP"))[1] == COMM_SUCCESS
        wait_for_state(packets, port, READY, 5.0)
        port.closePort()
    finally:
        twin.send_signal(signal.SIGTERM)
        summary, _ = twin.communicate(timeout=30)
    assert twin.returncode == 0
    assert "WALK@" in summary and "STOPPING@" in summary, summary
    assert "the robot stayed up" in summary, summary
