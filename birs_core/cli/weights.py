"""``birs weights``: print the paper's weights file, or check one and print what it amounts to."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from birs_core.topology.weights_file import default_weights_text, dump_weights, load_weights

__all__ = ["register", "run"]


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``birs weights``."""
    parser = subparsers.add_parser(
        "weights",
        help="print the default weights file, or check one",
        description=(
            "Print the paper's weights file (--defaults), to edit and pass to birs plan --weights; "
            "or check FILE and print the complete weights it amounts to (missing keys take the "
            "defaults). A bad file is refused with a message naming the field."
        ),
    )
    which = parser.add_mutually_exclusive_group(required=True)
    which.add_argument("--defaults", action="store_true", help="print the paper's weights file")
    which.add_argument("file", nargs="?", type=Path, metavar="FILE", help="weights file to check")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Print the defaults or the checked file."""
    sys.stdout.write(default_weights_text() if args.defaults else dump_weights(load_weights(args.file)))
    return 0
