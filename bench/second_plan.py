"""Benchmark: a second ``birs plan`` on a shared model, the whole process, beside what any process pays.

Issue 12's goal: with the building model in the per-user cache (the first run writes it), a
second ``birs plan`` on AC20-Institute returns in under 1 s. The command is run as the supervisor
runs it, a fresh process each time; the baselines, run alternately with it in the same session:

* ``python -c pass``: the interpreter's start;
* ``python -c "import numpy, numba"``: what a process that plans with the compiled SBT cannot
  avoid importing. ``ratio`` is the plan's time over this one: below 1 since the command runs the
  SBT interpreted and never imports numba (``birs_core.kernel_tier``); it was 3.2–3.4 before.

The rooms are the first pair of rooms on one storey that the planner joins (found in this process
from the cached model). Figures are the median of ``--repeat`` runs after one warm-up each.

    python bench/second_plan.py [models ...] [--repeat 5]
"""

from __future__ import annotations

import argparse
import datetime as dt
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

from birs_core.bim.load import load_building
from birs_core.bim.model import Building, Space
from birs_core.topology.errors import TopologyError
from birs_core.topology.site_plan import plan_goal, weigh_site
from birs_core.topology.weights import WeightsConfig

SHARED = Path(os.environ.get("BIRS_SHARED_IFC", Path(__file__).resolve().parents[2] / "shared" / "ifc"))
DEFAULT = [SHARED / "AC20-Institute-Var-2.ifc"]
GOAL_S = 1.0


def joined_pair(building: Building) -> tuple[Space, Space] | None:
    """Two rooms on one storey with a path between them, or None when no two are joined."""
    site = weigh_site(building, {}, WeightsConfig(), dt.date.today())
    for storey in building.storeys:
        spaces = building.spaces_on(storey.global_id)
        for goal in spaces[1:]:
            try:
                plan_goal(site, spaces[0], goal, dt.date.today())
            except TopologyError:
                continue
            return spaces[0], goal
    return None


def run(argv: list[str]) -> float:
    """Wall-clock seconds of one process; it must succeed."""
    began = time.perf_counter()
    done = subprocess.run(argv, capture_output=True, check=False)
    seconds = time.perf_counter() - began
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(argv)} failed: {done.stderr.decode(errors='replace')[-500:]}")
    return seconds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("models", nargs="*", type=Path, default=DEFAULT)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    load = os.getloadavg()[0]
    print(f"load average {load:.1f} on {os.cpu_count()} CPUs; median of {args.repeat} fresh processes")
    header = f"{'model':<36} {'plan [s]':>9} {'python [s]':>11} {'numba [s]':>10} {'ratio':>6}  goal < {GOAL_S:g} s"
    print(header)
    print("-" * len(header))
    python = sys.executable
    for model in args.models:
        pair = joined_pair(load_building(model))  # also writes the cache the plans read
        if pair is None:
            print(f"{model.name:<36} no two rooms on one storey are joined: nothing to plan")
            continue
        start, goal = pair
        plan = [
            python,
            "-m",
            "birs_core",
            "plan",
            str(model),
            "--from",
            start.global_id,
            "--to",
            goal.global_id,
        ]
        commands = {
            "plan": plan,
            "python": [python, "-c", "pass"],
            "numba": [python, "-c", "import numpy, numba"],
        }
        for argv in commands.values():
            run(argv)  # warm-up: disk caches, numba's index
        times: dict[str, list[float]] = {name: [] for name in commands}
        for _ in range(args.repeat):
            for name, argv in commands.items():
                times[name].append(run(argv))
        plan_s, python_s, numba_s = (statistics.median(times[n]) for n in ("plan", "python", "numba"))
        verdict = "ok" if plan_s < GOAL_S else "MISSED"
        print(
            f"{model.name:<36} {plan_s:9.2f} {python_s:11.2f} {numba_s:10.2f} {plan_s / numba_s:6.2f}  {verdict}"
        )


if __name__ == "__main__":
    main()
