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
import statistics

import numpy as np
from sample_mission import sample_mission

from birs_core.navigation.simulation import SimulationConfig, run_mission


def main(repeat: int) -> None:
    grid, waypoints, rooms = sample_mission()
    variants = {
        "birs (lidar 10 Hz)": SimulationConfig(),
        "baseline: lidar every step (50 Hz)": SimulationConfig(lidar_rate=50.0),
    }
    run_mission(grid, waypoints, np.random.default_rng(0), rooms=rooms)  # warm-up
    results: dict[str, tuple[float, float, bool]] = {}
    for name, config in variants.items():
        walls, sims, ok = [], [], True
        for k in range(repeat):
            report = run_mission(grid, waypoints, np.random.default_rng(k), rooms=rooms, config=config)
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
