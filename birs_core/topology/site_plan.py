"""The site weighed and a goal planned on it: what the robot and ``birs plan`` / ``birs simulate`` share.

The robot plans with these, on its site status and weights; the commands plan with the same
functions, so a route printed by ``birs plan`` is the route the robot would drive. Kept out of the
robot service so that a command that only plans loads no robot, Zenoh or navigation code.

A goal that names a room the drivability check split into separate pieces of floor
(``mapping.drivable``: nodes ``"<GlobalId>#2"``, ``"#3"``, ... after the room's own, largest
first) reaches its largest piece the start reaches: the room's own node, else the next piece.
"""

from __future__ import annotations

import contextlib
import datetime as dt
from dataclasses import dataclass

from birs_core.bim.model import Building, Space, SpaceStatus
from birs_core.bim.site_status import effective_status
from birs_core.topology.build import build_hypergraph
from birs_core.topology.errors import NoPathError
from birs_core.topology.hypergraph import Hypergraph
from birs_core.topology.planner import Plan, PlannerConfig, plan
from birs_core.topology.weights import Weights, WeightsConfig, compute_weights

__all__ = ["SiteWeights", "plan_goal", "weigh_site"]


@dataclass(frozen=True, slots=True)
class SiteWeights:
    """The site status, the weights and the map weighed with them: replaced whole, never mutated."""

    overrides: dict[str, SpaceStatus]  # what the site file holds
    status: dict[str, SpaceStatus]  # every space: IFC, then the file (then the command line's)
    weights_config: WeightsConfig
    graph: Hypergraph
    weights: Weights


def weigh_site(
    building: Building,
    overrides: dict[str, SpaceStatus],
    weights_config: WeightsConfig,
    day: dt.date,
    *,
    status: dict[str, SpaceStatus] | None = None,
) -> SiteWeights:
    """The topological map of ``building`` weighed for ``day``: ``status`` if given, else IFC then ``overrides``."""
    status = effective_status(building, overrides) if status is None else status
    graph = build_hypergraph(building, status)
    return SiteWeights(overrides, status, weights_config, graph, compute_weights(graph, weights_config, day))


def plan_goal(
    site: SiteWeights,
    start: Space,
    goal: Space,
    day: dt.date,
    *,
    alternatives: int = PlannerConfig().alternatives,
    weights_config: WeightsConfig | None = None,
) -> Plan:
    """The path best for the site from ``start`` to ``goal`` (and ``alternatives - 1`` more).

    ``weights_config`` weighs this query alone (a goal's or a plan query's own weights).
    Raises :class:`~birs_core.topology.errors.TopologyError` when there is none.
    """
    weights = site.weights if weights_config is None else compute_weights(site.graph, weights_config, day)
    config = PlannerConfig(alternatives=alternatives)
    try:
        return plan(site.graph, weights, start.global_id, goal.global_id, config)
    except NoPathError:
        for piece in _other_pieces(site.graph, goal):
            with contextlib.suppress(NoPathError):
                return plan(site.graph, weights, start.global_id, piece, config)
        raise  # no piece is reached either: the room's own refusal explains it


def _other_pieces(graph: Hypergraph, goal: Space) -> list[str]:
    """For a room (not one of its pieces), the nodes of its other pieces of floor, largest first."""
    if goal.piece_of is not None:
        return []
    prefix = f"{goal.global_id}#"
    rest = [gid for gid in graph.index if gid.startswith(prefix) and gid[len(prefix) :].isdigit()]
    return sorted(rest, key=lambda gid: int(gid[len(prefix) :]))
