"""Benchmark: localisation accuracy on the sample mission (CORRIDOR OUEST → CORRIDOR EST).

For each odometry source (wheels with Nav2's alpha defaults, wheels fused with the tracking
camera) and each seed, the whole mission runs in simulation and the estimate the robot drives on
(the last AMCL pose carried forward by odometry) is compared with the ground truth at every scan
after ``convergence_time``. Baseline, same runs: dead reckoning, the odometry alone from the true
start pose. Goal: AMCL RMSE under 0.05 m after convergence (Nav2 AMCL and Beluga: 0.03–0.07 m).

    python bench/localisation.py [--seeds 5]
"""

from __future__ import annotations

import argparse
import math

import numpy as np
from sample_mission import sample_mission

from birs_core.navigation.lidar import beam_angles
from birs_core.navigation.odometry import OdometryConfig, compose
from birs_core.navigation.simulation import Recorder, SimulationConfig, run_mission


def main(seeds: int) -> None:
    grid, waypoints, rooms = sample_mission()
    print(
        f"{'odometry':<8} {'seed':>4} {'reached':>7} {'AMCL rmse m':>11} {'max m':>7} {'yaw deg':>7} "
        f"{'dead-reck. rmse m':>17} {'ratio':>6}"
    )
    for name, odometry in (("wheel", OdometryConfig()), ("fused", OdometryConfig.fused())):
        config = SimulationConfig(odometry=odometry)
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
            dr = math.sqrt(float(np.mean(np.sum((dead[:, :2] - frames["truth"][keep, :2]) ** 2, axis=1))))
            loc = report.localisation
            amcl_rmse.append(loc.rmse_m)
            dr_rmse.append(dr)
            print(
                f"{name:<8} {seed:>4} {report.reached!s:>7} {loc.rmse_m:>11.3f} {loc.max_error_m:>7.3f} "
                f"{loc.heading_rmse_deg:>7.2f} {dr:>17.3f} {loc.rmse_m / dr:>6.2f}"
            )
        print(
            f"{name:<8} {'mean':>4} {'':>7} {np.mean(amcl_rmse):>11.3f} {'':>7} {'':>7} {np.mean(dr_rmse):>17.3f} "
            f"{np.mean(amcl_rmse) / np.mean(dr_rmse):>6.2f}"
        )
    print("goal: AMCL RMSE < 0.05 m after convergence")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5)
    main(parser.parse_args().seeds)
