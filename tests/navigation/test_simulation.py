"""Whole simulated missions: a synthetic asymmetric hall, the sample building and three real IFC models."""

from __future__ import annotations

import datetime as dt
import json
import math
from pathlib import Path

import numpy as np
import pytest

from birs_core.bim.model import Building, SpaceStatus
from birs_core.bim.rooms import resolve_space
from birs_core.bim.site_status import effective_status, with_hazard
from birs_core.cli import main
from birs_core.mapping.grid import FREE, OCCUPIED, OccupancyGrid
from birs_core.mapping.rasterize import rasterize_storey
from birs_core.navigation.errors import NavigationError
from birs_core.navigation.lidar import LidarConfig, beam_angles
from birs_core.navigation.mission import scanned_status, storey_rooms
from birs_core.navigation.simulation import (
    Kidnap,
    MissionReport,
    Recorder,
    SimulationConfig,
    run_mission,
)
from birs_core.navigation.world import Obstacle
from birs_core.topology.build import build_hypergraph
from birs_core.topology.planner import PlannerConfig, plan
from birs_core.topology.weights import WeightsConfig, compute_weights
from tests.conftest import sample_building, sample_path, shared_building

RES = 0.05  # [m]
TODAY = dt.date(2026, 12, 13)
ISSUE_KEYS = [
    "reached",
    "final_error_m",
    "sim_time_s",
    "wall_time_s",
    "path_length_m",
    "rooms_visited",
    "collisions",
    "emergency_stops",
    "replans",
    "localisation",
]


def hall() -> OccupancyGrid:
    """A 14 m x 9 m hall that no rotation maps onto itself: a partial wall, a block and a pillar."""
    h, w = round(9 / RES), round(14 / RES)
    cells = np.full((h, w), FREE, dtype=np.int8)
    cells[:3, :] = cells[-3:, :] = OCCUPIED
    cells[:, :3] = cells[:, -3:] = OCCUPIED

    def fill(x0: float, x1: float, y0: float, y1: float) -> None:
        cells[round(y0 / RES) : round(y1 / RES), round(x0 / RES) : round(x1 / RES)] = OCCUPIED

    fill(4.0, 4.2, 0.0, 5.0)  # partial wall from the south
    fill(0.0, 3.0, 6.5, 9.0)  # block in the north-west corner
    fill(8.0, 8.4, 1.8, 2.2)  # pillar
    return OccupancyGrid("hall", "HALL", RES, (0.0, 0.0), cells, np.zeros((h, w), dtype=bool))


HALL_ROUTE = [(2.0, 2.0), (5.5, 6.5), (10.0, 4.0), (12.5, 6.0)]


def semantic_route(building: Building, start: str, goal: str, hazards: tuple[str, ...] = ()) -> tuple:  # type: ignore[type-arg]
    """The planner's rooms and waypoints between two rooms, with ``hazards`` set."""
    status: dict[str, SpaceStatus] = effective_status(building, {})
    for room in hazards:
        status = with_hazard(status, resolve_space(building, room).global_id, "test")
    graph = build_hypergraph(building, status)
    weights = compute_weights(graph, WeightsConfig(), TODAY)
    a, b = resolve_space(building, start), resolve_space(building, goal)
    path = plan(graph, weights, a.global_id, b.global_id, PlannerConfig(alternatives=1)).paths[0]
    return tuple(r.display_name for r in path.rooms), np.asarray(path.waypoints), path.rooms[0].storey


def simulate_building(
    building: Building, start: str, goal: str, seed: int = 0, hazards: tuple[str, ...] = (), **kwargs: object
) -> tuple[tuple[str, ...], MissionReport]:
    rooms, waypoints, storey = semantic_route(building, start, goal, hazards)
    grid = rasterize_storey(building, storey)
    report = run_mission(
        grid,
        waypoints,
        np.random.default_rng(seed),
        rooms=storey_rooms(building, grid),
        **kwargs,  # type: ignore[arg-type]
    )
    return rooms, report


# -- the synthetic hall -----------------------------------------------------------------------


def test_a_mission_in_the_hall_arrives_without_collision_and_localises_well() -> None:
    report = run_mission(hall(), HALL_ROUTE, np.random.default_rng(0))
    assert report.reached and report.state == "arrived"
    assert report.collisions == 0
    assert report.final_error_m < 0.4
    assert report.path_length_m > math.dist(HALL_ROUTE[0], HALL_ROUTE[-1])
    assert report.localisation.samples > 50
    assert report.localisation.rmse_m < 0.15


def test_the_same_seed_gives_the_same_mission() -> None:
    runs = [run_mission(hall(), HALL_ROUTE, np.random.default_rng(7)).summary() for _ in range(2)]
    for run in runs:
        run.pop("wall_time_s")
    assert runs[0] == runs[1]
    other = run_mission(hall(), HALL_ROUTE, np.random.default_rng(8)).summary()
    assert other["localisation"] != runs[0]["localisation"]


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_global_localisation_converges_in_a_distinctive_hall(seed: int) -> None:
    report = run_mission(
        hall(), HALL_ROUTE, np.random.default_rng(seed), config=SimulationConfig(global_localisation=True)
    )
    assert report.reached
    assert report.final_error_m < 0.5
    assert report.collisions == 0


def test_wheel_odometry_alone_still_arrives() -> None:
    from birs_core.navigation.odometry import OdometryConfig

    report = run_mission(
        hall(), HALL_ROUTE, np.random.default_rng(2), config=SimulationConfig(odometry=OdometryConfig())
    )
    assert report.reached and report.collisions == 0


def test_the_recorder_keeps_truth_estimate_particles_and_scans_per_scan() -> None:
    lidar = LidarConfig(beams=90)
    recorder = Recorder(beam_angles(lidar), particles=50)
    report = run_mission(
        hall(),
        HALL_ROUTE[:2],
        np.random.default_rng(3),
        config=SimulationConfig(lidar=lidar),
        recorder=recorder,
    )
    arrays = recorder.arrays()
    n = len(recorder)
    assert n == pytest.approx(report.sim_time_s * 10, abs=1)  # one frame per scan at 10 Hz
    assert arrays["truth"].shape == (n, 3) and arrays["estimate"].shape == (n, 3)
    assert arrays["particles"].shape == (n, 50, 3)
    assert arrays["scans"].shape == (n, 90) and arrays["angles"].shape == (90,)
    assert np.all(np.diff(arrays["t"]) == pytest.approx(0.1))
    lines = list(recorder.json_lines())
    assert len(lines) == n + 1
    frame = json.loads(lines[1])
    assert set(frame) == {"t", "truth", "estimate", "particles", "scan"}
    assert len(frame["scan"]) == 90


def test_a_start_deep_inside_an_obstacle_is_refused() -> None:
    with pytest.raises(NavigationError, match=r"the start \(1.00, 8.00\) m is inside an obstacle"):
        run_mission(hall(), [(1.0, 8.0), (7.0, 4.0)], np.random.default_rng(0))


def test_a_start_in_a_pillar_moves_onto_the_floor_beside_it_with_a_warning() -> None:
    """Issue 22, class 5: a leg's start is moved onto drivable floor within a metre, as waypoints are."""
    report = run_mission(hall(), [(8.2, 2.0), (7.0, 4.0)], np.random.default_rng(0))
    assert report.reached and report.collisions == 0
    (warning,) = report.warnings
    assert warning.startswith("the start (8.20, 2.00) m on HALL lies within the robot's radius of an obstacle")


def test_the_summary_has_the_fields_of_the_issue() -> None:
    report = run_mission(hall(), HALL_ROUTE[:2], np.random.default_rng(0))
    summary = report.summary()
    assert list(summary)[: len(ISSUE_KEYS)] == ISSUE_KEYS
    localisation = summary["localisation"]
    assert isinstance(localisation, dict)
    assert set(localisation) == {"rmse_m", "max_error_m", "heading_rmse_deg"}
    json.dumps(summary)


# -- the sample building ----------------------------------------------------------------------


def test_the_sample_mission_reaches_corridor_est_through_the_central_corridor() -> None:
    planned, report = simulate_building(sample_building(), "CORRIDOR OUEST", "CORRIDOR EST")
    assert planned == ("CORRIDOR OUEST", "CORRIDOR CENTRAL", "CORRIDOR EST")
    assert report.reached and report.collisions == 0
    assert report.rooms_visited == planned
    assert report.final_error_m < 0.5
    times = [v.entered for v in report.visits]
    assert times == sorted(times) and report.visits[-1].left == pytest.approx(report.sim_time_s, abs=0.05)


def test_with_a_hazard_on_the_central_corridor_the_robot_goes_along_the_glass_without_collision() -> None:
    planned, report = simulate_building(
        sample_building(), "CORRIDOR OUEST", "CORRIDOR EST", hazards=("CORRIDOR CENTRAL",)
    )
    assert planned == ("CORRIDOR OUEST", "CORRIDOR VITRE", "CORRIDOR EST")
    assert report.reached and report.collisions == 0
    assert "CORRIDOR VITRE" in report.rooms_visited and "CORRIDOR CENTRAL" not in report.rooms_visited


def test_a_lift_across_the_planned_corridor_makes_the_robot_replan_and_still_arrive() -> None:
    lift = Obstacle("lift", (10.0, 11.5), (2.5, 1.2), math.pi / 2)  # across CORRIDOR CENTRAL
    _, report = simulate_building(sample_building(), "CORRIDOR OUEST", "CORRIDOR EST", obstacles=[lift])
    assert report.reached and report.collisions == 0
    assert report.replans >= 1


def test_a_kidnapped_robot_is_found_again_or_the_mission_fails_cleanly() -> None:
    """Teleported from the corridor into BUREAU 101, whose twin SALLE 103 can fool it."""
    kidnap = Kidnap(time=8.0, pose=(6.5, 17.0, 1.0))  # from CORRIDOR CENTRAL into BUREAU 101
    reports = [
        simulate_building(sample_building(), "CORRIDOR OUEST", "CORRIDOR EST", seed=seed, kidnap=kidnap)[1]
        for seed in (5, 7, 10)
    ]
    for report in reports:
        assert report.reinitialisations >= 1  # the scans stopped fitting the map and AMCL was re-initialised
        assert report.state in ("arrived", "failed") and report.message
        assert report.collisions == 0
    arrived = [r for r in reports if r.reached]
    # a re-localisation in the twin rooms is a draw: over seeds 0-17, 7 arrive (10 with Nav2's laser
    # field, issue 22 item 8), the rest settle in BUREAU 101 turned round or in SALLE 103 and fail
    # cleanly; these three arrive, and a filter that finds the room less often fails the test
    assert len(arrived) >= 2
    assert all(r.final_error_m < 0.5 for r in arrived)


def test_a_data_collection_mission_dates_the_rooms_it_passed() -> None:
    building = sample_building()
    _, report = simulate_building(building, "CORRIDOR OUEST", "CORRIDOR EST")
    status = scanned_status(effective_status(building, {}), report.visits, TODAY, min_stay=1.0)
    scanned = {building.space(sid).display_name for sid, s in status.items() if s.last_scan_date == TODAY}
    assert scanned == {"CORRIDOR OUEST", "CORRIDOR CENTRAL", "CORRIDOR EST"}


# -- the command line -------------------------------------------------------------------------


ROUTE_ARGS = ["simulate", "--from", "CORRIDOR OUEST", "--to", "CORRIDOR EST"]


def test_birs_simulate_prints_the_report_as_json(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    record = tmp_path / "run.npz"
    code = main([*ROUTE_ARGS, str(sample_path()), "--json", "--record", str(record)])
    out = capsys.readouterr()
    assert code == 0, out.err
    summary = json.loads(out.out)
    assert list(summary)[: len(ISSUE_KEYS)] == ISSUE_KEYS
    assert summary["reached"] is True and summary["collisions"] == 0
    with np.load(record) as data:
        assert data["truth"].shape[1] == 3 and data["scans"].shape[1] == 720


def test_birs_simulate_refuses_a_site_file_that_is_not_there(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    code = main([*ROUTE_ARGS, str(sample_path()), "--site", str(tmp_path / "none.site.json")])
    assert code == 2
    assert "no such site file" in capsys.readouterr().err


def test_birs_simulate_reads_an_obstacles_file_and_rejects_a_bad_one(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    good = tmp_path / "clutter.json"
    good.write_text(json.dumps({"obstacles": [{"kind": "pallet", "center": [20.0, 12.4]}]}), encoding="utf-8")
    args = [*ROUTE_ARGS, str(sample_path())]
    assert main([*args, "--obstacles", str(good)]) == 0
    assert "reached" in capsys.readouterr().out
    bad = tmp_path / "bad.json"
    bad.write_text('{"obstacles": [{"kind": "crane", "center": [1, 2]}]}', encoding="utf-8")
    assert main([*args, "--obstacles", str(bad)]) == 2
    assert "crane" in capsys.readouterr().err
    assert main([*args, "--obstacles", str(tmp_path / "missing.json")]) == 2


# -- real IFC models --------------------------------------------------------------------------


@pytest.mark.slow
@pytest.mark.parametrize(
    ("model", "start", "goal", "rooms"),
    [
        ("AC20-Institute-Var-2.ifc", "101", "107", 5),  # Buero Meier → three corridors → Buero Mayr
        ("Duplex_A_20110907.ifc", "A202", "A203", 3),  # Bedroom 1 → Hallway → Bedroom 2
        ("Office_A_20110811.ifc", "150", "158", 4),  # CONFERENCE RM → CORRIDOR → VEST/ENTRY → NOC
    ],
)
def test_a_multi_room_mission_succeeds_in_a_real_model(model: str, start: str, goal: str, rooms: int) -> None:
    planned, report = simulate_building(shared_building(model), start, goal)
    assert len(planned) == rooms
    assert report.reached, report.message
    assert report.collisions == 0
    assert report.rooms_visited[0] == planned[0] and report.rooms_visited[-1] == planned[-1]


# -- missions across storeys (the two-storey sample building) ------------------------------------


def test_birs_simulate_drives_a_two_storey_mission_by_lift_on_the_sample_building(
    capsys: pytest.CaptureFixture[str],
) -> None:
    args = ["simulate", str(sample_path()), "--from", "CORRIDOR OUEST", "--to", "COULOIR ETAGE"]
    assert main([*args, "--json", "--lift-delay", "4"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["reached"] is True and summary["collisions"] == 0
    assert summary["storeys"] == ["Rez-de-chaussée", "1er étage"]
    assert summary["storey_changes"] == ["take the robot to 1er étage by lift Ascenseur A"]
    assert summary["rooms_visited"][-2:] == ["CORRIDOR EST", "COULOIR ETAGE"]
    assert summary["final_error_m"] < 0.5 and summary["localisation"]["rmse_m"] < 0.2
    assert main(args) == 0
    out = capsys.readouterr().out
    assert "waiting_lift: take the robot to 1er étage by lift Ascenseur A (simulated ride: 5 s)" in out
    assert out.splitlines()[0] == "planned: CORRIDOR OUEST → CORRIDOR CENTRAL → CORRIDOR EST → COULOIR ETAGE"


def test_birs_simulate_waits_at_the_ramp_like_a_lift(capsys: pytest.CaptureFixture[str]) -> None:
    args = ["simulate", str(sample_path()), "--from", "CORRIDOR EST", "--to", "BUREAU 201", "--json"]
    assert main(args) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["reached"] is True
    assert summary["storey_changes"] == ["take the robot to 1er étage by ramp Rampe R"]
    assert summary["rooms_visited"][-1] == "BUREAU 201"


@pytest.mark.parametrize("delay", ["-1", "soon", "nan"])
def test_birs_simulate_refuses_a_lift_delay_that_is_no_number_of_seconds(
    capsys: pytest.CaptureFixture[str], delay: str
) -> None:
    with pytest.raises(SystemExit) as exit_info:
        main([*ROUTE_ARGS, str(sample_path()), "--lift-delay", delay])
    assert exit_info.value.code == 2
    assert "is not a number of seconds >= 0" in capsys.readouterr().err
