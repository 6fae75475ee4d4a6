"""Pieces every subcommand shares: the MODEL argument and opening it with a progress bar."""

from __future__ import annotations

import argparse
from pathlib import Path

from birs_core.bim.load import load_building
from birs_core.bim.model import Building
from birs_core.bim.options import ExtractOptions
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


def add_extract_options(parser: argparse.ArgumentParser) -> None:
    """Options that change how an IFC model is read (glass patterns)."""
    parser.add_argument(
        "--glass-pattern",
        action="append",
        default=[],
        metavar="REGEX",
        help="also treat walls whose material matches REGEX (case-insensitive) as glass; repeatable",
    )


def extract_options(args: argparse.Namespace) -> ExtractOptions:
    """The extraction options the command line asked for."""
    extra = tuple(getattr(args, "glass_pattern", None) or ())
    defaults = ExtractOptions()
    return ExtractOptions(glass_patterns=defaults.glass_patterns + extra) if extra else defaults


def model_path(args: argparse.Namespace) -> Path:
    """The model the user named, or the cached sample building."""
    if args.model is not None:
        return Path(args.model)
    from birs_core.bim.sample_path import default_sample_path

    return default_sample_path()


def open_model(args: argparse.Namespace) -> tuple[Path, Building]:
    """Resolve and read the MODEL argument, showing geometry progress on a terminal."""
    path = model_path(args)
    with progress_bar(f"reading {path.name}") as progress:
        return path, load_building(path, options=extract_options(args), progress=progress)
