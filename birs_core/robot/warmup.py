"""``python -m birs_core.robot.warmup``: compile the robot's numba kernels once, on the sample building.

``scripts/setup.sh`` runs it after installing, so that numba's cache (``__pycache__`` beside the
code) holds the planner, A* and AMCL kernels before a robot's first query waits for them
(``robot/kernels.py`` says why and which). It builds a whole :class:`MissionService` and calls
its :meth:`~birs_core.robot.service.MissionService.warm_up`; the service is imported inside
:func:`main`, as the service itself imports only :mod:`birs_core.robot.kernels`, never this module.
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

from birs_core.errors import BirsError
from birs_core.robot.kernels import warm_kernels

__all__ = ["main", "warm_kernels"]


def main() -> int:
    """Warm the kernels on the bundled sample building (``scripts/setup.sh`` runs it once)."""
    from birs_core.robot.config import RobotConfig
    from birs_core.robot.service import MissionService

    def say(step: str) -> None:
        so_far = time.perf_counter() - began
        print(f"birs warm-up: compiling {step} ({so_far:.0f} s so far)", file=sys.stderr, flush=True)

    began = time.perf_counter()
    print("birs warm-up: reading the sample building, then compiling the robot's fast code once "
          "(about a minute the first time, seconds after)", file=sys.stderr, flush=True)  # fmt: skip
    with tempfile.TemporaryDirectory(prefix="birs-warmup-") as folder:
        try:
            service = MissionService(RobotConfig(site=Path(folder) / "site.json"))
            try:
                service.warm_up(say)
            finally:
                service.close()
        except BirsError as exc:
            print(f"birs warm-up: {exc}", file=sys.stderr)
            return 2
    print(
        f"birs warm-up: planner and navigation kernels ready in {time.perf_counter() - began:.1f} s",
        file=sys.stderr,
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
