"""Compile, or load from numba's cache, the kernels a first plan and a first mission would wait for.

The planner (SBT, its alternatives, scan rounds), A* and its smoother and AMCL's laser model are
numba kernels, compiled on their first call and cached in ``__pycache__`` beside the code (the
SBT runs interpreted in a process until compiling pays, ``birs_core.kernel_tier``: the robot
compiles it at once). On a fresh install the first call compiles: the planner alone took 7 s on
the 2-core test machine, so a new robot answered the dashboard's first Generate path after the
dashboard had given up (its query waits 5 s: "no answer from birs/jackal/plan"), and a first
mission stood still while A* compiled. The robot therefore calls each kernel once on its own
building before it serves (:meth:`MissionService.warm_up
<birs_core.robot.service.MissionService.warm_up>` calls :func:`warm_kernels`), about 1 s when the
cache holds them, and ``scripts/setup.sh`` runs ``python -m birs_core.robot.warmup`` once after
installing, so that the cache is written before anything waits for it.
"""

from __future__ import annotations

import contextlib
import datetime as dt
import time
from collections.abc import Callable, Sequence

import numpy as np

from birs_core.bim.model import Space
from birs_core.kernel_tier import compile_from_now
from birs_core.navigation.navigator import Navigator
from birs_core.topology.errors import TopologyError
from birs_core.topology.site_plan import SiteWeights, plan_goal
from birs_core.topology.tours import iterated_local_search, local_search, nearest_neighbour, plan_tour

__all__ = ["warm_kernels"]


WARM_STEPS = 4  # what warm_kernels tells its progress


def warm_kernels(
    site: SiteWeights,
    start: Space,
    rooms: Sequence[Space],
    nav: Navigator,
    day: dt.date,
    progress: Callable[[str], None] | None = None,
) -> float:
    """Call every compiled kernel once, from ``start`` towards the other ``rooms``; the seconds it took.

    A building where no other room can be reached warms what it can: the kernels left cold
    compile on their first real call, as they would without this. ``progress`` is told each step
    before it runs (``1 of 4: the route planner``), for a first start that would otherwise be silent.
    """
    say = progress or (lambda _: None)
    began = time.perf_counter()
    compile_from_now()  # a long-running process: never interpret what it will run all day
    others = [s for s in rooms if s.global_id != start.global_id]
    if others:
        goal = others[0]
        say(f"1 of {WARM_STEPS}: the route planner")
        with contextlib.suppress(TopologyError):  # the SBT kernel and its alternatives
            plan_goal(site, start, goal, day)
        say(f"2 of {WARM_STEPS}: scan rounds")
        with contextlib.suppress(TopologyError):  # the exact order of a scan round
            plan_tour(site.graph, site.weights, start.global_id, [s.global_id for s in others[:3]])
        # A* and its smoother, from where the robot stands to the room's centre (a leg A* cannot
        # join is drawn straight, no error)
        say(f"3 of {WARM_STEPS}: paths on the map (A*)")
        nav.leg_paths(np.array([nav.estimate[:2], goal.center], dtype=np.float64))
    # the heuristics of scan rounds longer than the exact order takes (TourConfig.exact_max_rooms)
    cost = np.array([[0, 1, 9, 0], [9, 0, 1, 0], [1, 9, 0, 0], [0, 0, 0, 0]], dtype=np.float64)
    local_search(cost, nearest_neighbour(cost))
    iterated_local_search(cost, np.array([0, 2, 1, 3]), 1, np.random.default_rng(0))
    say(f"4 of {WARM_STEPS}: localisation (AMCL)")
    pose = np.asarray(nav.estimate, dtype=np.float64).reshape(1, 3)
    angles = np.array([-0.5, 0.0, 0.5])
    nav.amcl.sensor.weigh(pose, np.full(3, 1.0), angles)  # AMCL's laser model
    return time.perf_counter() - began
