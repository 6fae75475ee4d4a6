"""Benchmark: localisation accuracy on the sample mission and along a 34 m glass corridor.

Missions: the sample building's CORRIDOR OUEST → CORRIDOR EST, and Lobby W → Lobby E along the
glass corridor of issue 22, item 8 (``tests/mapping/synthetic_ifc.glass_corridor_model``: one
long side a curtain wall with meeting rooms, or the street, behind it; the other an opaque
wall). For each mission, odometry source (wheels with Nav2's alpha defaults, wheels fused with
the tracking camera), laser field and seed, the whole mission runs in simulation and the
estimate the robot drives on (the last AMCL pose carried forward by odometry) is compared with
the ground truth at every scan after ``convergence_time``. Baselines, same runs: the ``nav2``
field (an endpoint inside a wall scores as a hit: ``laser_surface_distance=False``, the
configuration before issue 22 item 8) against BIRS's ``surface`` field, and dead reckoning, the
odometry alone from the true start pose. Goal: AMCL RMSE under 0.05 m after convergence (Nav2
AMCL and Beluga: 0.03–0.07 m), the glass corridor too.

    PYTHONPATH=. python bench/localisation.py [--seeds 5] [--missions sample glass street]
        [--odometry fused wheel]
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import tempfile
from collections.abc import Callable
from pathlib import Path

import numpy as np
from sample_mission import sample_mission

from birs_core.navigation.lidar import beam_angles
from birs_core.navigation.navigator import default_amcl
from birs_core.navigation.odometry import OdometryConfig, compose
from birs_core.navigation.simulation import Recorder, SimulationConfig, run_mission
from tests.navigation.glass_corridor import Mission, glass_corridor_mission

ODOMETRY: dict[str, Callable[[], OdometryConfig]] = {"wheel": OdometryConfig, "fused": OdometryConfig.fused}
FIELDS = {"nav2": False, "surface": True}  # laser_surface_distance


def missions(names: list[str], folder: Path) -> dict[str, Mission]:
    """The missions by name: ``sample``, ``glass`` (meeting rooms behind the glass), ``street``."""
    found: dict[str, Mission] = {}
    for name in names:
        if name == "sample":
            found[name] = sample_mission()
        else:
            found[name] = glass_corridor_mission(folder / f"{name}.ifc", rooms_behind=name == "glass")
    return found


def main(seeds: int, names: list[str], odometries: list[str]) -> None:
    with tempfile.TemporaryDirectory() as folder:
        chosen = missions(names, Path(folder))
    print(
        f"{'mission':<7} {'odometry':<8} {'field':<7} {'seed':>4} {'reached':>7} {'AMCL rmse m':>11} "
        f"{'max m':>7} {'yaw deg':>7} {'dead-reck. rmse m':>17} {'ratio':>6}"
    )
    for mission, (grid, waypoints, rooms) in chosen.items():
        for name in odometries:
            odometry = ODOMETRY[name]()
            for field, surface in FIELDS.items():
                amcl = dataclasses.replace(default_amcl(odometry), laser_surface_distance=surface)
                config = SimulationConfig(odometry=odometry, amcl=amcl)
                amcl_rmse, dr_rmse = [], []
                for seed in range(seeds):
                    recorder = Recorder(beam_angles(config.lidar), 0)
                    report = run_mission(
                        grid,
                        waypoints,
                        np.random.default_rng(seed),
                        rooms=rooms,
                        config=config,
                        recorder=recorder,
                    )
                    frames = recorder.arrays()
                    keep = np.asarray(frames["t"], dtype=np.float64) >= config.convergence_time
                    start = frames["truth"][0]
                    dead = np.array([compose(start, o) for o in frames["odometry"][keep]])
                    truth = np.asarray(frames["truth"], dtype=np.float64)[keep, :2]
                    dr = math.sqrt(float(np.mean(np.sum((dead[:, :2] - truth) ** 2, axis=1))))
                    loc = report.localisation
                    amcl_rmse.append(loc.rmse_m)
                    dr_rmse.append(dr)
                    print(
                        f"{mission:<7} {name:<8} {field:<7} {seed:>4} {report.reached!s:>7} "
                        f"{loc.rmse_m:>11.3f} {loc.max_error_m:>7.3f} {loc.heading_rmse_deg:>7.2f} "
                        f"{dr:>17.3f} {loc.rmse_m / dr:>6.2f}",
                        flush=True,
                    )
                mean, spread = np.mean(amcl_rmse), (min(amcl_rmse), max(amcl_rmse))
                print(
                    f"{mission:<7} {name:<8} {field:<7} {'mean':>4} {'':>7} {mean:>11.3f} "
                    f"{'':>7} {'':>7} {np.mean(dr_rmse):>17.3f} {mean / np.mean(dr_rmse):>6.2f}"
                    f"   ({spread[0]:.3f}-{spread[1]:.3f})",
                    flush=True,
                )
    print("goal: AMCL RMSE < 0.05 m after convergence")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument(
        "--missions", nargs="+", choices=["sample", "glass", "street"], default=["sample", "glass", "street"]
    )
    parser.add_argument("--odometry", nargs="+", choices=sorted(ODOMETRY), default=["fused", "wheel"])
    args = parser.parse_args()
    main(args.seeds, args.missions, args.odometry)
