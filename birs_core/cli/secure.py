"""``birs secure``: a site network that only the site's people can use (docs/security.md).

``init`` writes a site certificate authority, the robot's and two people's Zenoh configurations
(TLS with mutual authentication, access control by certificate name); ``add`` issues a person,
``revoke`` takes one out of the robot's access control. The files are
``birs_core.protocol.site_network``'s.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from birs_core.cli.dashboard import port_number
from birs_core.protocol.site_network import (
    DEFAULT_PORT,
    ROBOT_NAME,
    ROLES,
    add_person,
    init_site,
    revoke_person,
)

__all__ = ["register", "run_add", "run_init", "run_revoke"]


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``birs secure init|add|revoke``."""
    parser = subparsers.add_parser(
        "secure",
        help="create a site network: certificates and Zenoh configs for the robot and its people",
        description=(
            "Keys, certificates and Zenoh JSON5 configurations that put a robot on a shared site network "
            "so that only the site's people reach it: TLS with mutual authentication, and access control "
            "in the robot's config (a supervisor may command, a viewer may only watch). docs/security.md."
        ),
    )
    actions = parser.add_subparsers(dest="action", metavar="ACTION", required=True)

    init = actions.add_parser(
        "init",
        help="create DIR: the site authority, robot.json5, supervisor.json5 and viewer.json5",
        description=(
            "Create a site certificate authority in DIR/authority/ (keep it off people's laptops), the "
            "robot's config DIR/robot.json5 (listening with TLS on every interface at --port) and one "
            "config per person, DIR/supervisor.json5 and DIR/viewer.json5 (connecting to each --host). "
            "Each .json5 holds a private key: it is written 0600; give a person only their own."
        ),
    )
    init.add_argument("folder", type=Path, metavar="DIR", help="a new folder for the site network")
    init.add_argument(
        "--host",
        action="append",
        default=[],
        metavar="NAME",
        help="the robot's host name or IP address on the site network, repeatable (default: localhost)",
    )
    init.add_argument(
        "--port",
        type=port_number,
        default=DEFAULT_PORT,
        metavar="N",
        help="TCP port of the robot's TLS listener (default: %(default)s)",
    )
    init.set_defaults(func=run_init)

    add = actions.add_parser(
        "add",
        help="issue a person a certificate and their config DIR/NAME.json5",
        description=(
            "Issue NAME a certificate of the site authority and write DIR/NAME.json5 for them; "
            "rewrite DIR/robot.json5 so that the robot lets them in (restart the robot to apply)."
        ),
    )
    add.add_argument("folder", type=Path, metavar="DIR", help="the folder birs secure init wrote")
    add.add_argument("name", metavar="NAME", help="the person's name (their certificate's common name)")
    add.add_argument(
        "--role", choices=ROLES, default="viewer", help="what they may do (default: %(default)s)"
    )
    add.set_defaults(func=run_add)

    revoke = actions.add_parser(
        "revoke",
        help="take a person out of the robot's access control (a lost laptop, someone who left)",
        description=(
            "Remove NAME from DIR/robot.json5's access control, for good (the name cannot be issued "
            "again), and delete DIR/NAME.json5. Restart the robot with the new robot.json5 to apply."
        ),
    )
    revoke.add_argument("folder", type=Path, metavar="DIR", help="the folder birs secure init wrote")
    revoke.add_argument("name", metavar="NAME", help="the person to revoke")
    revoke.set_defaults(func=run_revoke)


def run_init(args: argparse.Namespace) -> int:
    """Create the site network folder."""
    site = init_site(args.folder, args.host, args.port)
    print(f"birs secure: site network in {args.folder} for {', '.join(site.hosts)} port {site.port}")
    print(f"  robot:      birs robot MODEL --zenoh-config {site.config_path(ROBOT_NAME)}")
    for name in site.people:
        print(f"  {name + ':':<11} birs dashboard --zenoh-config {site.config_path(name)}")
    print(f"  keep {args.folder / 'authority'} (the site authority's key) off people's laptops")
    return 0


def run_add(args: argparse.Namespace) -> int:
    """Issue a person."""
    path = add_person(args.folder, args.name, args.role)
    print(
        f"birs secure: {args.name} ({args.role}): give them {path}; restart the robot with its new robot.json5"
    )
    return 0


def run_revoke(args: argparse.Namespace) -> int:
    """Revoke a person."""
    revoke_person(args.folder, args.name)
    print(f"birs secure: {args.name} revoked; restart the robot with {args.folder / 'robot.json5'} to apply")
    return 0
