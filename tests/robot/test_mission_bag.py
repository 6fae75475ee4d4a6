"""Each mission's ROS 2 bag (robot/mission_bag.py): what the robot sensed, read back with rosbags,
its rooms' time ranges as the mission record has them, and a bag that fails never fails the mission."""

from __future__ import annotations

import dataclasses
import json
import os
import subprocess
import threading
import time
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore

from birs_core.navigation.drive import Readings
from birs_core.navigation.simulation import SimulatedRobot
from birs_core.protocol import messages as msg
from birs_core.robot import drives, mission_bag
from birs_core.robot.config import RobotConfig
from birs_core.robot.drive_site import DriveSite, OpenedDrive, Pace
from birs_core.robot.mission_bag import BagConfig, bags_folder, laser_scan_beams, remove_old_bags
from birs_core.robot.mission_record import (
    MissionRecord,
    decode_record,
    encode_record,
    missions_path,
    read_missions,
)
from birs_core.robot.service import MissionService

TOPICS = {"/scan", "/birs/pose", "/odom", "/birs/room", "/birs/truth"}


class Kept:
    """A sink keeping every event."""

    def __init__(self) -> None:
        self.events: list[dict[str, Any]] = []

    def publish(self, name: str, message: Mapping[str, object]) -> None:
        if name == "events":
            self.events.append(dict(message))


def drive(
    tmp_path: Path, to: str, bag: BagConfig | None = None, handovers: list[int] | None = None
) -> tuple[MissionRecord, Kept, Path]:
    """A goal driven cycle by cycle on the simulated Jackal, from CORRIDOR OUEST; its record.

    ``handovers`` gets the thread that handed each cycle's readings to the bag (the loop's).
    """
    site = tmp_path / "sample.site.json"
    config = RobotConfig(start_room="CORRIDOR OUEST", site=site, record_scans=False, bag=bag or BagConfig())
    service = MissionService(config)
    kept = Kept()
    service.attach(kept)
    if handovers is not None:
        recorder = service._recorder
        sample = recorder.sample

        def handed(*args: Any) -> None:
            handovers.append(threading.get_ident())
            sample(*args)

        recorder.sample = handed  # type: ignore[method-assign]
    try:
        service.goal({"v": 1, "to": to})
        for _ in range(30_000):
            service.cycle()
            if any(e["kind"] == "recorded" and "mission log" in e["message"] for e in kept.events):
                break
    finally:
        service.close()
    (record,) = read_missions(missions_path(site)).records
    return record, kept, missions_path(site)


def read_bag(path: Path) -> dict[str, list[tuple[int, Any]]]:
    store = get_typestore(Stores.ROS2_JAZZY)
    out: dict[str, list[tuple[int, Any]]] = {}
    with Reader(path) as reader:
        for connection, stamp, raw in reader.messages():
            out.setdefault(connection.topic, []).append((stamp, store.deserialize_cdr(raw, connection.msgtype)))
    return out


@pytest.fixture(scope="module")
def mission(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[MissionRecord, Kept, Path]]:
    yield drive(tmp_path_factory.mktemp("bag"), "SALLE 103")


def test_a_mission_writes_a_bag_rosbags_reads_back_with_scans_poses_odometry_and_rooms(
    mission: tuple[MissionRecord, Kept, Path],
) -> None:
    record, kept, missions = mission
    assert record.outcome.value == "arrived" and record.mission_id
    assert record.bag is not None and record.bag.closed == "complete" and record.bag.dropped == 0
    assert record.bag.path == f"{bags_folder(missions).name}/{record.mission_id}"
    folder = missions.parent / record.bag.path
    bag_files = {f"{record.mission_id}.mcap", "metadata.yaml"}  # and the comparison's (robot/mission_compare.py)
    assert bag_files <= {p.name for p in folder.iterdir()} <= bag_files | {"report.json", "deviations.bcf"}
    messages = read_bag(folder)
    assert set(messages) == TOPICS
    assert sum(len(m) for m in messages.values()) == record.bag.messages
    scans = messages["/scan"]
    assert len(scans) > 50 and len(scans[0][1].ranges) == 720
    assert scans[0][1].header.frame_id == "base_link" and scans[0][1].angle_increment > 0
    pose = messages["/birs/pose"][-1][1]
    assert pose.header.frame_id == "map" and pose.pose.covariance[0] > 0.0
    assert len(messages["/odom"]) == len(messages["/birs/pose"]) > len(scans)
    stamps = [s for s, _ in messages["/birs/pose"]]
    assert stamps == sorted(stamps) and record.bag.ns(0.0) <= stamps[0] and stamps[-1] <= record.bag.ns(record.bag.end)
    # the bag is the mission's: its clock starts when the record does
    assert record.bag.start_us == round(record.started.timestamp() * 1e6)
    assert any("what the robot sensed is in" in e["message"] for e in kept.events)


def test_the_rooms_of_the_bag_match_the_stays_of_the_record(mission: tuple[MissionRecord, Kept, Path]) -> None:
    record, _, missions = mission
    assert record.bag is not None
    rooms = messages_rooms(missions.parent / record.bag.path)
    assert [r["name"] for _, r in rooms] == [s.room.name for s in record.stays] == [r.name for r in record.bag.rooms]
    bag = record.bag
    for stay, ranged, (stamp, _) in zip(record.stays, bag.rooms, rooms, strict=True):
        assert ranged.room == stay.room.global_id
        assert ranged.entered == pytest.approx(stay.entered, abs=1e-3)  # the record keeps ms
        assert stamp == bag.ns(ranged.entered)
        if stay.left is not None:
            assert ranged.left == pytest.approx(stay.left, abs=1e-3)
    assert bag.rooms[-1].left == bag.end
    # each room's range holds that room's scans
    messages = read_bag(missions.parent / bag.path)
    last = bag.rooms[-1]
    assert any(bag.ns(last.entered) <= s <= bag.ns(last.left or 0.0) for s, _ in messages["/scan"])


def test_a_record_with_its_bag_reads_back_equal_and_is_a_valid_missions_reply(
    mission: tuple[MissionRecord, Kept, Path],
) -> None:
    record, _, missions = mission
    line = missions.read_text(encoding="utf-8").splitlines()[-1]
    assert decode_record(json.loads(line)) == record
    reply = {"v": 1, "missions": [dict(encode_record(record))], "skipped": []}
    assert msg.decode(json.dumps(reply), msg.MissionsReply)["missions"][0]["bag"]["path"] == record.bag.path  # type: ignore[union-attr]


def messages_rooms(path: Path) -> list[tuple[int, dict[str, str]]]:
    return [(s, json.loads(m.data)) for s, m in read_bag(path)["/birs/room"]]


def test_an_unwritable_bag_folder_is_one_error_and_the_mission_still_arrives(tmp_path: Path) -> None:
    bags_folder(missions_path(tmp_path / "sample.site.json")).write_text("not a folder", encoding="utf-8")
    record, kept, _ = drive(tmp_path, "CORRIDOR CENTRAL")
    errors = [e for e in kept.events if e["kind"] == "error"]
    assert len(errors) == 1 and "the mission is not recorded in a bag" in errors[0]["message"]
    assert record.outcome.value == "arrived"
    assert record.bag is not None and record.bag.closed == "not written" and record.bag.messages == 0


def test_a_disk_filling_up_closes_a_valid_bag_with_one_error_and_the_mission_goes_on(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(mission_bag, "_DISK_CHECK", 50_000)
    monkeypatch.setattr(mission_bag, "_free_bytes", lambda path: 1_000)  # the reserve is gone
    record, kept, missions = drive(tmp_path, "CORRIDOR CENTRAL")
    errors = [e for e in kept.events if e["kind"] == "error"]
    assert len(errors) == 1 and "the disk is nearly full" in errors[0]["message"]
    assert record.outcome.value == "arrived"
    assert record.bag is not None and record.bag.closed == "disk full"
    messages = read_bag(missions.parent / record.bag.path)
    assert 0 < sum(len(m) for m in messages.values()) == record.bag.messages


def test_a_write_that_fails_is_one_error_the_bag_keeps_what_was_written_and_the_mission_goes_on(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    real = mission_bag._Output.write
    calls = {"n": 0}

    def failing(self: Any, *args: Any) -> int:
        calls["n"] += 1
        if calls["n"] > 100:
            raise OSError(5, "Input/output error")
        return real(self, *args)

    monkeypatch.setattr(mission_bag._Output, "write", failing)
    record, kept, missions = drive(tmp_path, "CORRIDOR CENTRAL")
    errors = [e for e in kept.events if e["kind"] == "error"]
    assert len(errors) == 1 and "Input/output error" in errors[0]["message"]
    assert record.outcome.value == "arrived" and record.bag is not None and record.bag.closed == "error"
    assert sum(len(m) for m in read_bag(missions.parent / record.bag.path).values()) == record.bag.messages > 0


@pytest.fixture
def small_disk(tmp_path: Path) -> Iterator[Path]:
    """A 2 MiB file system (tmpfs, mounted as root), or the test is skipped where it cannot be."""
    mount = tmp_path / "small-disk"
    mount.mkdir()
    done = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", "size=2m", "tmpfs", str(mount)], capture_output=True, check=False
    )
    if done.returncode != 0:
        pytest.skip(f"no small file system to fill here: {done.stderr.decode(errors='replace').strip()}")
    try:
        yield mount
    finally:
        subprocess.run(["umount", str(mount)], check=False)


def test_a_disk_that_really_fills_is_one_error_the_bag_is_closed_valid_and_the_mission_arrives(
    tmp_path: Path, small_disk: Path
) -> None:
    site = tmp_path / "run" / "sample.site.json"
    site.parent.mkdir()
    bags_folder(missions_path(site)).symlink_to(small_disk)  # the bags on a disk of 2 MiB, the record not
    record, kept, missions = drive(site.parent, "CORRIDOR EST", BagConfig(reserve_mb=0))  # no early close
    errors = [e for e in kept.events if e["kind"] == "error"]
    assert len(errors) == 1 and "No space left on device" in errors[0]["message"]
    assert record.outcome.value == "arrived" and record.bag is not None and record.bag.closed == "disk full"
    folder = missions.parent / record.bag.path
    assert sum(len(m) for m in read_bag(folder).values()) == record.bag.messages > 0
    bag_files = {f"{record.mission_id}.mcap", "metadata.yaml"}  # and the comparison's (robot/mission_compare.py)
    assert bag_files <= {p.name for p in folder.iterdir()} <= bag_files | {"report.json", "deviations.bcf"}


def test_a_close_the_disk_refuses_still_leaves_a_valid_bag(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from rosbags.rosbag2 import Writer

    real = Writer.close
    refused = {"once": True}

    def close(self: Any) -> None:
        if refused.pop("once", False):
            raise OSError(28, "No space left on device")  # the index does not fit, the first time
        real(self)

    monkeypatch.setattr(Writer, "close", close)
    record, kept, missions = drive(tmp_path, "CORRIDOR CENTRAL")
    errors = [e for e in kept.events if e["kind"] == "error"]
    assert len(errors) == 1 and "could not be closed at once" in errors[0]["message"]
    assert record.outcome.value == "arrived" and record.bag is not None and record.bag.closed == "disk full"
    assert sum(len(m) for m in read_bag(missions.parent / record.bag.path).values()) == record.bag.messages > 0


def test_the_size_cap_closes_a_valid_bag_and_says_so(tmp_path: Path) -> None:
    record, kept, missions = drive(tmp_path, "CORRIDOR CENTRAL", BagConfig(max_mb=0.3))
    assert record.outcome.value == "arrived" and record.bag is not None and record.bag.closed == "size cap"
    assert any("reached its 0.3 MB cap" in e["message"] for e in kept.events)
    folder = missions.parent / record.bag.path
    size = sum(f.stat().st_size for f in folder.iterdir())
    assert size <= 0.3e6 + 16_000  # the cap, and metadata.yaml beside the MCAP file
    assert sum(len(m) for m in read_bag(folder).values()) == record.bag.messages > 0


def test_retention_removes_the_bags_older_than_the_days_kept_and_says_which(tmp_path: Path) -> None:
    folder = bags_folder(missions_path(tmp_path / "sample.site.json"))
    for name, age_days in (("old-1", 10), ("old-2", 8), ("recent", 1)):
        bag = folder / name
        bag.mkdir(parents=True)
        (bag / "metadata.yaml").write_text("x", encoding="utf-8")
        (bag / f"{name}.mcap").write_bytes(b"")
        then = time.time() - age_days * 86400
        os.utime(bag, (then, then))
    (folder / "notes").mkdir()  # not a bag: never removed
    os.utime(folder / "notes", (0, 0))
    record, kept, _ = drive(tmp_path, "CORRIDOR CENTRAL", BagConfig(keep_days=7))
    said = [e["message"] for e in kept.events if e["message"].startswith("removed")]
    assert said == ["removed 2 bags older than 7 days: old-1, old-2"]
    assert sorted(p.name for p in folder.iterdir()) == sorted(["notes", "recent", record.mission_id])


def test_remove_old_bags_keeps_everything_within_the_days() -> None:
    assert remove_old_bags(Path("/nonexistent-folder"), 1.0, time.time()) == []


def test_a_bag_off_a_laser_mounted_off_centre_keeps_its_bearings_in_even_bins() -> None:
    angles = np.array([-0.2, -0.1, 0.0004, 0.1, 0.2])
    a0, inc, ranges = laser_scan_beams(np.array([1.0, 2.0, 3.0, 4.0, np.inf]), angles)
    assert (a0, round(inc, 6)) == (-0.2, 0.1)
    assert ranges.tolist() == [1.0, 2.0, 3.0, 4.0, np.inf]


def test_recording_opens_serialises_and_writes_nothing_on_the_control_loops_thread(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The loop only hands each cycle's readings over; what that costs it is bench/mission_bag.py's."""
    threads: dict[str, set[int]] = {}
    for name in ("__init__", "write", "close"):
        real = getattr(mission_bag._Output, name)

        def seen(*args: Any, _real: Any = real, _name: str = name) -> Any:
            threads.setdefault(_name, set()).add(threading.get_ident())
            return _real(*args)

        monkeypatch.setattr(mission_bag._Output, name, seen)
    handovers: list[int] = []
    record, _, _ = drive(tmp_path, "CORRIDOR CENTRAL", handovers=handovers)
    assert record.bag is not None and record.bag.messages > 0 and len(handovers) > 50
    assert set(handovers) == {threading.get_ident()}  # drive() runs the loop's cycles on this thread
    assert set(threads) == {"__init__", "write", "close"}
    assert threading.get_ident() not in set().union(*threads.values())


def test_a_writer_that_falls_behind_drops_samples_counts_them_and_says_so_once(tmp_path: Path) -> None:
    record, kept, missions = drive(tmp_path, "CORRIDOR CENTRAL", BagConfig(queue=1, poll=1.0))
    assert record.outcome.value == "arrived" and record.bag is not None and record.bag.dropped > 0
    said = [e for e in kept.events if "fell behind" in e["message"]]
    assert len(said) == 1
    assert sum(len(m) for m in read_bag(missions.parent / record.bag.path).values()) == record.bag.messages


class UnknowingJackal(SimulatedRobot):
    """The simulated Jackal as a ROS 2 robot's drive reads it: no ground truth in its readings."""

    def read(self) -> Readings:
        return dataclasses.replace(super().read(), truth=None)


def _unknowing_drive(site: DriveSite) -> OpenedDrive:
    cfg = site.config
    robot = UnknowingJackal(site.grid, site.start_pose, site.rng, config=cfg.simulation)
    return OpenedDrive(robot, Pace(cfg.dt, True), cfg.simulation.navigator, robot.odom.pose.copy(), lambda: None)


def test_a_drive_without_ground_truth_is_recorded_the_same_from_its_readings(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setitem(drives.DRIVES, "sim", _unknowing_drive)
    record, _, missions = drive(tmp_path, "CORRIDOR CENTRAL")
    assert record.bag is not None and record.bag.closed == "complete"
    messages = read_bag(missions.parent / record.bag.path)
    assert set(messages) == TOPICS - {"/birs/truth"}
    assert [json.loads(m.data)["name"] for _, m in messages["/birs/room"]] == [s.room.name for s in record.stays]


def test_a_missions_end_never_waits_for_its_bag_and_the_records_keep_the_order_the_missions_ended(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    real = mission_bag._Output.close
    slow = {"first": True}
    release, closed = threading.Event(), threading.Event()

    def slow_close(self: Any) -> None:
        if slow.pop("first", False):
            release.wait(10.0)  # the first bag takes long to close: until the test lets it
            real(self)
            closed.set()
            return
        real(self)

    monkeypatch.setattr(mission_bag._Output, "close", slow_close)
    site = tmp_path / "sample.site.json"
    service = MissionService(RobotConfig(start_room="CORRIDOR OUEST", site=site, record_scans=False))
    kept = Kept()
    service.attach(kept)
    try:
        service.goal({"v": 1, "to": "SALLE 103", "id": "first"})
        for _ in range(100):
            service.cycle()
        service.goal({"v": 1, "to": "CORRIDOR CENTRAL", "id": "second"})
        service.cycle()  # applies the second goal: the first mission ends, replaced
        assert not closed.is_set()  # the cycle did not wait for the first bag, still closing
        release.set()
        for _ in range(20_000):
            service.cycle()
            if service._recorder.run is None:
                break
    finally:
        service.close()
    records = read_missions(missions_path(site)).records
    assert [(r.command_id, r.outcome.value) for r in records] == [("first", "replaced"), ("second", "arrived")]
    assert all(r.bag is not None and r.bag.closed == "complete" for r in records)


def test_no_bag_is_written_with_a_cap_of_zero(tmp_path: Path) -> None:
    record, _, missions = drive(tmp_path, "CORRIDOR CENTRAL", BagConfig(max_mb=0))
    assert record.bag is None and record.mission_id
    assert not bags_folder(missions).exists()


def test_birs_simulate_records_a_mission_across_storeys_on_one_clock_in_one_bag(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from birs_core.cli import main
    from tests.conftest import sample_building, sample_path

    site = tmp_path / "s.site.json"
    site.write_text('{"v": 1, "spaces": {}}', encoding="utf-8")
    args = ["simulate", str(sample_path()), "--from", "CORRIDOR OUEST", "--to", "COULOIR ETAGE", "--site", str(site)]
    assert main([*args, "--json", "--lift-delay", "4"]) == 0
    summary = json.loads(capsys.readouterr().out)
    (record,) = read_missions(missions_path(site)).records
    assert record.mission_id == summary["mission_id"] and record.requested_by == "birs simulate"
    assert [s.room.name for s in record.stays][-1] == "COULOIR ETAGE"
    times = [t for s in record.stays for t in (s.entered, s.left) if t is not None]
    assert times == sorted(times) and times[-1] == pytest.approx(summary["sim_time_s"], abs=0.1)
    assert record.bag is not None and record.bag.closed == "complete"
    storeys = {s.global_id for s in sample_building().storeys}
    assert {r.storey for r in record.bag.rooms} == storeys  # both storeys, in one bag
    rooms = messages_rooms(missions_path(site).parent / record.bag.path)
    assert [r["name"] for _, r in rooms] == [s.room.name for s in record.stays]
    assert [stamp for stamp, _ in rooms] == [record.bag.ns(r.entered) for r in record.bag.rooms]
