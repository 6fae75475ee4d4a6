"""Scan rounds (issue 13): ordered from where the robot stands, announced, driven leg by leg.

A round names its rooms (``rooms``) or asks for those not scanned for ``stale_days`` days; the
service orders it on the loop thread, from the room the robot is in then (:func:`order_round`,
with :func:`~birs_core.topology.tours.plan_tour`), says the order in its acknowledgement
(:func:`round_ack`), and drives each leg as one mission of the executor (:func:`leg_goal`).
What the round has scanned and how it ended is its
:class:`~birs_core.robot.mission_run.RoundProgress`; ``birs/<id>/tour`` answers the same order
without driving it.
"""

from __future__ import annotations

import datetime as dt

from birs_core.bim.model import Space
from birs_core.protocol import messages as msg
from birs_core.robot.commands import Resolve, round_rooms
from birs_core.robot.errors import CommandError
from birs_core.robot.mission_run import RoundProgress, stale_spaces
from birs_core.robot.planning import Goal
from birs_core.robot.storey_map import StoreyMap
from birs_core.topology.errors import TopologyError
from birs_core.topology.site_plan import SiteWeights
from birs_core.topology.tours import Tour, order_text, plan_tour

__all__ = ["leg_goal", "order_round", "round_ack"]


def order_round(
    site: SiteWeights,
    command: msg.TourCommand | msg.TourQuery,
    start: Space,
    here: StoreyMap,
    today: dt.date,
    resolve: Resolve,
) -> Tour:
    """The round of ``command`` (its rooms, or the stale ones of ``here``) from ``start``, on ``site``.

    CommandError naming ``rooms`` or ``stale_days`` when it cannot be ordered, or when its path
    would leave the robot's storey (a round drives one storey).
    """
    if "rooms" in command:
        spaces = round_rooms(command["rooms"], resolve, here.storey)
    else:
        days = float(command["stale_days"])
        spaces = stale_spaces(here.spaces, site.status, days, today)  # the robot's own too
        if not spaces:
            raise CommandError(f"no room of this storey has gone {days:g} days or more without a scan", "stale_days")
    try:
        result = plan_tour(site.graph, site.weights, start.global_id, [s.global_id for s in spaces])
    except TopologyError as exc:
        raise CommandError(str(exc), "rooms" if "rooms" in command else "stale_days") from exc
    off = sorted({r.display_name for leg in result.legs for r in leg.best.rooms if r.storey != here.storey})
    if off:
        raise CommandError(
            f"the round leaves the robot's storey through {', '.join(off)}: the robot drives one storey",
            "rooms" if "rooms" in command else "stale_days",
        )
    return result


def round_ack(tour: Tour) -> str:
    """The acknowledgement of a round about to start: its rooms in order, and those it leaves out."""
    left_out = f" ({tour.warning.message})" if tour.warning.active else ""
    count = len(tour.order)
    return f"scan round of {count} room{'' if count == 1 else 's'} ({tour.method} order): {order_text(tour)}{left_out}"


def leg_goal(progress: RoundProgress, command_id: msg.CommandId | None, requested_by: str) -> Goal:
    """The leg of the round under way (``progress.leg``) as the goal of one mission of the executor."""
    leg = progress.tour.legs[progress.leg]
    target = progress.tour.order[progress.leg]
    return Goal(leg, target.display_name, command_id, None, requested_by)
