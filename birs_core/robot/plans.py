"""The plans the robot offered, by ``plan_id``, so that the path a supervisor chose is the path driven.

A plan reply gives every path (the optimal one and each alternative) its own ``plan_id``; a
``cmd/goal`` carrying one drives exactly that path if it still holds: made from the room the robot
stands in now, towards the same destination, on the site status and weights still in force. The
book keeps the last :data:`KEEP` replies (bounded memory: an older id is expired, said so, not
guessed). Ids carry a prefix drawn per process, so an id from a robot's previous run is unknown,
never another plan.
"""

from __future__ import annotations

import secrets
import threading
from collections import OrderedDict
from dataclasses import dataclass

from birs_core.topology.planner import Plan

__all__ = ["KEEP", "OfferedPlan", "PlanBook", "PlanStale"]

KEEP = 64
"""Plan replies remembered; each holds its optimal path and alternatives."""


@dataclass(frozen=True, slots=True, eq=False)
class OfferedPlan:
    """One path offered: ``plan`` re-ordered so that the path chosen comes first (``plan.best``)."""

    plan_id: str
    plan: Plan
    start_id: str  # GlobalId of the room planned from
    goal_id: str  # GlobalId of the destination
    site: object  # the site-status-and-weights snapshot it was weighed on (compared by identity)


class PlanStale(Exception):
    """A chosen plan no longer holds: the message says why, in words."""


class PlanBook:
    """``plan_id`` → the path offered, the last :data:`KEEP` replies; any thread."""

    def __init__(self, keep: int = KEEP) -> None:
        self._keep = keep
        self._prefix = secrets.token_hex(3)
        self._count = 0
        self._lock = threading.Lock()
        self._replies: OrderedDict[int, tuple[OfferedPlan, ...]] = OrderedDict()
        self._index: dict[str, int] = {}

    def offer(self, plan: Plan, start_id: str, goal_id: str, site: object) -> list[str]:
        """Remember every path of ``plan``; their ids, the optimal path's first."""
        paths = plan.paths
        with self._lock:
            self._count += 1
            reply = self._count
            offered = tuple(
                OfferedPlan(
                    f"{self._prefix}-{reply}-{i + 1}",
                    Plan((p, *paths[:i], *paths[i + 1 :])),
                    start_id,
                    goal_id,
                    site,
                )
                for i, p in enumerate(paths)
            )
            self._replies[reply] = offered
            for o in offered:
                self._index[o.plan_id] = reply
            while len(self._replies) > self._keep:
                _, dropped = self._replies.popitem(last=False)
                for o in dropped:
                    self._index.pop(o.plan_id, None)
        return [o.plan_id for o in offered]

    def get(self, plan_id: str) -> OfferedPlan | None:
        """The path offered as ``plan_id``, or None when it is unknown or expired."""
        with self._lock:
            reply = self._index.get(plan_id)
            if reply is None:
                return None
            return next(o for o in self._replies[reply] if o.plan_id == plan_id)

    def check(self, offered: OfferedPlan, start_id: str, goal_id: str, site: object, start_name: str) -> None:
        """Raise :class:`PlanStale` unless ``offered`` still holds from ``start_id`` to ``goal_id`` on ``site``."""
        rooms = offered.plan.best.rooms
        if offered.goal_id != goal_id:
            raise PlanStale(f"plan {offered.plan_id} leads to {rooms[-1].display_name}, not to the goal sent")
        if offered.start_id != start_id:
            raise PlanStale(
                f"plan {offered.plan_id} starts in {rooms[0].display_name}, the robot stands in {start_name} now"
            )
        if offered.site is not site:
            raise PlanStale(f"the site status or the weights changed since plan {offered.plan_id} was made")
