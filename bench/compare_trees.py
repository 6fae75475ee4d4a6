"""Benchmark: a cold read with this checkout against a cold read with another version of BIRS.

``bench/extract.py`` compares BIRS with a naive baseline; this compares two versions of BIRS, to
tell whether a change made a read faster. On these shared machines the same read varies by
±10 % from minute to minute, more than most changes move it, so the two versions run in
alternating fresh processes (``--rounds`` each), each process reads the model once to warm up
and then ``--reads`` times, and its *fastest* read counts (the least disturbed); the table gives
the median over rounds of each version and their ratio.

Each process imports the version under test from ``PYTHONPATH`` and runs with its working
directory *outside* both trees: ``python -c`` puts the working directory before ``PYTHONPATH``
on ``sys.path``, so a process started in a checkout imports that checkout's ``birs_core``
whatever ``PYTHONPATH`` says (a comparison of a tree with itself, which once looked like "no
change" here).

    python bench/compare_trees.py BEFORE_TREE [--after TREE] [--rounds N] [--reads N] [MODEL.ifc ...]
        (after: this checkout; models: every one in ../shared/ifc, or in $BIRS_SHARED_IFC)

e.g. ``git archive main | tar -x -C /tmp/before; python bench/compare_trees.py /tmp/before``.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SHARED = Path(os.environ.get("BIRS_SHARED_IFC", REPO.parent / "shared" / "ifc"))
READ = """
import sys, time
from pathlib import Path
import birs_core
from birs_core.bim.ifc_io import read_building
path, reads = Path(sys.argv[1]), int(sys.argv[2])
read_building(path)
times = []
for _ in range(reads):
    start = time.perf_counter()
    read_building(path)
    times.append(time.perf_counter() - start)
print(min(times), birs_core.__file__)
"""


def fastest_read(tree: Path, model: Path, reads: int, cwd: Path) -> float:
    """The fastest of ``reads`` cold reads of ``model`` by the BIRS in ``tree``, in a fresh process."""
    env = {**os.environ, "PYTHONPATH": str(tree)}
    done = subprocess.run(
        [sys.executable, "-c", READ, str(model), str(reads)],
        env=env, cwd=cwd, capture_output=True, text=True, check=True,
    )  # fmt: skip
    seconds, imported = done.stdout.split()
    if not Path(imported).resolve().is_relative_to(tree.resolve()):
        raise SystemExit(f"compare_trees: a process meant for {tree} imported {imported}")
    return float(seconds)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("before", type=Path, help="the other version's source tree (the baseline)")
    parser.add_argument("models", nargs="*", type=Path)
    parser.add_argument("--after", type=Path, default=REPO, help="the version under test (this checkout)")
    parser.add_argument("--rounds", type=int, default=6)
    parser.add_argument("--reads", type=int, default=10)
    args = parser.parse_intermixed_args()
    models = args.models or sorted(SHARED.glob("*.ifc"))
    if not models:
        parser.error(f"no IFC models in {SHARED}: name them or set BIRS_SHARED_IFC")
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs; "
          f"{args.rounds} rounds, the fastest of {args.reads} reads each")  # fmt: skip
    print(f"{'model':36} {'before [ms]':>12} {'after [ms]':>11} {'after/before':>13}")
    with tempfile.TemporaryDirectory(prefix="birs-compare-") as elsewhere:
        os.environ["BIRS_CACHE_DIR"] = elsewhere  # no cache is read, but none is left either
        for model in models:
            times: dict[Path, list[float]] = {args.before: [], args.after: []}
            for _ in range(max(args.rounds, 1)):
                for tree, found in times.items():
                    found.append(fastest_read(tree, model, max(args.reads, 1), Path(elsewhere)))
            before, after = (statistics.median(times[t]) * 1000 for t in (args.before, args.after))
            print(f"{model.name[:36]:36} {before:12.1f} {after:11.1f} {after / before:13.3f}")


if __name__ == "__main__":
    main()
