"""Pieces every subcommand shares: the MODEL argument and opening it with a progress bar."""

from __future__ import annotations

import argparse
from pathlib import Path

from birs_core.bim.load import load_building
from birs_core.bim.model import Building
from birs_core.cli.progress import progress_bar


def add_model_argument(parser: argparse.ArgumentParser) -> None:
    """``MODEL``: an IFC file or BIRS XML database; the bundled sample building when omitted."""
    parser.add_argument(
        "model",
        nargs="?",
        type=Path,
        metavar="MODEL",
        help="IFC file or BIRS XML database (default: the bundled sample building)",
    )


def model_path(args: argparse.Namespace) -> Path:
    """The model the user named, or the cached sample building."""
    if args.model is not None:
        return Path(args.model)
    from birs_core.bim.sample import default_sample_path

    return default_sample_path()


def open_model(args: argparse.Namespace) -> tuple[Path, Building]:
    """Resolve and read the MODEL argument, showing geometry progress on a terminal."""
    path = model_path(args)
    with progress_bar(f"reading {path.name}") as progress:
        return path, load_building(path, progress=progress)
