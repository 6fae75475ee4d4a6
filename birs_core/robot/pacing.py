"""The control loop's timing: one cycle per period on a wall-clock schedule, sooner when woken, within a lead.

The mission service steps its cycle through :meth:`Pacer.run`; this module knows nothing of
what a cycle does. Cycle ``k`` after the schedule began at ``wall0`` is due at
``wall0 + k * period`` of the wall clock (:class:`~birs_core.robot.drive_site.Pace`):

- On a simulated clock (``catch_up``) the schedule holds after a delay, so the simulated clock
  keeps pace with the wall clock; a loop more than ``max_lag`` behind realigns rather than race.
  A cycle that applied a motion command (goal, round, stop) is followed at once by the next (its
  reading shows the motion the command started), and a wake (:meth:`Pacer.wake`: a command
  queued, a drive's fresh data) may run a cycle early; both only while the loop is less than
  :data:`MAX_LEAD` periods ahead of its schedule, so no flood of commands moves the simulated
  clock faster than the wall clock beyond that lead.
- On a real-time clock (a ROS 2 robot's) every wake that runs a cycle realigns the schedule on
  it, at most one early cycle per half period.

A cycle that raises does not count (``cycles`` is what the service counted): the next runs at once.
"""

from __future__ import annotations

import threading
from collections.abc import Callable

from birs_core.robot.drive_site import Pace

__all__ = ["MAX_LEAD", "Pacer"]

MAX_LEAD = 3
"""Control periods a simulated clock may run ahead of the wall clock through early cycles (a motion
command's effect shown at once): beyond it, commands wait for the scheduled cycle."""


class Pacer:
    """When the control loop runs its next cycle; :meth:`wake` and :meth:`stop` from any thread.

    ``clock`` is the wall clock [s]; ``max_lag`` how far a simulated clock may fall behind the
    wall clock before the schedule realigns rather than catch up [s].
    """

    def __init__(self, clock: Callable[[], float], max_lag: float) -> None:
        self._clock = clock
        self._max_lag = max_lag
        self._wake = threading.Event()
        self._stopping = threading.Event()

    def wake(self) -> None:
        """A command or fresh data: a cycle may run early (within :data:`MAX_LEAD`)."""
        self._wake.set()

    def stop(self) -> None:
        """End :meth:`run` after the cycle under way, without waiting for the schedule."""
        self._stopping.set()
        self._wake.set()

    def run(self, pace: Pace, step: Callable[[], bool], cycles: Callable[[], int]) -> None:
        """Call ``step`` on schedule until :meth:`stop`; it says whether to run the next cycle at once.

        ``step`` never raises (the service catches a cycle's failure); ``cycles`` counts the
        cycles done so far, one per successful step, as the schedule counts them.
        """
        period = pace.period
        wall0, k0 = self._clock(), cycles()
        while not self._stopping.is_set():
            started = self._clock()
            eager = step()
            ahead = wall0 + (cycles() - k0) * period - self._clock()
            if ahead > 0.0:
                if eager and pace.catch_up and ahead <= (MAX_LEAD - 1) * period:
                    continue  # a motion command was applied: its effect shows in the next reading, now
                if self._wait_for_cycle(pace, wall0 + (cycles() - k0) * period, started) and not pace.catch_up:
                    wall0, k0 = self._clock(), cycles()  # realign on fresh data
            elif -ahead > self._max_lag or not pace.catch_up:
                wall0, k0 = self._clock(), cycles()

    def _wait_for_cycle(self, pace: Pace, due: float, started: float) -> bool:
        """Until the next scheduled cycle (``due``, wall clock), or a wake that may run one early;
        whether it was a wake.

        On a simulated clock an early cycle is allowed while the loop is less than ``MAX_LEAD - 1``
        periods ahead of its schedule; on a real-time one, half a period after the last one began.
        A wake that may not run a cycle yet leaves its command for the scheduled one.
        """
        period = pace.period
        while not self._stopping.is_set():
            now = self._clock()
            ahead = due - now
            if ahead <= 0.0:
                return False
            hold = ahead - (MAX_LEAD - 2) * period if pace.catch_up else started + period / 2 - now
            if hold > 0.0:  # too far ahead for an early cycle: sleep until one may run, wakes or not
                if self._stopping.wait(min(hold, ahead)):
                    return False
                continue
            woke = self._wake.wait(ahead)
            self._wake.clear()
            return woke
        return False
