"""The control loop's timing alone (robot/pacing.py): early cycles stay within MAX_LEAD, a stop ends it."""

from __future__ import annotations

import threading
import time

from birs_core.robot.drive_site import Pace
from birs_core.robot.pacing import MAX_LEAD, Pacer

PERIOD = 0.01  # [s]


def test_cycles_asking_to_run_the_next_at_once_stay_within_the_lead() -> None:
    """Every step applies a motion command: the loop runs early, but never beyond MAX_LEAD periods ahead."""
    pacer = Pacer(time.monotonic, max_lag=0.5)
    done = [0]
    began = time.monotonic()

    def step() -> bool:
        done[0] += 1
        if time.monotonic() - began >= 0.3:
            pacer.stop()
        return True

    pacer.run(Pace(PERIOD, catch_up=True), step, lambda: done[0])
    elapsed = time.monotonic() - began
    assert done[0] <= elapsed / PERIOD + MAX_LEAD + 1  # without the bound: thousands of cycles
    assert done[0] >= MAX_LEAD  # it did run early


def test_a_stop_ends_the_wait_for_a_far_cycle() -> None:
    pacer = Pacer(time.monotonic, max_lag=0.5)
    done = [0]

    def step() -> bool:
        done[0] += 1
        return False

    loop = threading.Thread(target=pacer.run, args=(Pace(10.0, catch_up=True), step, lambda: done[0]))
    loop.start()
    time.sleep(0.1)
    pacer.stop()
    loop.join(timeout=5.0)
    assert not loop.is_alive()
    assert done[0] == 1  # the first cycle ran, the next was ten seconds away
