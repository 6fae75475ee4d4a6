"""``birs robot``: the headless robot process, one simulated Jackal served over Zenoh (docs/protocol.md)."""

from __future__ import annotations

import argparse
from pathlib import Path

from birs_core.cli.common import add_model_argument
from birs_core.robot.config import DEFAULT_LISTEN, RobotConfig

__all__ = ["config_from_args", "parse_speed", "register", "run"]


def parse_speed(text: str) -> float:
    """A speed factor > 0, for argparse.

    >>> parse_speed("4")
    4.0
    """
    try:
        value = float(text)
    except ValueError:
        value = 0.0
    if not 0.0 < value < float("inf"):
        raise argparse.ArgumentTypeError(f"{text!r} is not a speed factor > 0")
    return value


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``birs robot``."""
    defaults = RobotConfig()
    parser = subparsers.add_parser(
        "robot",
        help="run the simulated Jackal as a headless process served over Zenoh",
        description=(
            "Load the building, its topological and metric maps, start the simulated Jackal with AMCL and "
            "serve it over Eclipse Zenoh under birs/<ID>/ (queries, commands and publications: "
            "docs/protocol.md) until SIGINT or SIGTERM."
        ),
    )
    add_model_argument(parser)
    parser.add_argument("--robot-id", default=defaults.robot_id, metavar="ID", help="(default: %(default)s)")
    parser.add_argument(
        "--site",
        type=Path,
        metavar="FILE",
        help="site-status file (default: <model stem>.site.json beside it)",
    )
    parser.add_argument("--weights", type=Path, metavar="FILE", help="weights file (TOML; see birs weights)")
    parser.add_argument(
        "--zenoh-config",
        type=Path,
        metavar="FILE",
        help="Zenoh JSON5 configuration (router, TLS, access control; see birs secure init); "
        "BIRS's safe defaults hold for what it does not set",
    )
    parser.add_argument(
        "--insecure",
        action="store_true",
        help="allow listening beyond loopback without TLS mutual authentication (anyone on the network "
        "could command the robot; docs/security.md)",
    )
    parser.add_argument(
        "--listen",
        action="append",
        metavar="ENDPOINT",
        help=f"Zenoh endpoint to listen on, repeatable (default: {DEFAULT_LISTEN[0]}, or the config file's)",
    )
    parser.add_argument(
        "--connect", action="append", metavar="ENDPOINT", help="Zenoh endpoint to connect to, repeatable"
    )
    parser.add_argument(
        "--speed",
        type=parse_speed,
        default=defaults.speed,
        metavar="FACTOR",
        help="simulated time over wall time (default: %(default)s)",
    )
    parser.add_argument("--start", metavar="ROOM", help="room the robot starts in (default: the first room)")
    parser.add_argument("--seed", type=int, default=defaults.seed, help="noise seed (default: %(default)s)")
    parser.add_argument(
        "--no-scan-dates",
        dest="record_scans",
        action="store_false",
        help="do not date the rooms a mission passes through as scanned (default: they are)",
    )
    parser.set_defaults(func=run)


def config_from_args(args: argparse.Namespace) -> RobotConfig:
    """The robot's configuration from the parsed arguments."""
    return RobotConfig(
        model=args.model,
        robot_id=args.robot_id,
        site=args.site,
        weights=args.weights,
        zenoh_config=args.zenoh_config,
        listen=None if args.listen is None else tuple(args.listen),
        connect=None if args.connect is None else tuple(args.connect),
        insecure=args.insecure,
        speed=args.speed,
        start_room=args.start,
        seed=args.seed,
        record_scans=args.record_scans,
    )


def run(args: argparse.Namespace) -> int:
    """Serve the robot until it is told to stop."""
    from birs_core.robot.node import main, zenoh_config

    config = config_from_args(args)
    zenoh_config(config)  # an unsafe or broken Zenoh configuration is refused before the model loads
    return main(config)
