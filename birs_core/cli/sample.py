"""``birs sample [OUT.ifc]``: write the sample building of ``docs/sample-building.md``.

Without an argument it makes sure the cached copy exists and prints its path, so scripts can
run ``birs extract "$(birs sample)"``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from birs_core.bim.sample import default_sample_path, write_sample_building
from birs_core.errors import BirsError


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add the ``sample`` subcommand."""
    parser = subparsers.add_parser(
        "sample",
        help="write the sample building (IFC4)",
        description="Write the sample building to OUT.ifc, or print the path of the cached copy.",
    )
    parser.add_argument(
        "out",
        nargs="?",
        type=Path,
        metavar="OUT.ifc",
        help="where to write it (default: the cached copy in $BIRS_CACHE_DIR or ~/.cache/birs)",
    )
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Write or locate the sample and print its path; exit code 0."""
    out: Path | None = args.out
    try:
        path = default_sample_path() if out is None else write_sample_building(out)
    except OSError as exc:
        where = out if out is not None else "the cache folder"
        raise BirsError(f"cannot write the sample building to {where}: {exc.strerror or exc}") from exc
    print(path)
    return 0
