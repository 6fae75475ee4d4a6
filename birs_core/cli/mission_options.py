"""The options the commands that drive share about a mission's bag and the world it drives (issue 23).

``--bag-max-mb`` and ``--bag-keep-days`` configure each mission's ROS 2 bag
(``robot/mission_bag.py``: ``birs simulate`` and ``birs robot``); ``--as-built FILE`` drives the
simulated Jackal in the building as built rather than as its model plans it
(``navigation/as_built.py``: ``birs simulate``, ``birs robot``, ``birs ros2-sim``). The file is read
and checked here, before the model is loaded: a bad one is one ``birs: error:`` line and nothing
else is touched.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from birs_core.cli.arguments import checked
from birs_core.navigation.as_built import AsBuilt, parse_as_built
from birs_core.navigation.errors import NavigationError
from birs_core.robot.mission_bag import BagConfig

__all__ = [
    "MAX_AS_BUILT_BYTES",
    "add_as_built_argument",
    "add_bag_arguments",
    "as_built_from_args",
    "bag_config_from_args",
    "read_as_built",
]

MAX_AS_BUILT_BYTES = 1 << 20
"""The largest as-built file read [bytes]: 10 000 walls take about 700 kB."""


def _amount(text: str) -> float:
    return checked(text, float, lambda v: 0.0 <= v < float("inf"), "is not a number >= 0")


def add_bag_arguments(parser: argparse.ArgumentParser) -> None:
    """``--bag-max-mb`` and ``--bag-keep-days``, with :class:`BagConfig`'s defaults."""
    d = BagConfig()
    group = parser.add_argument_group("mission bags (docs/missions.md)")
    group.add_argument(
        "--bag-max-mb", type=_amount, default=d.max_mb, metavar="MB",
        help="close a mission's bag when it reaches this size; 0: record no bags (default: %(default)g)",
    )  # fmt: skip
    group.add_argument(
        "--bag-keep-days", type=_amount, default=d.keep_days, metavar="DAYS",
        help="when a mission begins, remove the bags older than this, and say which (default: keep them all)",
    )  # fmt: skip


def bag_config_from_args(args: argparse.Namespace, *, wait: bool = False) -> BagConfig:
    """The bag configuration of the arguments; ``wait``: a full queue makes the loop wait (a headless run)."""
    return BagConfig(max_mb=args.bag_max_mb, keep_days=args.bag_keep_days, wait=wait)


def add_as_built_argument(parser: argparse.ArgumentParser) -> None:
    """``--as-built FILE``."""
    parser.add_argument(
        "--as-built", type=Path, metavar="FILE",
        help="drive the simulated Jackal in the building as built: a JSON file of walls removed and added, "
        "boxes and doors opened or closed (the robot keeps the model's map; docs/missions.md)",
    )  # fmt: skip


def read_as_built(path: Path) -> AsBuilt:
    """The as-built file at ``path``, checked; :class:`NavigationError` on one line naming the file."""
    try:
        with path.open("rb") as stream:
            data = stream.read(MAX_AS_BUILT_BYTES + 1)
    except OSError as exc:
        raise NavigationError(f"{path}: cannot read the as-built file: {exc.strerror or exc}") from None
    if len(data) > MAX_AS_BUILT_BYTES:
        raise NavigationError(f"{path}: the as-built file is larger than {MAX_AS_BUILT_BYTES >> 20} MiB")
    try:
        document = json.loads(data.decode("utf-8"))
    except UnicodeDecodeError as exc:
        raise NavigationError(f"{path}: not UTF-8 text (byte {exc.start})") from None
    except json.JSONDecodeError as exc:
        raise NavigationError(f"{path}: not JSON: {exc.msg} at line {exc.lineno}") from None
    except RecursionError:
        raise NavigationError(f"{path}: not JSON: nested too deeply") from None
    try:
        return parse_as_built(document)
    except NavigationError as exc:
        raise NavigationError(f"{path}: {exc}") from None


def as_built_from_args(args: argparse.Namespace) -> AsBuilt | None:
    """``--as-built``'s document, or None without one."""
    return None if args.as_built is None else read_as_built(args.as_built)
