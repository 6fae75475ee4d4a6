"""The building as built (navigation/as_built.py): the simulated world changes, the robot's map does not.

On the sample building: CORRIDOR CENTRAL runs along y = 10.07-12.92 m from x = 2.9 to 28 m, the
partition ``Cloison y=13`` closes it to the north, and door D-103 at (24, 13) opens into SALLE 103.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore

from birs_core.cli import main
from birs_core.mapping.rasterize import rasterize_storey
from birs_core.navigation.as_built import AsBuilt, as_built_world, check_as_built, parse_as_built
from birs_core.navigation.errors import NavigationError
from birs_core.navigation.lidar import LidarConfig, scan
from birs_core.navigation.world import make_world
from birs_core.robot.config import RobotConfig
from birs_core.robot.errors import RobotConfigError
from birs_core.robot.mission_bag import bags_folder
from birs_core.robot.mission_record import missions_path, read_missions
from birs_core.robot.service import MissionService
from tests.conftest import sample_building, sample_path

WALL_Y13 = "2Wa7Mc30jSMeTg_P5uQdko"  # Cloison y=13
DOOR_103 = "0ZWz3bKe9Il86XJWNZ0YT4"
ACROSS = {"from": [18.0, 9.9], "to": [18.0, 13.1], "thickness": 0.2}  # across CORRIDOR CENTRAL
EXACT = LidarConfig(noise_std=0.0)


def ground() -> str:
    return sample_building().storeys[0].global_id


def ahead(world_visible: np.ndarray, grid: object, pose: tuple[float, float, float]) -> float:
    """The range straight ahead of ``pose`` [m]."""
    ranges = scan(world_visible, grid.resolution, grid.origin, pose, EXACT, np.random.default_rng(0))  # type: ignore[attr-defined]
    return float(ranges[EXACT.beams // 2])  # the beam at bearing 0


def test_a_wall_added_across_the_corridor_is_seen_and_blocks_while_the_map_is_unchanged() -> None:
    building = sample_building()
    grid = rasterize_storey(building, ground())
    before = grid.cells.copy()
    as_built = check_as_built(parse_as_built({"add_walls": [ACROSS]}), building)
    world = as_built_world(building, as_built, grid)
    pose = (12.0, 11.5, 0.0)
    assert ahead(make_world(grid).visible, grid, pose) > 25.0  # the model: down the corridor into CORRIDOR EST
    assert ahead(world.visible, grid, pose) == pytest.approx(5.9, abs=0.06)  # the wall's face at x = 17.9
    assert world.occupied_at(np.array([[18.0, 11.5]]))[0] and not make_world(grid).occupied_at(np.array([[18.0, 11.5]]))[0]
    np.testing.assert_array_equal(grid.cells, before)


def test_a_removed_wall_is_not_seen_and_a_closed_door_is() -> None:
    building = sample_building()
    grid = rasterize_storey(building, ground())
    model = make_world(grid)
    north = (12.0, 11.5, math.pi / 2)
    assert ahead(model.visible, grid, north) == pytest.approx(1.42, abs=0.06)  # Cloison y=13
    gone = as_built_world(building, check_as_built(AsBuilt(remove_walls=(WALL_Y13,)), building), grid)
    assert ahead(gone.visible, grid, north) == pytest.approx(9.43, abs=0.06)  # through to Cloison y=21
    assert not gone.occupied_at(np.array([[12.0, 13.0]]))[0]
    at_door = (24.0, 11.5, math.pi / 2)
    assert ahead(model.visible, grid, at_door) > 9.0  # through D-103
    shut = as_built_world(building, check_as_built(parse_as_built({"doors": {DOOR_103: "closed"}}), building), grid)
    assert ahead(shut.visible, grid, at_door) == pytest.approx(1.4, abs=0.1)


def test_an_added_box_stands_only_on_the_storey_it_names() -> None:
    building = sample_building()
    upper = building.storeys[1]
    as_built = check_as_built(
        parse_as_built({"add_boxes": [{"center": [34.0, 18.0], "size": [1.0, 1.0], "storey": upper.name}]}), building
    )
    point = np.array([[34.0, 18.0]])
    assert as_built_world(building, as_built, rasterize_storey(building, upper.global_id)).occupied_at(point)[0]
    assert not as_built_world(building, as_built, rasterize_storey(building, ground())).occupied_at(point)[0]


def test_the_robot_drives_the_world_as_built_on_the_models_map(tmp_path: Path) -> None:
    as_built = parse_as_built({"add_walls": [ACROSS]})
    service = MissionService(RobotConfig(start_room="CORRIDOR CENTRAL", site=tmp_path / "s.site.json", as_built=as_built))
    try:
        wall = np.array([[18.0, 11.5]])
        assert service._drive.world.visible_at(wall)[0]  # type: ignore[attr-defined]
        ix, iy = service.grid.world_to_cell(wall[0])
        assert service.grid.free[iy, ix]  # the robot's map is the model's
    finally:
        service.close()


def test_the_robot_refuses_an_as_built_file_naming_a_wall_the_model_lacks(tmp_path: Path) -> None:
    with pytest.raises(RobotConfigError, match=r"^--as-built: not in the model: wall 'nope'$"):
        MissionService(RobotConfig(site=tmp_path / "s.site.json", as_built=AsBuilt(remove_walls=("nope",))))
    assert list(tmp_path.iterdir()) == []  # nothing written


def test_an_as_built_file_is_refused_for_a_ros2_robot() -> None:
    with pytest.raises(RobotConfigError, match="ros2-sim"):
        RobotConfig(drive="ros2", as_built=AsBuilt())


def test_unknown_globalids_and_storeys_are_all_named_in_one_line() -> None:
    document = {"remove_walls": ["nope-1", WALL_Y13], "doors": {"nope-2": "open"},
                "add_boxes": [{"center": [1, 1], "size": [1, 1], "storey": "Cave"}]}  # fmt: skip
    with pytest.raises(NavigationError) as refused:
        check_as_built(parse_as_built(document), sample_building())
    assert str(refused.value) == "not in the model: wall 'nope-1', door 'nope-2', storey 'Cave'"


ROUTE = ["simulate", "--from", "CORRIDOR OUEST", "--to", "CORRIDOR EST", "--speed", "max"]


def test_birs_simulate_as_built_sees_the_wall_across_the_corridor_and_replans_or_is_blocked(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    file = tmp_path / "as-built.json"
    file.write_text(json.dumps({"add_walls": [ACROSS]}), encoding="utf-8")
    site = tmp_path / "s.site.json"
    site.write_text('{"v": 1, "spaces": {}}', encoding="utf-8")
    main([*ROUTE, str(sample_path()), "--site", str(site), "--as-built", str(file), "--json"])
    summary = json.loads(capsys.readouterr().out)
    assert summary["replans"] >= 1 or not summary["reached"]
    (record,) = read_missions(missions_path(site)).records
    assert record.mission_id == summary["mission_id"] and record.bag is not None
    store = get_typestore(Stores.ROS2_JAZZY)
    truth: dict[int, tuple[float, float, float]] = {}
    scans = []
    with Reader(missions_path(site).parent / record.bag.path) as reader:
        for connection, stamp, raw in reader.messages(
            connections=[c for c in reader.connections if c.topic in ("/birs/truth", "/scan")]
        ):
            message = store.deserialize_cdr(raw, connection.msgtype)
            if connection.topic == "/birs/truth":
                q = message.pose.orientation
                truth[stamp] = (message.pose.position.x, message.pose.position.y, 2 * math.atan2(q.z, q.w))
            else:
                scans.append((stamp, message))
    seen = 0
    for stamp, message in scans:
        x, y, yaw = truth[stamp]  # each scan with the true pose of its instant
        r = np.asarray(message.ranges, dtype=np.float64)
        a = message.angle_min + message.angle_increment * np.arange(r.size)
        hit = np.isfinite(r) & (r < 29.9)
        px = x + r[hit] * np.cos(yaw + a[hit])
        py = y + r[hit] * np.sin(yaw + a[hit])
        seen += int(np.sum((np.abs(px - 17.9) < 0.1) & (py > 10.2) & (py < 12.8)))
    assert seen > 100  # the lidar saw the wall the model does not have


@pytest.mark.parametrize(
    ("content", "said"),
    [
        ('{"add_walls": [{"from": [NaN, 1], "to": [2, 2]}]}', "add_walls[0].from[0]: must be a finite number"),
        ('{"remove_walls": ["not-a-wall"]}', "not in the model: wall 'not-a-wall'"),
        ('{"doors": {"0ZWz3bKe9Il86XJWNZ0YT4": "ajar"}}', 'must be "open" or "closed"'),
        ('{"add_boxes": [{"center": "12, 4", "size": [1, 1]}]}', "add_boxes[0].center: must be a list of two numbers"),
        ('{"add_walls": [{"from": [1, 1], "to": [2, 2], "thickness": true}]}', "thickness: must be a number"),
        ('{"remove_wall": []}', "unknown field 'remove_wall'"),
        ('[1, 2]', "must be an object"),
        ('{"add_walls": [', "not JSON"),
        (" " * (1 << 20) + "{}", "larger than 1 MiB"),
    ],
)
def test_a_bad_as_built_file_is_a_one_line_error_and_nothing_is_touched(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], content: str, said: str
) -> None:
    file = tmp_path / "as-built.json"
    file.write_text(content, encoding="utf-8")
    site = tmp_path / "s.site.json"
    site.write_text('{"v": 1, "spaces": {}}', encoding="utf-8")
    code = main([*ROUTE, str(sample_path()), "--site", str(site), "--as-built", str(file)])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and err.startswith("birs: error: ") and said in err, err
    assert "Traceback" not in err
    assert not missions_path(site).exists() and not bags_folder(missions_path(site)).exists()


@pytest.mark.parametrize("command", [["robot"], ["ros2-sim"]])
def test_birs_robot_and_ros2_sim_refuse_a_bad_as_built_file_in_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], command: list[str]
) -> None:
    file = tmp_path / "as-built.json"
    file.write_text('{"add_boxes": [{"center": [1, Infinity], "size": [1, 1]}]}', encoding="utf-8")
    assert main([*command, str(sample_path()), "--as-built", str(file)]) == 2
    err = capsys.readouterr().err
    assert err == f"birs: error: {file}: add_boxes[0].center[1]: must be a finite number of at most 1e+06, got inf\n"


def test_birs_ros2_sim_drives_the_world_as_built() -> None:
    pytest.importorskip("rclpy", reason="the ros2 extra is not installed")
    from birs_core.robot.ros2_sim import Ros2Sim, Ros2SimConfig
    from tests.robot.ros2_harness import in_domain, random_domain

    with in_domain(random_domain()):
        sim = Ros2Sim(Ros2SimConfig(start_room="CORRIDOR CENTRAL", as_built=parse_as_built({"add_walls": [ACROSS]})))
    try:
        assert sim.robot.world.visible_at(np.array([[18.0, 11.5]]))[0]
        ix, iy = sim.robot.grid.world_to_cell(np.array([18.0, 11.5]))
        assert sim.robot.grid.free[iy, ix]  # its grid is the model's: only the world differs
    finally:
        sim.close()
    with pytest.raises(RobotConfigError, match="--as-built: not in the model: wall 'nope'"):
        Ros2Sim(Ros2SimConfig(as_built=AsBuilt(remove_walls=("nope",))))
