"""Benchmark: one planner query on synthetic buildings against networkx ``dijkstra_path``.

Issue 3's goal: 10 000 spaces in under 5 ms per query, and no slower than networkx on the same
graph. Each synthetic building is a grid of rooms (x east, y north, rooms 3–12 m wide) where
each room opens onto its east and north neighbours through a door (random swing side, some
double-acting) or, one time in ten, an open passage; areas, glass walls, scan dates and a few
hazards are drawn at random, so every weight term of the paper plays. The query runs from the
south-west room to the north-east one, across the whole building.

Baseline, measured in the same run on the same graph: ``networkx.dijkstra_path`` on
``topology.export.to_networkx(graph, weights)`` (edge weight W_E + W_V(head)). Figures are the
median of repeated queries after one warm-up (which also loads the compiled SBT).

Issue 24's goal for the alternatives: k = 3 paths on 10 000 spaces in 50 ms or less (233 ms before,
when the best path alone took 2.0 ms: 25 times that). Its row compares, in the same run, the plan
with k = 3 against the plan of the best path alone (the ratio decides the goal, so that a loaded
machine does not), and the k best paths against the code they replaced
(``tests/topology/kpaths_reference.py``), which must find the same paths in the same order.

    PYTHONPATH=. python bench/plan.py [--sizes 100 1000 10000] [--repeat 30] [--seed 7]
"""

from __future__ import annotations

import argparse
import datetime as dt
import statistics
import time
from collections.abc import Callable

import networkx as nx
import numpy as np
from shapely.geometry import box

from birs_core.bim.model import (
    BoundsMethod,
    Building,
    DirectionSource,
    Door,
    Passage,
    Space,
    SpaceStatus,
    Storey,
    Wall,
)
from birs_core.kernel_tier import compile_from_now
from birs_core.topology.build import build_hypergraph
from birs_core.topology.export import to_networkx
from birs_core.topology.kpaths import k_best_hyperpaths
from birs_core.topology.planner import PlannerConfig, plan
from birs_core.topology.sbt import shortest_sum_b_tree
from birs_core.topology.weights import WeightsConfig, compute_weights

NOW = dt.date(2026, 12, 13)


def synthetic_building(n_spaces: int, rng: np.random.Generator) -> Building:
    """A grid of about ``n_spaces`` rooms joined to their east and north neighbours."""
    cols = int(np.ceil(np.sqrt(n_spaces)))
    rows = int(np.ceil(n_spaces / cols))
    widths = rng.uniform(3.0, 12.0, cols)  # [m]
    depths = rng.uniform(3.0, 12.0, rows)  # [m]
    xs = np.concatenate([[0.0], np.cumsum(widths)])
    ys = np.concatenate([[0.0], np.cumsum(depths)])
    storey = Storey("S0", "Niveau 0", 0.0)
    walls = (
        Wall("W-GLASS", "IfcCurtainWall", "Mur-rideau", "S0", ("Verre",), True, box(0, 0, 1, 0.1), 0.0, 3.0),
        Wall("W-PLAIN", "IfcWall", "Cloison", "S0", ("Béton",), False, box(0, 0, 1, 0.1), 0.0, 3.0),
    )
    glass = rng.random(rows * cols) < 0.1
    spaces = []
    for k in range(n_spaces):
        r, c = divmod(k, cols)
        footprint = box(xs[c], ys[r], xs[c + 1], ys[r + 1])
        spaces.append(
            Space(
                global_id=f"R{k}",
                name=f"{k}",
                long_name=f"ROOM {r}-{c}",
                display_name=f"ROOM {r}-{c}",
                storey="S0",
                footprint=footprint,
                center=(float((xs[c] + xs[c + 1]) / 2), float((ys[r] + ys[r + 1]) / 2)),
                area_m2=footprint.area,
                stored_area_m2=None,
                floor_z=0.0,
                walls=("W-GLASS" if glass[k] else "W-PLAIN",),
                bounds_method=BoundsMethod.GEOMETRY,
            )
        )
    doors: list[Door] = []
    passages: list[Passage] = []
    for k in range(n_spaces):
        r, c = divmod(k, cols)
        for other, center, normal in (
            (k + 1 if c + 1 < cols else -1, (float(xs[c + 1]), float((ys[r] + ys[r + 1]) / 2)), (1.0, 0.0)),
            (
                k + cols if r + 1 < rows else -1,
                (float((xs[c] + xs[c + 1]) / 2), float(ys[r + 1])),
                (0.0, 1.0),
            ),
        ):
            if not 0 <= other < n_spaces:
                continue
            a, b = f"R{k}", f"R{other}"
            if rng.random() < 0.1:
                passages.append(Passage((min(a, b), max(a, b)), "S0", center, 1.5))
                continue
            side = rng.random()
            swings = a if side < 0.45 else b if side < 0.9 else None
            doors.append(
                Door(
                    global_id=f"D{len(doors)}",
                    name=f"D{len(doors)}",
                    storey="S0",
                    center=center,
                    width=0.9,
                    depth=0.15,
                    axis=(normal[1], normal[0]),
                    normal=normal,
                    connects=(a, b),
                    swings_into=swings,
                    operation_type="SINGLE_SWING_LEFT" if swings else "DOUBLE_SWING_LEFT",
                    direction_source=DirectionSource.OPERATION_TYPE if swings else DirectionSource.UNKNOWN,
                )
            )
    ages = rng.integers(0, 40, n_spaces)
    scanned = rng.random(n_spaces) < 0.5
    hazard = rng.random(n_spaces) < 0.01
    status = tuple(
        (f"R{k}", SpaceStatus(NOW - dt.timedelta(days=int(ages[k])) if scanned[k] else None, bool(hazard[k])))
        for k in range(n_spaces)
    )
    return Building(
        name=f"synthetic {n_spaces}",
        schema="IFC4",
        source="bench",
        storeys=(storey,),
        spaces=tuple(spaces),
        walls=walls,
        doors=tuple(doors),
        passages=tuple(passages),
        verticals=(),
        site_status=status,
    )


def median_ms(query: Callable[[], object], repeat: int) -> float:
    """Median wall time of ``query`` over ``repeat`` calls after one warm-up [ms]."""
    query()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        query()
        times.append(time.perf_counter() - t0)
    return 1e3 * statistics.median(times)


K3_GOAL_MS = 50.0  # issue 24: plan k = 3 on 10 000 spaces [ms]
K3_GOAL_RATIO = 25.0  # the same goal against the best path alone (2.0 ms when it was set)


def k3_goal_row(n: int, rng: np.random.Generator, repeat: int) -> str:
    """Issue 24's row: plan k = 3 beside the best path alone and the k best paths before issue 24."""
    # the reference lives with the tests: the repository's root must be on the path (PYTHONPATH=.)
    from tests.topology.kpaths_reference import k_best_hyperpaths as k_best_before

    building = synthetic_building(n, rng)
    graph = build_hypergraph(building)
    weights = compute_weights(graph, WeightsConfig(), NOW)
    start, goal = building.spaces[0].global_id, building.spaces[-1].global_id
    one, three = PlannerConfig(alternatives=1), PlannerConfig(alternatives=3)
    best = plan(graph, weights, start, goal, one).best.hyperpath
    paths = [p.hyperpath for p in plan(graph, weights, start, goal, three).paths]
    if paths != k_best_before(graph, weights.node, weights.edge, best, 3):
        raise SystemExit(f"{n} spaces: the k = 3 paths differ from those of the code before issue 24")
    t_one = median_ms(lambda: plan(graph, weights, start, goal, one), repeat)
    t_three = median_ms(lambda: plan(graph, weights, start, goal, three), repeat)
    t_now = median_ms(lambda: k_best_hyperpaths(graph, weights.node, weights.edge, best, 3), repeat)
    t_before = median_ms(
        lambda: k_best_before(graph, weights.node, weights.edge, best, 3), max(3, repeat // 10)
    )
    ratio = t_three / t_one
    met = "met" if ratio <= K3_GOAL_RATIO else "NOT met"
    return (
        f"goal (issue 24): plan k=3 on {n} spaces {t_three:.1f} ms = {ratio:.1f} x the best path alone "
        f"({t_one:.2f} ms, same run); goal <= {K3_GOAL_MS:.0f} ms, i.e. <= {K3_GOAL_RATIO:.0f} x: {met}\n"
        f"                 k best paths {t_now:.1f} ms, before issue 24 {t_before:.1f} ms "
        f"({t_before / t_now:.1f} x faster, same paths in the same order)"
    )


def measure(n: int, rng: np.random.Generator, repeat: int) -> tuple[int, int, float, float, float, float]:
    """(spaces, hyperarcs, networkx, plan, SBT, plan k=3) for one building, times in [ms]."""
    building = synthetic_building(n, rng)
    graph = build_hypergraph(building)
    weights = compute_weights(graph, WeightsConfig(), NOW)
    exported = to_networkx(graph, weights)
    start, goal = building.spaces[0].global_id, building.spaces[-1].global_id
    one, three = PlannerConfig(alternatives=1), PlannerConfig(alternatives=3)

    best = plan(graph, weights, start, goal, one).best
    nx_path = nx.dijkstra_path(exported, start, goal)
    nx_weight = nx.path_weight(exported, nx_path, "weight") + exported.nodes[start]["weight"]
    if not np.isclose(nx_weight, best.total_weight):
        raise SystemExit(f"{n} spaces: networkx finds {nx_weight}, the planner {best.total_weight}")

    t_nx = median_ms(lambda: nx.dijkstra_path(exported, start, goal), repeat)
    t_plan = median_ms(lambda: plan(graph, weights, start, goal, one), repeat)
    s = graph.index[start]
    t_sbt = median_ms(lambda: shortest_sum_b_tree(graph, weights.node, weights.edge, s), repeat)
    t_k3 = median_ms(lambda: plan(graph, weights, start, goal, three), max(3, repeat // 10))
    return n, graph.n_edges, t_nx, t_plan, t_sbt, t_k3


def main(sizes: list[int], repeat: int, seed: int) -> None:
    """Time the queries and print the table."""
    compile_from_now()  # the compiled SBT, as the robot runs it (never the interpreted first calls)
    rng = np.random.default_rng(seed)
    header = (
        f"{'spaces':>7} {'hyperarcs':>9} {'networkx dijkstra_path [ms]':>28} {'birs plan [ms]':>15} "
        f"{'birs SBT, all nodes [ms]':>25} {'birs plan k=3 [ms]':>19} {'networkx / birs plan':>21} {'< 5 ms':>7}"
    )
    print("one query, south-west room to north-east room; baseline: networkx.dijkstra_path, same graph")
    print(header)
    print("-" * len(header))
    for size in sizes:
        n, arcs, t_nx, t_plan, t_sbt, t_k3 = measure(size, rng, repeat)
        print(
            f"{n:>7} {arcs:>9} {t_nx:>28.3f} {t_plan:>15.3f} {t_sbt:>25.3f} {t_k3:>19.1f} "
            f"{t_nx / t_plan:>20.1f}x {'yes' if t_plan < 5 else 'NO':>7}"
        )
    print(
        "(birs plan k=1: SBT stopped at the goal, path, waypoints, breakdown, warning; weights agree with networkx)"
    )
    print(k3_goal_row(10_000, np.random.default_rng(seed), repeat))


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[100, 1000, 10000])
    parser.add_argument("--repeat", type=int, default=30)
    parser.add_argument("--seed", type=int, default=7)
    args = parser.parse_args()
    main(args.sizes, args.repeat, args.seed)
