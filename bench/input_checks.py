"""Benchmark: what the checks of a hostile IFC cost, against parsing the file and reading the building.

For each model, in this process: ifcopenshell's parse alone (``ifcopenshell.open``, the baseline);
the checks ``bim/spf.open_spf`` adds to it (completeness, the parser's log, every attribute's type)
plus ``bim/placements.check_placements``, run as ``open_spf`` runs them, the type check's text
screen in a thread beside the parse (``bim/early_screen.py``), and, for comparison in the same
run, one after the other (the parse, then the screen and the rest); the screen alone
(``spf_screen.screen_text``, CPU seconds); and the whole ``read_building`` (which includes the
checks). The screen reads through ifcopenshell's Python API (about 2 µs a value) only the
instances it cannot pass (none on the shared models); the goal is stated against the cold read:
at most a quarter of it. A read served from the building cache pays nothing.

    python bench/input_checks.py [--repeat N] [MODEL.ifc ...]
        (default: smallhouse, Office_A and AC20-Institute from ../shared/ifc or $BIRS_SHARED_IFC)
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from collections.abc import Callable
from pathlib import Path

import ifcopenshell

from birs_core.bim.ifc_io import read_building
from birs_core.bim.placements import check_placements
from birs_core.bim.spf import open_spf
from birs_core.bim.spf_screen import screen_text
from birs_core.bim.typecheck import check_types

SHARED = Path(
    os.environ.get("BIRS_SHARED_IFC", Path(__file__).resolve().parents[1].parent / "shared" / "ifc")
)
DEFAULT_MODELS = ("smallhouse_revit2016.ifc", "Office_A_20110811.ifc", "AC20-Institute-Var-2.ifc")
GOAL_RATIO = 0.25  # checks / cold read_building


def _best(repeat: int, run: Callable[[], object], clock: Callable[[], float] = time.perf_counter) -> float:
    times = []
    for _ in range(repeat):
        start = clock()
        run()
        times.append(clock() - start)
    return min(times)


def _serial(path: Path) -> None:
    """The checks one after the other, as before the screen ran beside the parse."""
    ifc = ifcopenshell.open(str(path))
    check_types(ifc, path, path.read_bytes())
    check_placements(ifc, path)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("models", nargs="*", type=Path)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    models = args.models or [SHARED / m for m in DEFAULT_MODELS]
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs; best of {args.repeat}")
    print(
        f"{'model':32} {'parse [s]':>10} {'checks [s]':>11} {'serial [s]':>11} {'screen CPU':>11} "
        f"{'read [s]':>9} {'checks/read':>12} {'serial/read':>12}"
    )
    for path in models:
        parse = _best(args.repeat, lambda p=path: ifcopenshell.open(str(p)))
        checked = _best(args.repeat, lambda p=path: check_placements(open_spf(p), p))
        serial = _best(args.repeat, lambda p=path: _serial(p))
        data, schema = path.read_bytes(), str(ifcopenshell.open(str(path)).schema_identifier)
        screen = _best(args.repeat, lambda d=data, s=schema: screen_text(d, s), time.process_time)
        read = statistics.median(
            _best(1, lambda p=path: read_building(p)) for _ in range(max(1, args.repeat // 2))
        )
        checks, before = max(0.0, checked - parse), max(0.0, serial - parse)
        print(
            f"{path.name:32} {parse:10.3f} {checks:11.3f} {before:11.3f} {screen:11.3f} "
            f"{read:9.2f} {checks / read:12.3f} {before / read:12.3f}"
        )
    print(f"goal: checks/read <= {GOAL_RATIO}; checks and serial: seconds beyond the parse")


if __name__ == "__main__":
    main()
