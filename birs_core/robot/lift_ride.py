"""A mission's storey legs as the robot drives them: the leg under way, those left, the lift waited at.

The path of a goal across storeys is cut into one leg per storey (:func:`~birs_core.robot.lift.storey_legs`);
:class:`LiftRide` keeps the legs still to drive and, between two, the :class:`~birs_core.robot.lift.LiftWait`
at the lift or ramp. The mission service drives the first leg when the mission starts
(:meth:`LiftRide.begin`), begins the wait when a leg with legs left arrives (:meth:`LiftRide.wait_at`),
and on ``cmd/lift_done`` (or the simulation's own lift, :meth:`LiftWait.due
<birs_core.robot.lift.LiftWait.due>`) boards the next leg (:meth:`LiftRide.next_leg`), moves the
robot's map and navigator to its storey, and drives it (:meth:`LiftRide.arrive`).
"""

from __future__ import annotations

from birs_core.robot.lift import LiftWait, StoreyLeg, leg_numbering, storey_legs
from birs_core.topology.planner import SemanticPath, StoreyChange

__all__ = ["LiftRide"]


class LiftRide:
    """The storey legs of the mission under way and the wait between two (loop thread only)."""

    def __init__(self) -> None:
        self._legs: list[StoreyLeg] = []  # the legs still to drive after the one under way
        self._all: tuple[StoreyLeg, ...] = ()  # all of them, to number the legs across storeys
        self.wait: LiftWait | None = None  # the lift or ramp waited at, if any
        self.rides = 0  # storey changes so far: seeds each new storey's filter

    def begin(self, path: SemanticPath, crossed: frozenset[int] = frozenset()) -> tuple[StoreyLeg, int, int]:
        """A mission along ``path`` starts: its first leg, and the legs of the mission before and after it.

        ``crossed``: the rooms of ``path`` driven door to door (:func:`~birs_core.robot.transit.crossed_rooms`).
        """
        legs = storey_legs(path, crossed)
        self._legs, self._all, self.wait = list(legs[1:]), legs, None
        before, after = leg_numbering(legs, 0)
        return legs[0], before, after

    @property
    def legs_left(self) -> bool:
        """Whether a leg on another storey follows the one under way."""
        return bool(self._legs)

    def wait_at(self, now: float, heading: float, odometry_yaw: float) -> StoreyChange:
        """The leg under way arrived: wait from ``now`` (drive clock [s]) for the ride to the next one.

        ``heading`` is the estimate's yaw and ``odometry_yaw`` the odometry's [rad], for the exit pose.
        """
        change = self._legs[0].arrive_by
        assert change is not None
        self.wait = LiftWait(change, now, heading, odometry_yaw)
        return change

    def next_leg(self) -> StoreyLeg:
        """The leg the ride leads to, taken off those left (while waiting)."""
        return self._legs.pop(0)

    def arrive(self) -> int:
        """The ride is over; how many rides the robot has made (a seed for the new storey's filter)."""
        self.rides += 1
        self.wait = None
        return self.rides

    def numbering(self) -> tuple[int, int]:
        """The legs of the mission before and after the one just boarded."""
        return leg_numbering(self._all, len(self._all) - len(self._legs) - 1)

    def cancel(self) -> LiftWait | None:
        """End the wait and drop the legs left; the wait it ended, None when there was none."""
        wait, self.wait = self.wait, None
        if wait is not None:
            self._legs = []
        return wait
