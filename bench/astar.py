"""Benchmark: A* corner to corner on a 2000 x 2000 costmap (100 m x 100 m at 0.05 m).

Baseline, measured in the same run on the same weights: ``pyastar2d`` (C++ A* with
``std::priority_queue``, 8-connected). Its weights are the step factors of BIRS's cost model,
``1 + cost_weight * c / 252`` (blocked cells infinite); pyastar2d charges a diagonal step the same
as a straight one and uses the Chebyshev heuristic, so both searches see the same costmap but not
exactly the same metric (path costs are printed under BIRS's model for both).

Two maps: a building floor (8 m rooms on a grid, 0.15 m walls with 1 m doors, seeded clutter,
inflated as Nav2's inflation layer does) and an open floor (no obstacles, the easy case).

Issue 24's goal: ``astar_cells`` on the building floor in 50 ms or less where pyastar2d took 187 ms,
i.e. at least 3.74 times as fast as pyastar2d in the same run (the ratio decides, so that a loaded
machine does not), at the same path cost as BIRS's A* before issue 24
(``tests/navigation/astar_reference.py``, also timed in the same run: it took 84 ms).

    PYTHONPATH=. python bench/astar.py [--repeat 5] [--seed 0]
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from functools import partial

import numpy as np
import numpy.typing as npt
import pyastar2d
from scipy import ndimage

from birs_core.navigation.astar import AStarConfig, astar_cells, path_cost, plan_world

RESOLUTION = 0.05  # [m]
SIZE = 2000  # cells per side
GOAL_MS = 50.0  # issue 24: astar_cells on the building floor [ms] ...
GOAL_RATIO = 187.0 / GOAL_MS  # ... when pyastar2d took 187 ms: pyastar2d's time / ours at least this


def inflate(lethal: npt.NDArray[np.bool_], resolution: float) -> npt.NDArray[np.uint8]:
    """Nav2-like inflation: 254 on obstacles, 253 within the inscribed radius, then exponential decay."""
    inscribed = 0.25  # Jackal inscribed radius [m]
    inflation_radius = 0.55  # [m]
    scaling = 3.0  # Nav2 cost_scaling_factor [1/m]
    d = ndimage.distance_transform_edt(~lethal) * resolution
    cost = np.where(d <= inflation_radius, 252.0 * np.exp(-scaling * (d - inscribed)), 0.0)
    out = np.clip(cost, 0, 252).astype(np.uint8)
    out[d <= inscribed] = 253
    out[lethal] = 254
    return out


def building_floor(seed: int) -> npt.NDArray[np.uint8]:
    """A ``(2000, 2000) uint8`` Nav2 costmap of a floor of 8 m rooms with doors and clutter."""
    rng = np.random.default_rng(seed)
    lethal = np.zeros((SIZE, SIZE), bool)
    wall = 3  # 0.15 m
    room = 160  # 8 m
    door = 20  # 1 m
    lethal[:wall] = lethal[-wall:] = True
    lethal[:, :wall] = lethal[:, -wall:] = True
    for k in range(room, SIZE - wall, room):
        lethal[k : k + wall, :] = True
        lethal[:, k : k + wall] = True
    # a door in every wall segment between two rooms, at a random place along it
    for k in range(room, SIZE - wall, room):
        for s in range(0, SIZE, room):
            for axis in (0, 1):
                at = s + int(rng.integers(30, room - 30 - door))
                if axis == 0:
                    lethal[k : k + wall, at : at + door] = False
                else:
                    lethal[at : at + door, k : k + wall] = False
    # clutter: boxes up to 1 m
    for _ in range(600):
        x, y = rng.integers(10, SIZE - 30, 2)
        w, h = rng.integers(4, 20, 2)
        lethal[y : y + h, x : x + w] = True
    return inflate(lethal, RESOLUTION)


def open_floor() -> npt.NDArray[np.uint8]:
    lethal = np.zeros((SIZE, SIZE), bool)
    lethal[:3] = lethal[-3:] = True
    lethal[:, :3] = lethal[:, -3:] = True
    return inflate(lethal, RESOLUTION)


def timed(fn: Callable[[], object], repeat: int) -> tuple[float, object]:
    times = []
    result: object = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t0)
    return min(times), result


def free_corner(cost: npt.NDArray[np.uint8], corner: tuple[int, int]) -> tuple[int, int]:
    """The zero-cost cell of the largest traversable region nearest to a corner ``(ix, iy)``."""
    label, _ = ndimage.label(cost < 253)
    largest = np.argmax(np.bincount(label.ravel())[1:]) + 1
    iy, ix = np.nonzero((cost == 0) & (label == largest))
    k = int(np.argmin((ix - corner[0]) ** 2 + (iy - corner[1]) ** 2))
    return int(ix[k]), int(iy[k])


def main(repeat: int, seed: int) -> None:
    config = AStarConfig()
    factor = (1.0 + config.cost_weight * np.arange(256) / 252.0).astype(np.float32)
    factor[config.lethal_threshold :] = np.inf
    print(f"A* corner to corner, {SIZE} x {SIZE} cells at {RESOLUTION} m, best of {repeat} runs (wall clock)")
    print(f"{'map':<10} {'planner':<22} {'time [ms]':>10} {'points':>7} {'cost':>9} {'ratio':>7}")
    for name, cost in (("building", building_floor(seed)), ("open", open_floor())):
        start = free_corner(cost, (0, 0))
        goal = free_corner(cost, (SIZE - 1, SIZE - 1))
        astar_cells(cost, start, goal, config)  # JIT warm-up (cached on disk after the first run)
        s_ij, g_ij = (start[1], start[0]), (goal[1], goal[0])  # pyastar2d takes (row, column)
        weights = factor[cost]
        t_base, base = timed(partial(pyastar2d.astar_path, weights, s_ij, g_ij, allow_diagonal=True), repeat)
        t_ours, ours = timed(partial(astar_cells, cost, start, goal, config), repeat)
        xy0 = (np.asarray(start) + 0.5) * RESOLUTION
        xy1 = (np.asarray(goal) + 0.5) * RESOLUTION
        t_world, world = timed(partial(plan_world, cost, RESOLUTION, (0.0, 0.0), xy0, xy1, config), repeat)
        base_cells = np.asarray(base)[:, ::-1]
        ours_cells = np.asarray(ours)
        rows = (
            ("pyastar2d (baseline)", t_base, base_cells, len(base_cells)),
            ("birs astar_cells", t_ours, ours_cells, len(ours_cells)),
            ("birs plan_world+smooth", t_world, ours_cells, len(np.asarray(world))),
        )
        for label, t, cells, points in rows:
            c = path_cost(cost, cells, config)
            print(f"{name:<10} {label:<22} {t * 1e3:10.1f} {points:7d} {c:9.1f} {t_base / t:7.2f}")
    print("cost: of the A* cell path under BIRS's model [cells]; points: path length in cells or waypoints")
    print("ratio = baseline time / this time (> 1 is faster than pyastar2d); goal: < 100 ms and ratio >= 1")
    print(issue24_row(building_floor(seed), config, repeat))


def issue24_row(cost: npt.NDArray[np.uint8], config: AStarConfig, repeat: int) -> str:
    """Issue 24's goal on the building floor, against pyastar2d and BIRS's A* before issue 24."""
    # the previous A* lives with the tests: the repository's root must be on the path (PYTHONPATH=.)
    from tests.navigation import astar_reference as before

    start = free_corner(cost, (0, 0))
    goal = free_corner(cost, (SIZE - 1, SIZE - 1))
    factor = (1.0 + config.cost_weight * np.arange(256) / 252.0).astype(np.float32)
    factor[config.lethal_threshold :] = np.inf
    weights = factor[cost]
    old_config = before.AStarConfig(config.allow_diagonal, config.cost_weight, config.lethal_threshold)
    before.astar_cells(cost, start, goal, old_config)  # JIT warm-up
    t_base, _ = timed(
        partial(pyastar2d.astar_path, weights, (start[1], start[0]), (goal[1], goal[0]), allow_diagonal=True),
        repeat,
    )
    t_before, old = timed(partial(before.astar_cells, cost, start, goal, old_config), repeat)
    t_now, new = timed(partial(astar_cells, cost, start, goal, config), repeat)
    c_old, c_new = path_cost(cost, np.asarray(old), config), path_cost(cost, np.asarray(new), config)
    same = "the same path cost" if abs(c_new - c_old) <= 1e-6 * c_old else f"COST {c_new} != {c_old}"
    ratio = t_base / t_now
    met = "met" if ratio >= GOAL_RATIO else "NOT met"
    return (
        f"goal (issue 24): building astar_cells {t_now * 1e3:.1f} ms, pyastar2d {t_base * 1e3:.1f} ms "
        f"(same run): {ratio:.2f} x; goal <= {GOAL_MS:.0f} ms, i.e. >= {GOAL_RATIO:.2f} x: {met}\n"
        f"                 BIRS A* before issue 24 {t_before * 1e3:.1f} ms: now {t_now / t_before:.2f} of it, "
        f"{same} ({c_new:.1f})"
    )


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    main(args.repeat, args.seed)
