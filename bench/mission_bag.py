"""Benchmark: what recording a mission's ROS 2 bag costs the control loop (issue 23, item 1).

The mission service drives CORRIDOR OUEST → CORRIDOR EST on the sample building, paced at the
simulated Jackal's 50 Hz in wall-clock time as ``birs robot`` runs it, once without a bag
(``--bag-max-mb 0``) and once with one. Reported: what handing each cycle to the bag costs the
loop thread (``Recorder.sample``: median, 99th percentile, worst), the whole cycle's time, and
what the mission's end costs the loop (the record, and the bag's close handed to its thread).
Goal: at most 1 ms a cycle on the loop thread.

    PYTHONPATH=. python bench/mission_bag.py [--cycles 1000]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

from birs_core.robot.config import RobotConfig
from birs_core.robot.mission_bag import BagConfig
from birs_core.robot.service import MissionService

PERIOD = 0.02  # the simulated Jackal's control period, in wall-clock time at --speed 1 [s]


def measure(bag: BagConfig, cycles: int, folder: Path) -> dict[str, float]:
    """One mission, ``cycles`` cycles at most; the costs on the loop thread [s]."""
    service = MissionService(
        RobotConfig(start_room="CORRIDOR OUEST", site=folder / "bench.site.json", record_scans=False, bag=bag)
    )
    recorder = service._recorder
    sample, close = recorder.sample, recorder.close
    samples: list[float] = []
    closes: list[float] = []

    def timed_sample(*args: Any) -> None:
        began = time.perf_counter()
        sample(*args)
        samples.append(time.perf_counter() - began)

    def timed_close(*args: Any, **kwargs: Any) -> None:
        began = time.perf_counter()
        close(*args, **kwargs)
        closes.append(time.perf_counter() - began)

    recorder.sample, recorder.close = timed_sample, timed_close  # type: ignore[method-assign]
    service.goal({"v": 1, "to": "CORRIDOR EST"})
    steps: list[float] = []
    due = time.perf_counter()
    try:
        for _ in range(cycles):
            began = time.perf_counter()
            service.cycle()
            steps.append(time.perf_counter() - began)
            if len(closes) > 1:  # the first close is the goal's start, with no mission before it
                break
            due += PERIOD
            time.sleep(max(due - time.perf_counter(), 0.0))
    finally:
        service.close()
    s, c = np.array(samples), np.array(steps)
    return {
        "sample_median": float(np.median(s)),
        "sample_p99": float(np.percentile(s, 99)),
        "sample_max": float(s.max()),
        "cycle_median": float(np.median(c)),
        "cycle_p99": float(np.percentile(c, 99)),
        "end": closes[1] if len(closes) > 1 else float("nan"),  # [0]: the goal's start, nothing to close
    }


def main(cycles: int) -> None:
    """Print the costs without and with a bag."""
    with tempfile.TemporaryDirectory() as folder:
        for name, bag in (("no bag", BagConfig(max_mb=0)), ("bag", BagConfig())):
            r = measure(bag, cycles, Path(folder))
            print(
                f"{name:7s} hand-over median {r['sample_median'] * 1e6:6.1f} us, p99 {r['sample_p99'] * 1e6:6.1f} us, "
                f"max {r['sample_max'] * 1e6:7.1f} us | cycle median {r['cycle_median'] * 1e3:.2f} ms, "
                f"p99 {r['cycle_p99'] * 1e3:.2f} ms | mission end {r['end'] * 1e3:.1f} ms"
            )


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cycles", type=int, default=3000, help="cycles at most per mission (default: %(default)s)")
    main(parser.parse_args().cycles)
