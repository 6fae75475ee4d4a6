"""A mission's scans read back from its ROS 2 bag (robot/bag_scans.py): the bag the robot
recorded in a world as built (issue 23 items 1 and 3) feeds the as-built comparison (item 2)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from birs_core.inspection.compare import compare_scans
from birs_core.inspection.errors import MissionNotFound, ScanLogError
from birs_core.inspection.scans import model_fingerprint
from birs_core.navigation.as_built import parse_as_built
from birs_core.robot.bag_scans import mission_with_bag, scans_from_bag
from birs_core.robot.config import RobotConfig
from birs_core.robot.mission_record import missions_path
from birs_core.robot.service import MissionService

BOX = {"center": [12.0, 12.55], "size": [0.8, 0.5]}  # against CORRIDOR CENTRAL's north wall


def test_a_box_the_model_lacks_is_found_from_the_missions_bag(tmp_path: Path) -> None:
    site = tmp_path / "sample.site.json"
    config = RobotConfig(
        start_room="CORRIDOR OUEST", site=site, record_scans=False, as_built=parse_as_built({"add_boxes": [BOX]})
    )
    service = MissionService(config)
    try:
        service.goal({"v": 1, "to": "CORRIDOR EST"})
        for _ in range(20_000):
            service.cycle()
            if service._recorder.run is None:
                break
        building = service.building
    finally:
        service.close()
    missions = missions_path(site)
    record = mission_with_bag(missions, None)
    log = scans_from_bag(record, missions, model_fingerprint(building))
    assert log.mission == record.mission_id and log.ranges.shape[1] == 720 and log.t.shape[0] > 100
    assert np.all(np.diff(log.t) > 0) and float(np.max(log.covariance[:, 0, 0])) > 0.0
    names = {building.space(r).display_name for r in log.rooms}
    assert names == {s.room.name for s in record.stays}
    comparison = compare_scans(building, log)
    found = [u for room in comparison.rooms for u in room.unexpected]
    assert any(math.dist(u.center, BOX["center"]) < 0.5 for u in found), found


def test_a_damaged_bag_or_an_unknown_mission_is_one_line(tmp_path: Path) -> None:
    missions = tmp_path / "sample.missions.jsonl"
    with pytest.raises(MissionNotFound, match="no mission recorded with a bag"):
        mission_with_bag(missions, None)
    with pytest.raises(MissionNotFound, match="no mission 'nope' with a bag"):
        mission_with_bag(missions, "nope")
    from tests.robot.test_mission_bag import drive

    record, _, missions = drive(tmp_path, "CORRIDOR CENTRAL")
    assert record.bag is not None
    mcap = missions.parent / record.bag.path / f"{record.mission_id}.mcap"
    mcap.write_bytes(mcap.read_bytes()[: mcap.stat().st_size // 2])  # cut short
    with pytest.raises(ScanLogError, match="the mission's bag cannot be read") as refused:
        scans_from_bag(record, missions, "x")
    assert "\n" not in str(refused.value)


def test_birs_compare_reads_the_bag_birs_simulate_recorded_in_a_world_as_built(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    import json

    from birs_core.cli import main
    from tests.conftest import sample_path

    as_built = tmp_path / "as-built.json"
    as_built.write_text(json.dumps({"add_boxes": [BOX]}), encoding="utf-8")
    route = ["--from", "CORRIDOR OUEST", "--to", "CORRIDOR EST", "--as-built", str(as_built), "--json"]
    assert main(["simulate", str(sample_path()), *route]) == 0
    mission = json.loads(capsys.readouterr().out)["mission_id"]
    out = tmp_path / "report"
    assert main(["compare", str(sample_path()), "--mission", mission, "-o", str(out)]) == 0
    report = json.loads((out / "report.json").read_text(encoding="utf-8"))
    assert report["mission"] == mission
    found = [u["center"] for room in report["rooms"] for u in room["unexpected"]]
    assert any(math.dist(c, BOX["center"]) < 0.5 for c in found), found
    assert (out / "deviations.bcf").is_file()


def test_birs_missions_says_what_the_comparison_found_and_how_much_of_each_rooms_walls_was_seen(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Issue 23 item 2: ``birs missions`` shows each scanned room's coverage and what differs."""
    from birs_core.cli import main
    from tests.conftest import sample_path

    site = tmp_path / "sample.site.json"
    config = RobotConfig(start_room="CORRIDOR OUEST", site=site, as_built=parse_as_built({"add_boxes": [BOX]}))
    service = MissionService(config)
    try:
        service.goal({"v": 1, "to": "CORRIDOR EST"})
        for _ in range(20_000):
            service.cycle()
            if service._recorder.run is None:
                break
    finally:
        service.close()  # waits for the bag, then for the comparison under way
    assert main(["missions", str(sample_path()), "--site", str(site)]) == 0
    out = capsys.readouterr().out
    assert "  compared with the model: CORRIDOR CENTRAL: 1 unexpected object" in out, out
    seen = next(line for line in out.splitlines() if line.startswith("  walls seen: "))
    assert "CORRIDOR CENTRAL " in seen and "%" in seen and "(1 found)" in seen
    record = mission_with_bag(missions_path(site), None)
    assert record.bag is not None
    (site.parent / record.bag.path / "report.json").write_text('{"rooms": [{"room": 1', encoding="utf-8")
    assert main(["missions", str(sample_path()), "--site", str(site)]) == 0
    said = capsys.readouterr().out
    assert "  compared with the model: " in said and "cannot be read" in said and "Traceback" not in said
