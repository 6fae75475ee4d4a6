"""The robot compiles (or loads) every numba kernel before it serves, so no first query waits for one.

A fresh install compiled the planner in the robot's first plan query for 7 s, beyond the
dashboard's 5 s query timeout (the browser test that failed on a fresh clone). Each check runs in
a fresh interpreter: in this one, earlier tests have called the kernels already.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
KERNELS = {
    "birs_core.topology.sbt": ["_sbt_kernel", "_walk_back"],
    "birs_core.topology.kpaths": ["_spur_kernel"],
    "birs_core.topology.tours": [
        "_held_karp_kernel",
        "_nearest_kernel",
        "_local_search_kernel",
        "_iterated_kernel",
    ],
    "birs_core.navigation.astar": ["_search", "_smooth"],
    "birs_core.navigation.likelihood_field": ["_weigh"],
    "birs_core.mapping.costmap": ["_DISTANCE_LOOKUP"],
}


def python(*args: str) -> subprocess.CompletedProcess[str]:
    """``python *args`` in a fresh interpreter at the repository's root; it must succeed."""
    done = subprocess.run(
        [sys.executable, *args], capture_output=True, text=True, cwd=REPO, timeout=600, check=False
    )
    assert done.returncode == 0, done.stderr[-2000:]
    return done


def compiled_after(site: Path, *then: str) -> dict[str, int]:
    """How many signatures each kernel of :data:`KERNELS` holds once a fresh interpreter has built
    the robot's service on the sample building (site file ``site``) and run the lines ``then``."""
    program = [
        "import importlib, json",
        "from pathlib import Path",
        "from birs_core.robot.config import RobotConfig",
        "from birs_core.robot.service import MissionService",
        f"service = MissionService(RobotConfig(site=Path({str(site)!r})))",
        *then,
        "service.close()",
        f"kernels = {KERNELS!r}",
        # a TieredKernel holds numba's dispatcher once it has compiled, None before
        "dispatchers = {f'{m}.{k}': getattr(getattr(importlib.import_module(m), k), 'dispatcher',"
        " getattr(importlib.import_module(m), k)) for m, ks in kernels.items() for k in ks}",
        "counts = {k: 0 if d is None else len(d.signatures) for k, d in dispatchers.items()}",
        "print(json.dumps(counts))",
    ]
    done = python("-c", "\n".join(program))
    counts: dict[str, int] = json.loads(done.stdout.strip().splitlines()[-1])
    return counts


def test_the_service_warms_every_kernel_before_it_serves(tmp_path: Path) -> None:
    counts = compiled_after(tmp_path / "site.json", "seconds = service.warm_up()", "assert seconds > 0")
    assert counts and all(n >= 1 for n in counts.values()), counts


def test_nothing_is_compiled_without_it(tmp_path: Path) -> None:
    """The check above means something: building the service alone leaves the planner cold."""
    counts = compiled_after(tmp_path / "site.json")
    assert counts["birs_core.topology.sbt._sbt_kernel"] == 0
    assert counts["birs_core.navigation.astar._search"] == 0


def test_setup_runs_it_once_on_the_sample_building() -> None:
    done = python("-m", "birs_core.robot.warmup")
    assert "planner and navigation kernels ready in" in done.stderr
    # a first start says what it does while it compiles (issue 25 item 8): each step, in words
    steps = [line for line in done.stderr.splitlines() if line.startswith("birs warm-up: compiling ")]
    assert [line.split(":")[1].strip() for line in steps] == ["compiling 1 of 4", "compiling 2 of 4",
                                                               "compiling 3 of 4", "compiling 4 of 4"]  # fmt: skip
    assert "warmup" in (REPO / "scripts" / "setup.sh").read_text(encoding="utf-8")
