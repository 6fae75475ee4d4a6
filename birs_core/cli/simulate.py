"""``birs simulate``: run a whole mission headless on a simulated Jackal and print how it went.

The semantic planner picks the rooms (with ``--hazard`` rooms weighted as hazards), the storey is
rasterised into the robot's map, and :func:`birs_core.navigation.simulation.run_mission` drives
the Jackal through the waypoints with A*, AMCL and regulated pure pursuit. ``--record`` keeps the
trajectory (ground truth, estimate, particles, scans) in an ``.npz`` file or, for any other
suffix, as JSON lines.

A path across storeys is driven one storey at a time (``robot.lift.storey_legs``): the robot
drives to the lift or ramp, waits ``--lift-delay`` simulated seconds for the ride, and AMCL
restarts on the next storey's map at the exit; the report adds the legs up. A leg's start where
the footprint does not fit (a lift exit at the landing door, by the shaft walls) is moved onto
the nearest drivable floor within a metre, with a ``birs: warning:`` line. Obstacles (a file's,
or ``--random-obstacles`` drawn per storey) are put on every storey driven, and ``--as-built``
changes the world the Jackal drives (not its map). The run is recorded as the robot records a
mission (``robot/simulated_mission.py``): a line in the missions file beside the site file and a
ROS 2 bag, its id printed (``mission_id`` in ``--json``).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
from pathlib import Path

import numpy as np

from birs_core.bim.site_file import default_site_path
from birs_core.cli.arguments import SimulationDefaults, add_simulation_arguments, parse_whole
from birs_core.cli.arguments import parse_speed_or_max as parse_speed
from birs_core.cli.common import add_model_argument
from birs_core.cli.mission_options import (
    add_as_built_argument,
    add_bag_arguments,
    as_built_from_args,
    bag_config_from_args,
)
from birs_core.cli.route import add_route_arguments, plan_route
from birs_core.mapping.rasterize import rasterize_storey
from birs_core.navigation.as_built import world_maker
from birs_core.navigation.errors import NavigationError
from birs_core.navigation.lidar import beam_angles
from birs_core.navigation.mission import storey_rooms
from birs_core.navigation.odometry import OdometryConfig
from birs_core.navigation.simulation import (
    LocalisationReport,
    MissionReport,
    Recorder,
    SimulationConfig,
    run_mission,
)
from birs_core.navigation.world import Obstacle, make_world, obstacles_from_document, random_obstacles
from birs_core.robot.lift import lift_message, storey_legs
from birs_core.robot.simulated_mission import SimulatedMission
from birs_core.robot.transit import crossed_rooms

__all__ = ["SIMULATION", "format_report", "parse_speed", "register", "run"]

SIMULATION = SimulationDefaults(
    seed=0,
    seed_help="random seed (default: %(default)s)",
    seed_metavar="N",
    speed=None,
    parse_speed=parse_speed,
    speed_metavar="FACTOR|max",
    speed_help="times real time (default: max)",
    lift_delay=5.0,
    lift_delay_help="simulated time a lift or ramp ride between storeys takes (default: %(default)s)",
)
"""A headless mission: as fast as possible, and a ride takes 5 s."""


def parse_obstacle_count(text: str) -> int:
    """A whole number >= 0, for argparse."""
    return parse_whole(text, 0)


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``birs simulate``."""
    parser = subparsers.add_parser(
        "simulate",
        help="run a mission between two rooms on a simulated Jackal, headless",
        description=(
            "Plan the path best for the site between two rooms, then drive a simulated Clearpath "
            "Jackal along it (A* per leg on the BIM costmap, AMCL on the lidar, regulated pure "
            "pursuit) and print reached, errors, times, rooms, collisions and localisation accuracy."
        ),
    )
    add_model_argument(parser)
    add_route_arguments(parser)
    clutter = parser.add_mutually_exclusive_group()
    clutter.add_argument(
        "--obstacles", type=Path, metavar="FILE", help="JSON file of obstacles the BIM lacks"
    )
    clutter.add_argument(
        "--random-obstacles",
        type=parse_obstacle_count,
        default=0,
        metavar="N",
        help="seed N random obstacles",
    )
    parser.add_argument(
        "--odometry",
        choices=("fused", "wheel"),
        default="fused",
        help="odometry source: wheels fused with the tracking camera, or wheels alone (default: %(default)s)",
    )
    add_simulation_arguments(parser, SIMULATION)
    parser.add_argument("--json", action="store_true", help="print the report as JSON on stdout")
    parser.add_argument(
        "--record", type=Path, metavar="FILE", help="write the trajectory (.npz, else JSON lines)"
    )
    add_bag_arguments(parser)
    add_as_built_argument(parser)
    parser.set_defaults(func=run)


def format_report(report: MissionReport) -> str:
    """The report as a supervisor reads it."""
    loc = report.localisation
    lines = [
        f"{'reached' if report.reached else 'NOT reached'}: {report.state} ({report.message})",
        f"  final error {report.final_error_m:.2f} m, path {report.path_length_m:.1f} m",
        f"  sim time {report.sim_time_s:.1f} s, wall time {report.wall_time_s:.2f} s",
        "  rooms: " + " → ".join(report.rooms_visited),
        f"  collisions {report.collisions}, emergency stops {report.emergency_stops}, replans {report.replans}",
        f"  localisation: RMSE {loc.rmse_m:.3f} m, max {loc.max_error_m:.3f} m, heading RMSE {loc.heading_rmse_deg:.2f} deg",
    ]
    return "\n".join(lines)


def _read_obstacles(path: Path) -> tuple[Obstacle, ...]:
    try:
        document = json.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise NavigationError(f"{path}: cannot read the obstacles file: {exc.strerror or exc}") from exc
    except json.JSONDecodeError as exc:
        raise NavigationError(f"{path}: not JSON: {exc}") from exc
    try:
        return obstacles_from_document(document)
    except NavigationError as exc:
        raise NavigationError(f"{path}: {exc}") from exc


def _write_record(recorder: Recorder, path: Path) -> None:
    try:
        if path.suffix.lower() == ".npz":
            with path.open("wb") as out:
                np.savez_compressed(out, **recorder.arrays())  # type: ignore[arg-type]
        else:
            with path.open("w", encoding="utf-8") as out:
                for line in recorder.json_lines():
                    out.write(line + "\n")
    except OSError as exc:
        raise NavigationError(f"{path}: cannot write the recording: {exc.strerror or exc}") from exc


def join_reports(reports: list[MissionReport], lift_delay: float) -> MissionReport:
    """One report of a mission driven in legs, one per storey, with a ride of ``lift_delay`` [s] between."""
    last = reports[-1]
    if len(reports) == 1:
        return last
    samples = [r.localisation.samples for r in reports]
    total = max(sum(samples), 1)

    def pooled(values: list[float]) -> float:
        return math.sqrt(sum(v * v * n for v, n in zip(values, samples, strict=True)) / total)

    rooms: list[str] = []
    for room in (name for r in reports for name in r.rooms_visited):
        if not rooms or rooms[-1] != room:
            rooms.append(room)
    return dataclasses.replace(
        last,
        reached=all(r.reached for r in reports),
        sim_time_s=sum(r.sim_time_s for r in reports) + lift_delay * (len(reports) - 1),
        wall_time_s=sum(r.wall_time_s for r in reports),
        path_length_m=sum(r.path_length_m for r in reports),
        rooms_visited=tuple(rooms),
        collisions=sum(r.collisions for r in reports),
        emergency_stops=sum(r.emergency_stops for r in reports),
        replans=sum(r.replans for r in reports),
        localisation=LocalisationReport(
            rmse_m=pooled([r.localisation.rmse_m for r in reports]),
            max_error_m=max(r.localisation.max_error_m for r in reports),
            heading_rmse_deg=pooled([r.localisation.heading_rmse_deg for r in reports]),
            samples=sum(samples),
        ),
        reinitialisations=sum(r.reinitialisations for r in reports),
        visits=tuple(v for r in reports for v in r.visits),
        warnings=tuple(w for r in reports for w in r.warnings),
    )


def run(args: argparse.Namespace) -> int:
    """Plan, simulate and print; exit code 0 when the robot arrived, 1 when it did not."""
    as_built = as_built_from_args(args)  # a bad file is refused before the model is read
    model, building, result = plan_route(args, alternatives=1)
    world_of = make_world if as_built is None else world_maker(building, as_built)
    semantic = result.paths[0]
    legs = storey_legs(semantic, crossed_rooms(semantic, {s.global_id: s.footprint for s in building.spaces}))
    if any(leg.storey is None for leg in legs):
        raise NavigationError("the path crosses a room on no storey; the simulation drives storey by storey")
    rng = np.random.default_rng(args.seed)
    file_obstacles = _read_obstacles(args.obstacles) if args.obstacles is not None else None
    odometry = OdometryConfig.fused() if args.odometry == "fused" else OdometryConfig()
    config = SimulationConfig(odometry=odometry)
    recorder = Recorder(beam_angles(config.lidar), config.record_particles) if args.record else None
    site = default_site_path(model) if args.site is None else args.site
    bag = dataclasses.replace(bag_config_from_args(args, wait=args.speed is None), range_max=config.lidar.range_max)
    mission = SimulatedMission(site, building, semantic, bag, _say)
    reports: list[MissionReport] = []
    rides: list[str] = []
    for leg in legs:
        if leg.arrive_by is not None:
            rides.append(lift_message(leg.arrive_by))
        grid = rasterize_storey(building, str(leg.storey))
        waypoints = np.asarray(leg.waypoints, dtype=np.float64)
        if file_obstacles is not None:
            obstacles = file_obstacles
        elif args.random_obstacles:
            obstacles = random_obstacles(grid, args.random_obstacles, rng, keep_clear=waypoints)
        else:
            obstacles = ()
        report = run_mission(
            grid,
            waypoints,
            rng,
            obstacles=obstacles,
            rooms=storey_rooms(building, grid),
            config=config,
            speed=args.speed,
            recorder=recorder,
            world_of=world_of,
            observe=mission.observer(str(leg.storey)),
        )
        mission.end_leg(report, args.lift_delay)
        reports.append(report)
        for note in report.warnings:  # a lift exit by the shaft walls, a start by a pillar
            print(f"birs: warning: {note}", file=sys.stderr)
        if not report.reached:
            break
    report = join_reports(reports, args.lift_delay)
    mission_id = mission.close(report)
    if recorder is not None:
        _write_record(recorder, args.record)
    if args.json:
        summary = report.summary()
        if len(legs) > 1:
            summary["storeys"] = [building.storey(str(leg.storey)).name for leg in legs]
            summary["storey_changes"] = rides
        summary["mission_id"] = mission_id
        json.dump(summary, sys.stdout, ensure_ascii=False, indent=1)
        sys.stdout.write("\n")
    else:
        print("planned: " + " → ".join(r.display_name for r in semantic.rooms))
        for ride in rides:
            print(f"  waiting_lift: {ride} (simulated ride: {args.lift_delay:g} s)")
        print(format_report(report))
        print(f"  mission {mission_id} kept in {mission.missions}")
    return 0 if report.reached else 1


def _say(kind: str, message: str) -> None:
    """What the mission's bag and record have to say, on stderr: stdout is the report's."""
    print(f"birs: {'warning: ' if kind in ('error', 'warning') else ''}{message}", file=sys.stderr, flush=True)
