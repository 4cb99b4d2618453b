"""gaittools.dxl: the thin helpers over the real dynamixel-sdk, against a fake AX-12A bus."""

from __future__ import annotations

import time

import pytest
from fake_ax_bus import FakeAxBus

from gaittools import GaitToolError, dxl

#: The fake bus is a Python thread; give its replies time when the machine is busy (ctest -j).
REPLY_MARGIN_MS = 200.0
#: Time for the fake bus thread to apply a SYNC_WRITE, which has no reply to wait for.
APPLY_WAIT_S = 0.2
_POLL_S = 0.01


def test_sync_write_sets_every_goal_position() -> None:
    """One SYNC_WRITE through the SDK's GroupSyncWrite reaches every listed servo."""
    goals = {7: 100, 8: 900, 18: 512}
    with FakeAxBus(goals) as fake, dxl.Bus(fake.port, reply_margin_ms=REPLY_MARGIN_MS) as bus:
        dxl.sync_write_goal_positions(bus, goals)
        end = time.monotonic() + APPLY_WAIT_S
        while fake.goal_position(18) != goals[18] and time.monotonic() < end:
            time.sleep(_POLL_S)
        assert {i: fake.goal_position(i) for i in goals} == goals


def test_out_of_range_goal_is_refused_before_sending() -> None:
    """A goal outside 0..1023 is refused with the servo named, instead of being wrapped."""
    with FakeAxBus([1]) as fake, dxl.Bus(fake.port, reply_margin_ms=REPLY_MARGIN_MS) as bus:
        with pytest.raises(GaitToolError, match="servo 1"):
            dxl.sync_write_goal_positions(bus, {1: dxl.POSITION_MAX + 1})


def test_read_status_reports_error_bits_without_failing() -> None:
    """A status packet with error bits set still yields the readings, with the bits kept."""
    overheating = 0x04
    with FakeAxBus([3]) as fake, dxl.Bus(fake.port, reply_margin_ms=REPLY_MARGIN_MS) as bus:
        fake.error_bits[3] = overheating
        status = dxl.read_status(bus, 3)
    assert status.error == overheating and status.position == 512 + 3


def test_unsupported_baud_names_the_port() -> None:
    """A baud rate the SDK cannot set is a GaitToolError naming the port, not a silent False."""
    with FakeAxBus([]) as fake:
        with pytest.raises(GaitToolError, match=fake.port):
            dxl.Bus(fake.port, baud=12345)
