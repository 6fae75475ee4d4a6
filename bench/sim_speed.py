"""Benchmark: simulation speed of the sample mission (CORRIDOR OUEST → CORRIDOR EST) at ``--speed max``.

Rows, measured in the same run after one warm-up (numba kernels loaded):

- ``birs``: the simulation as shipped: control at 50 Hz, lidar (720 beams) at 10 Hz, AMCL fed every
  scan and updating at its 0.25 m / 0.2 rad thresholds;
- ``baseline: lidar every step``: the same loop with a scan (and an AMCL call) at every 50 Hz
  control step, as a first simulation would do.

The speed factor is simulated time over wall time; goal: the sample mission at least 20× faster
than real time.

    python bench/sim_speed.py [--repeat 3]
"""

from __future__ import annotations

import argparse
import datetime as dt
import statistics

import numpy as np

from birs_core.bim.load import load_building
from birs_core.bim.rooms import resolve_space
from birs_core.bim.sample import default_sample_path
from birs_core.bim.site_status import effective_status
from birs_core.mapping.rasterize import rasterize_storey
from birs_core.navigation.mission import storey_rooms
from birs_core.navigation.simulation import SimulationConfig, run_mission
from birs_core.topology.build import build_hypergraph
from birs_core.topology.planner import PlannerConfig, plan
from birs_core.topology.weights import WeightsConfig, compute_weights


def main(repeat: int) -> None:
    building = load_building(default_sample_path())
    graph = build_hypergraph(building, effective_status(building, {}))
    weights = compute_weights(graph, WeightsConfig(), dt.date(2026, 12, 13))
    a, b = resolve_space(building, "CORRIDOR OUEST"), resolve_space(building, "CORRIDOR EST")
    path = plan(graph, weights, a.global_id, b.global_id, PlannerConfig(alternatives=1)).paths[0]
    grid = rasterize_storey(building, str(path.rooms[0].storey))
    rooms = storey_rooms(building, grid)
    variants = {
        "birs (lidar 10 Hz)": SimulationConfig(),
        "baseline: lidar every step (50 Hz)": SimulationConfig(lidar_rate=50.0),
    }
    run_mission(grid, path.waypoints, np.random.default_rng(0), rooms=rooms)  # warm-up
    results: dict[str, tuple[float, float, bool]] = {}
    for name, config in variants.items():
        walls, sims, ok = [], [], True
        for k in range(repeat):
            report = run_mission(grid, path.waypoints, np.random.default_rng(k), rooms=rooms, config=config)
            walls.append(report.wall_time_s)
            sims.append(report.sim_time_s)
            ok = ok and report.reached
        results[name] = (statistics.median(sims), statistics.median(walls), ok)
    base_wall = results["baseline: lidar every step (50 Hz)"][1]
    print(
        f"{'variant':<36} {'reached':>7} {'sim s':>7} {'wall s':>7} {'x real time':>11} {'vs baseline':>11}"
    )
    for name, (sim, wall, ok) in results.items():
        print(f"{name:<36} {ok!s:>7} {sim:>7.1f} {wall:>7.3f} {sim / wall:>11.1f} {base_wall / wall:>10.2f}x")
    print("goal: at least 20x faster than real time")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    main(parser.parse_args().repeat)
