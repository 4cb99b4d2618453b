"""gaittools.dxl: the thin helpers over the real dynamixel-sdk, against the project's simulated bus."""

from __future__ import annotations

import pytest
from conftest import SimulatedBus
from dynamixel_sdk import COMM_SUCCESS

from gaittools import GaitToolError, dxl

#: gait-simbus answers in real time on a pseudo-terminal; give its replies slack when ctest runs in parallel.
REPLY_MARGIN_MS = 200.0
OVERHEATING = 0x04


def test_sync_write_sets_every_goal_position() -> None:
    """One SYNC_WRITE through the SDK's GroupSyncWrite reaches every listed servo (read back by READ)."""
    goals = {7: 100, 8: 900, 18: 512}
    with SimulatedBus(goals) as sim, dxl.Bus(sim.port, reply_margin_ms=REPLY_MARGIN_MS) as bus:
        dxl.sync_write_goal_positions(bus, goals)
        for dxl_id, goal in goals.items():
            value, comm_result, error = bus.packets.read2ByteTxRx(bus.port, dxl_id, dxl.ADDR_GOAL_POSITION)
            assert (comm_result, error, value) == (COMM_SUCCESS, 0, goal)


def test_out_of_range_goal_is_refused_before_sending() -> None:
    """A goal outside 0..1023 is refused with the servo named, instead of being wrapped."""
    with SimulatedBus([1]) as sim, dxl.Bus(sim.port, reply_margin_ms=REPLY_MARGIN_MS) as bus:
        with pytest.raises(GaitToolError, match="servo 1"):
            dxl.sync_write_goal_positions(bus, {1: dxl.POSITION_MAX + 1})


def test_read_status_reports_error_bits_without_failing() -> None:
    """A status packet with error bits set still yields the readings, with the bits kept."""
    with SimulatedBus([3], error_bits={3: OVERHEATING}) as sim, \
            dxl.Bus(sim.port, reply_margin_ms=REPLY_MARGIN_MS) as bus:
        status = dxl.read_status(bus, 3)
    assert status.error & OVERHEATING and 0 <= status.position <= dxl.POSITION_MAX


def test_unsupported_baud_names_the_port() -> None:
    """A baud rate the SDK cannot set is a GaitToolError naming the port, not a silent False."""
    with SimulatedBus([1]) as sim:
        with pytest.raises(GaitToolError, match=sim.port):
            dxl.Bus(sim.port, baud=12345)
