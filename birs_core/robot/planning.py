"""Planning the robot's goals: a goal request planned from where the robot is, and the paths it offers.

:class:`GoalPlanner` answers ``birs/<id>/plan`` (:meth:`~GoalPlanner.reply`: the best path and
its alternatives, each with its ``plan_id``, remembered in a :class:`~birs_core.robot.plans.PlanBook`)
and plans a queued ``cmd/goal`` on the loop thread (:meth:`~GoalPlanner.plan`): along the path the
supervisor chose by its ``plan_id`` if that still holds (same start and goal, same site status and
weights), else refused with a fresh plan offered; without one, the best path on the site in force.
Either way the path stays on the robot's storey except through a lift or ramp (``robot/lift.py``).
The planning itself is :func:`~birs_core.topology.site_plan.plan_goal`, as ``birs plan`` does it.
"""

from __future__ import annotations

import datetime as dt
from collections.abc import Callable, Mapping
from dataclasses import dataclass

from shapely.geometry.base import BaseGeometry

from birs_core.bim.model import Space
from birs_core.protocol import messages as msg
from birs_core.robot.commands import GoalRequest
from birs_core.robot.errors import CommandError, excerpt
from birs_core.robot.plans import KEEP, PlanBook, PlanStale
from birs_core.robot.route_line import with_floor_lines
from birs_core.topology.errors import TopologyError
from birs_core.topology.export import plan_to_json
from birs_core.topology.planner import Plan, PlannerConfig
from birs_core.topology.site_plan import SiteWeights, plan_goal
from birs_core.topology.weights import WeightsConfig

__all__ = ["Goal", "GoalPlanner"]


@dataclass(frozen=True, slots=True)
class Goal:
    """A planned goal on its way to the control loop, or the mission it became."""

    plan: Plan
    destination: str  # display name
    command_id: msg.CommandId | None
    plan_id: str | None = None  # the plan reply's path the supervisor chose
    requested_by: str = ""


class GoalPlanner:
    """Plans goals on the site status and weights in force (``site()``), and keeps the paths offered.

    ``reply`` from the transports' threads, ``plan`` on the loop thread; the book locks itself.
    """

    def __init__(
        self,
        site: Callable[[], SiteWeights],
        today: Callable[[], dt.date],
        footprints: Mapping[str, BaseGeometry] | None = None,
    ) -> None:
        self._site = site
        self._today = today
        self.footprints: Mapping[str, BaseGeometry] = footprints or {}  # the rooms' floors, to draw routes on
        self._book = PlanBook()

    def reply(
        self,
        start: Space,
        goal: Space,
        *,
        alternatives: int = PlannerConfig().alternatives,
        weights: WeightsConfig | None = None,
    ) -> msg.PlanReply:
        """The plan ``birs/<id>/plan`` answers: the best path and its alternatives, not driven."""
        site = self._site()
        try:
            result = plan_goal(site, start, goal, self._today(), alternatives=alternatives, weights_config=weights)
        except TopologyError as exc:
            raise CommandError(str(exc), "to") from exc
        reply: msg.PlanReply = {"v": msg.VERSION, **with_floor_lines(plan_to_json(result), result, self.footprints)}
        ids = self._book.offer(result, start.global_id, goal.global_id, site)
        reply["plan_id"] = ids[0]
        for alternative, plan_id in zip(reply["alternatives"], ids[1:], strict=True):
            alternative["plan_id"] = plan_id
        return reply

    def plan(self, request: GoalRequest, start: Space, storey: str) -> Goal:
        """The path of ``request`` from ``start`` for a robot on ``storey``; CommandError naming the field."""
        if request.plan_id is not None:  # the path the supervisor chose, if it still holds
            return self._chosen(request, start, storey)
        try:
            result = plan_goal(self._site(), start, request.goal, self._today(), weights_config=request.weights)
        except TopologyError as exc:
            raise CommandError(str(exc), "to") from exc
        off = [r.display_name for r in result.best.rooms if r.storey != storey]
        if result.best.storey_changes and result.best.rooms[0].storey != storey:
            raise CommandError(f"from: {start.display_name} is not on the robot's storey", "from")
        if off and not result.best.storey_changes:  # across storeys only through a lift or ramp
            raise CommandError(
                f"the path leaves the robot's storey through {', '.join(off)}: the robot drives one storey",
                "to",
            )
        return Goal(result, request.goal.display_name, request.command_id, requested_by=request.requested_by)

    def _chosen(self, request: GoalRequest, start: Space, storey: str) -> Goal:
        """The goal along the path the supervisor chose, if it still holds; else say why and offer a new one."""
        plan_id, goal = request.plan_id, request.goal
        assert plan_id is not None
        offered = self._book.get(plan_id)
        if offered is None:
            raise CommandError(
                f"plan {excerpt(plan_id)} is unknown or expired (the robot keeps its last {KEEP} plans): "
                "generate the path again",
                "plan_id",
            )
        try:
            self._book.check(offered, start.global_id, goal.global_id, self._site(), start.display_name)
        except PlanStale as exc:
            fresh = self.reply(start, goal)
            raise CommandError(
                f"{exc}: the new plan {fresh['plan_id']} goes {' → '.join(fresh['rooms'])}; choose it and move again",
                "plan_id",
            ) from None
        best = offered.plan.best
        off = [r.display_name for r in best.rooms if r.storey != storey]
        if off and not best.storey_changes:  # across storeys only through a lift or ramp
            raise CommandError(
                f"the path leaves the robot's storey through {', '.join(off)}: the robot drives one storey", "plan_id"
            )
        return Goal(offered.plan, goal.display_name, request.command_id, plan_id, request.requested_by)
