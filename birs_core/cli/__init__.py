"""The ``birs`` command line.

Each subcommand lives in its own module with ``register(subparsers)``, which adds a parser
whose ``func`` default takes the parsed arguments and returns the exit code. Library errors
(:class:`~birs_core.errors.BirsError`) become one line on stderr and exit code 2.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from collections.abc import Sequence

from birs_core import __version__
from birs_core.errors import BirsError

COMMAND_MODULES = (
    "birs_core.cli.extract",
    "birs_core.cli.sample",
    "birs_core.cli.site",
    "birs_core.cli.plan",
    "birs_core.cli.weights",
    "birs_core.cli.map",
    "birs_core.cli.robot",
    "birs_core.cli.simulate",
    "birs_core.cli.ros2_sim",
    "birs_core.cli.demo",
    "birs_core.cli.dashboard",
)
"""Subcommand modules, in the order ``birs --help`` lists them."""


def build_parser() -> argparse.ArgumentParser:
    """The top-level parser with every subcommand registered."""
    parser = argparse.ArgumentParser(
        prog="birs",
        description="Building Information Robotic System: send a robot to a room by name.",
    )
    parser.add_argument("--version", action="version", version=f"birs {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name in COMMAND_MODULES:
        importlib.import_module(name).register(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run one ``birs`` command; returns the process exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        code: int = args.func(args)
    except BirsError as exc:
        print(f"birs: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("birs: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # the reader went away (``birs plan ... | head``): stop quietly, as Unix tools do
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141
    return code


if __name__ == "__main__":
    sys.exit(main())
