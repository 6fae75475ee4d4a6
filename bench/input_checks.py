"""Benchmark: what the checks of a hostile IFC cost, against parsing the file and reading the building.

For each model, in this process: ifcopenshell's parse alone (``ifcopenshell.open``, the baseline),
the checks ``bim/spf.open_spf`` adds to it (completeness, the parser's log, every attribute's type)
plus ``bim/placements.check_placements``, and the whole ``read_building`` (which includes them).
The type check screens the file's text in bulk with numpy (``bim/spf_screen.py``) and reads
through ifcopenshell's Python API (about 2 µs a value) only the instances the screen cannot pass
(none on the shared models); the goal is stated against the cold read: at most a quarter of it.
A read served from the building cache pays nothing.

    python bench/input_checks.py [--repeat N] [MODEL.ifc ...]
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from pathlib import Path

import ifcopenshell

from birs_core.bim.ifc_io import read_building
from birs_core.bim.placements import check_placements
from birs_core.bim.spf import open_spf

SHARED = Path(
    os.environ.get("BIRS_SHARED_IFC", Path(__file__).resolve().parents[1].parent / "shared" / "ifc")
)
DEFAULT_MODELS = ("smallhouse_revit2016.ifc", "Office_A_20110811.ifc", "AC20-Institute-Var-2.ifc")
GOAL_RATIO = 0.25  # checks / cold read_building


def _best(repeat: int, run: object) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        run()  # type: ignore[operator]
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("models", nargs="*", type=Path)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    models = args.models or [SHARED / m for m in DEFAULT_MODELS]
    print(
        f"{'model':32} {'parse [s]':>10} {'checked [s]':>12} {'checks/parse':>13} {'read [s]':>9} {'checks/read':>12}"
    )
    for path in models:
        parse = _best(args.repeat, lambda p=path: ifcopenshell.open(str(p)))
        checked = _best(args.repeat, lambda p=path: check_placements(open_spf(p), p))
        read = statistics.median(
            _best(1, lambda p=path: read_building(p)) for _ in range(max(1, args.repeat // 2))
        )
        checks = max(0.0, checked - parse)
        print(
            f"{path.name:32} {parse:10.2f} {checked:12.2f} {checks / parse:13.2f} {read:9.2f} {checks / read:12.3f}"
        )
    print(f"goal: checks/read <= {GOAL_RATIO}")


if __name__ == "__main__":
    main()
