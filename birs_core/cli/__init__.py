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
from typing import NoReturn

from birs_core import __version__
from birs_core.cli import crash_record
from birs_core.errors import BirsError

COMMAND_MODULES = (
    "birs_core.cli.extract",
    "birs_core.cli.sample",
    "birs_core.cli.site",
    "birs_core.cli.plan",
    "birs_core.cli.tour",
    "birs_core.cli.missions",
    "birs_core.cli.compare",
    "birs_core.cli.weights",
    "birs_core.cli.map",
    "birs_core.cli.robot",
    "birs_core.cli.simulate",
    "birs_core.cli.ros2_sim",
    "birs_core.cli.demo",
    "birs_core.cli.dashboard",
    "birs_core.cli.secure",
)
"""Subcommand modules, in the order ``birs --help`` lists them."""


PROG = "birs"


class OneLineParser(argparse.ArgumentParser):
    """argparse's parser, its errors one line on stderr (``birs: error: ...``, exit code 2) as every birs error.

    argparse prints the whole usage block before its error, six to eleven lines for ``birs plan``
    or ``birs robot``, where the README promises one line; ``--help`` still prints all of it. The
    subcommands' parsers are of this class too: ``add_subparsers`` gives them its parser's class.
    """

    def error(self, message: str) -> NoReturn:
        """Exit 2 with ``birs: error: message`` on one line, as :func:`main` prints a library error."""
        self.exit(2, f"{PROG}: error: {' '.join(message.split())}\n")


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The top-level parser with every subcommand registered, or only ``command`` when it names one.

    Each command module imports its stages (robot, dashboard, IFC writing: half a second in all),
    so ``main`` registers only the command it runs; ``birs --help`` and typos get them all.
    """
    parser = OneLineParser(
        prog=PROG,
        description="Building Information Robotic System: send a robot to a room by name.",
    )
    parser.add_argument("--version", action="version", version=f"birs {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    only = f"{__name__}.{command}"
    for name in (only,) if only in COMMAND_MODULES else COMMAND_MODULES:
        importlib.import_module(name).register(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run one ``birs`` command; returns the process exit code."""
    words = sys.argv[1:] if argv is None else list(argv)
    if argv is None:  # run as a program: a crash in compiled code leaves a record (cli/crash_record.py)
        earlier = crash_record.arm()
        if earlier:
            print(f"birs: note: {earlier}", file=sys.stderr)
    parser = build_parser(words[0] if words else None)
    args = parser.parse_args(words)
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
