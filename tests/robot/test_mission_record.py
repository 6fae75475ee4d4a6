"""Mission records on real files: one whole line per mission, durable appends, a reader that
skips damaged lines and says why; and ``birs missions`` listing them.

(The CLI tests sit here with the records they list; they test ``birs_core/cli/missions.py``.)
"""

from __future__ import annotations

import dataclasses
import datetime as dt
import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from birs_core.bim.model import Building
from birs_core.cli import main
from birs_core.navigation.mission import RoomVisit
from birs_core.protocol.messages import Event
from birs_core.robot.mission_record import (
    MAX_LINE_BYTES,
    EdgeRef,
    MissionKind,
    MissionRecord,
    MissionRecordError,
    Outcome,
    RoomRef,
    RoomStay,
    append_mission,
    decode_record,
    doors_passed,
    encode_record,
    missions_path,
    read_missions,
    record_mission,
)
from birs_core.topology.build import build_hypergraph
from birs_core.topology.hypergraph import Hypergraph
from birs_core.topology.planner import SemanticPath
from tests.topology.conftest import gid, memory_sample, plan_rooms

REPO = Path(__file__).resolve().parents[2]
STARTED = dt.datetime(2026, 12, 13, 9, 30, tzinfo=dt.UTC)


def event(t: float, kind: str, message: str, room: str | None) -> Event:
    return {
        "v": 1,
        "t": t,
        "kind": kind,
        "message": message,
        "id": 7,
        "command": None,
        "field": "",
        "room": room,
    }


def sample_mission(
    building: Building | None = None, *, outcome: Outcome = Outcome.ARRIVED, events: int = 2
) -> tuple[MissionRecord, Hypergraph, SemanticPath]:
    """CORRIDOR OUEST → SALLE 103 as planned and driven, the mission clock reading 100 s at the start."""
    building = building or memory_sample()
    graph = build_hypergraph(building)
    path = plan_rooms(building, "CORRIDOR OUEST", "SALLE 103", alternatives=1).best
    visits = [
        RoomVisit(gid("C01"), "CORRIDOR OUEST", 100.0, 104.5),
        RoomVisit(gid("C02"), "CORRIDOR CENTRAL", 104.5, 121.25),
        RoomVisit(gid("103"), "SALLE 103", 121.25, None),
    ]
    published = [
        event(100.0 + i, "replanned", f"leg {i} blocked", "CORRIDOR CENTRAL") for i in range(events - 1)
    ]
    published.append(event(130.0, "arrived", "arrived at SALLE 103", "SALLE 103"))
    record = record_mission(
        graph=graph,
        paths=[path],
        kind=MissionKind.GOAL,
        targets=[RoomRef(gid("103"), "SALLE 103")],
        robot_id="jackal",
        requested_by="dashboard",
        command_id=7,
        plan_id="p-1",
        planned_weight=path.total_weight,
        started=STARTED,
        ended=STARTED + dt.timedelta(seconds=30),
        clock_start=100.0,
        visits=visits,
        events=published,
        outcome=outcome,
        message="arrived",
    )
    return record, graph, path


@pytest.fixture
def missions(tmp_path: Path) -> Path:
    return tmp_path / "sample.missions.jsonl"


# -- the record ----------------------------------------------------------------------------------------


def test_a_record_keeps_the_plan_the_stays_the_doors_and_the_events() -> None:
    record, _, path = sample_mission()
    assert [r.name for r in record.planned_rooms] == ["CORRIDOR OUEST", "CORRIDOR CENTRAL", "SALLE 103"]
    assert [e.name for e in record.planned_edges] == [e.name for e in path.hyperedges]
    assert record.planned_weight == path.total_weight
    assert record.stays[0] == RoomStay(RoomRef(gid("C01"), "CORRIDOR OUEST"), 0.0, 4.5)
    assert record.stays[-1].left is None
    assert [(d.edge.name if d.edge else None, d.t) for d in record.doors] == [
        (path.hyperedges[0].name, 4.5),
        ("D-103", 21.25),
    ]
    assert [(e.t, e.kind) for e in record.events] == [(0.0, "replanned"), (30.0, "arrived")]
    assert record.started.tzinfo is dt.UTC


def test_a_door_the_plan_did_not_take_is_found_in_the_map_and_a_jump_has_no_door() -> None:
    building = memory_sample()
    graph = build_hypergraph(building)
    stays = [
        RoomStay(RoomRef(gid("C02"), "CORRIDOR CENTRAL"), 0.0, 3.0),
        RoomStay(RoomRef(gid("106"), "SALLE DE REUNION 106"), 3.0, 9.0),
        RoomStay(RoomRef(gid("103"), "SALLE 103"), 9.0, None),  # no door joins 106 and 103
    ]
    passes = doors_passed(graph, stays)
    assert passes[0].edge == EdgeRef("door", gid("D-106"), "D-106")
    assert passes[1].edge is None
    assert (passes[1].from_room, passes[1].to_room, passes[1].t) == (gid("106"), gid("103"), 9.0)


def test_a_tour_lists_each_room_where_two_legs_meet_once() -> None:
    building = memory_sample()
    graph = build_hypergraph(building)
    first = plan_rooms(building, "CORRIDOR OUEST", "BUREAU 101", alternatives=1).best
    second = plan_rooms(building, "BUREAU 101", "SALLE 103", alternatives=1).best
    record = record_mission(
        graph=graph, paths=[first, second], kind=MissionKind.TOUR,
        targets=[RoomRef(gid("101"), "BUREAU 101"), RoomRef(gid("103"), "SALLE 103")],
        robot_id="jackal", requested_by="", command_id=None, plan_id=None, planned_weight=1.0,
        started=STARTED, ended=STARTED, clock_start=0.0, visits=[], events=[], outcome=Outcome.STOPPED, message="",
    )  # fmt: skip
    names = [r.name for r in record.planned_rooms]
    assert names == ["CORRIDOR OUEST", "CORRIDOR CENTRAL", "BUREAU 101", "CORRIDOR CENTRAL", "SALLE 103"]
    assert len(record.planned_edges) == len(first.hyperedges) + len(second.hyperedges)


def test_missions_sit_beside_the_site_file() -> None:
    assert missions_path(Path("/s/b.site.json")) == Path("/s/b.missions.jsonl")
    assert missions_path(Path("/s/my site.json")) == Path("/s/my site.missions.jsonl")


# -- appending -----------------------------------------------------------------------------------------


def test_each_mission_is_one_whole_line_and_reads_back_equal(missions: Path) -> None:
    first, _, _ = sample_mission()
    second, _, _ = sample_mission(outcome=Outcome.STOPPED)
    append_mission(missions, first)
    append_mission(missions, second)
    raw = missions.read_bytes()
    assert raw.count(b"\n") == 2 and raw.endswith(b"\n")
    assert all(json.loads(line)["v"] == 1 for line in raw.splitlines())
    log = read_missions(missions)
    assert log.records == (first, second)
    assert log.skipped == ()


def test_an_append_after_a_torn_line_starts_a_line_of_its_own(missions: Path) -> None:
    record, _, _ = sample_mission()
    append_mission(missions, record)
    with missions.open("ab") as out:
        out.write(b'{"v": 1, "robot_id": "jack')  # a writer died mid-line
    append_mission(missions, record)
    log = read_missions(missions)
    assert log.records == (record, record)
    assert len(log.skipped) == 1
    assert log.skipped[0].startswith(f"{missions}:2: not a JSON record")


def test_a_record_too_long_for_a_line_drops_entries_from_its_middle(missions: Path) -> None:
    record, _, _ = sample_mission(events=400)
    append_mission(missions, record, max_line_bytes=8000)
    line = missions.read_bytes()
    assert len(line) <= 8000
    (kept,) = read_missions(missions).records
    assert kept.truncated
    assert 0 < len(kept.events) < len(record.events)
    assert kept.events[0] == record.events[0] and kept.events[-1] == record.events[-1]
    assert kept.stays == record.stays


def test_a_record_with_a_weight_json_cannot_carry_is_refused_before_writing(missions: Path) -> None:
    record, _, _ = sample_mission()
    with pytest.raises(MissionRecordError, match="cannot hold"):
        append_mission(missions, dataclasses.replace(record, planned_weight=float("nan")))
    assert not missions.exists()


def test_a_missions_file_that_cannot_be_opened_is_one_error(tmp_path: Path) -> None:
    record, _, _ = sample_mission()
    with pytest.raises(MissionRecordError, match="cannot open the missions file"):
        append_mission(tmp_path / "no such folder" / "m.missions.jsonl", record)


WRITER = textwrap.dedent(
    """
    import datetime as dt, resource, signal, sys
    from pathlib import Path
    from tests.robot.test_mission_record import sample_mission
    from birs_core.robot.mission_record import MissionRecordError, append_mission
    path, mode = Path(sys.argv[1]), sys.argv[2]
    record, _, _ = sample_mission()
    if mode == "full":  # the disk is full after a few bytes more
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        size = path.stat().st_size + 20
        resource.setrlimit(resource.RLIMIT_FSIZE, (size, size))
        try:
            append_mission(path, record)
        except MissionRecordError as exc:
            print(exc)
    else:
        for _ in range(int(mode)):
            append_mission(path, record)
    """
)


def run_writer(path: Path, mode: str) -> subprocess.Popen[str]:
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    return subprocess.Popen(
        [sys.executable, "-c", WRITER, str(path), mode], cwd=REPO, env=env, stdout=subprocess.PIPE, text=True
    )


def test_a_write_cut_short_is_taken_back_whole(missions: Path) -> None:
    record, _, _ = sample_mission()
    append_mission(missions, record)
    before = missions.read_bytes()
    writer = run_writer(missions, "full")
    out, _ = writer.communicate(timeout=300)
    assert writer.returncode == 0
    assert "cannot append the mission record" in out
    assert missions.read_bytes() == before


def test_two_robots_appending_at_once_leave_only_whole_lines(missions: Path) -> None:
    writers = [run_writer(missions, "40") for _ in range(2)]
    for writer in writers:
        writer.communicate(timeout=300)
        assert writer.returncode == 0
    log = read_missions(missions)
    assert log.skipped == ()
    assert len(log.records) == 80


# -- reading -------------------------------------------------------------------------------------------


def damaged_lines() -> dict[str, bytes]:
    good = encode_record(sample_mission()[0])
    return {
        "not a JSON record": b"this is not json",
        "not UTF-8 text": b'{"v": 1, "robot_id": "\xff"}',
        "nested too deeply": b"[" * 100_000 + b"]" * 100_000,
        "planned_weight: expected float": json.dumps({**good, "planned_weight": "heavy"}).encode(),
        "planned_weight: inf is not a finite number": json.dumps(
            {**good, "planned_weight": float("inf")}
        ).encode(),
        "unknown field(s) 'hazzard'": json.dumps({**good, "hazzard": True}).encode(),
        "v: expected 1": json.dumps({**good, "v": 2}).encode(),
        "stays[0].entered: expected float": json.dumps(
            {**good, "stays": [{**good["stays"][0], "entered": True}]}
        ).encode(),
        "started: '2026-12-13T09:30:00' has no time zone": json.dumps(
            {**good, "started": "2026-12-13T09:30:00"}
        ).encode(),
        "'flying' is not a valid Outcome": json.dumps({**good, "outcome": "flying"}).encode(),
        "expected an object, found list": b"[1, 2, 3]",
    }


def test_every_damaged_line_is_skipped_with_its_line_number_and_why(missions: Path) -> None:
    record, _, _ = sample_mission()
    good = json.dumps(encode_record(record)).encode()
    damaged = damaged_lines()
    missions.write_bytes(b"\n".join([good, *damaged.values(), good]) + b"\n")
    log = read_missions(missions)
    assert log.records == (record, record)
    assert len(log.skipped) == len(damaged)
    for number, (why, message) in enumerate(zip(damaged, log.skipped, strict=True), start=2):
        assert message.startswith(f"{missions}:{number}: ")
        assert why in message
        assert message.endswith(", skipped")


def test_a_line_over_the_cap_is_skipped_without_being_read_whole(missions: Path) -> None:
    record, _, _ = sample_mission()
    good = json.dumps(encode_record(record)).encode()
    missions.write_bytes(good + b"\n" + b"x" * (3 * 65536) + b"\n" + good + b"\n")
    log = read_missions(missions, max_line_bytes=65536)
    assert log.records == (record, record)
    assert log.skipped == (f"{missions}:2: longer than 65536 bytes, skipped",)
    assert len(good) <= MAX_LINE_BYTES


def test_no_missions_file_is_no_missions(missions: Path) -> None:
    log = read_missions(missions)
    assert log.records == () and log.skipped == ()


def test_decoding_names_the_first_bad_field() -> None:
    good = encode_record(sample_mission()[0])
    with pytest.raises(MissionRecordError, match=r"targets\[0\]\.name: missing"):
        decode_record({**good, "targets": [{"id": "X"}]})


# -- birs missions ----------------------------------------------------------------------------------------


@pytest.fixture
def model(tmp_path: Path) -> Path:
    path = tmp_path / "sample.ifc"
    path.write_bytes(b"")  # birs missions reads only the missions file beside the model
    return path


def test_birs_missions_lists_each_mission_in_words(
    model: Path, missions: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    append_mission(missions, sample_mission()[0])
    append_mission(missions, sample_mission(outcome=Outcome.STOPPED)[0])
    assert main(["missions", str(model)]) == 0
    out = capsys.readouterr().out
    lines = out.splitlines()
    assert (
        lines[0]
        == "2026-12-13 09:30:00 UTC  goal to SALLE 103: arrived after 30 s (robot jackal, asked by dashboard, id 7)"
    )
    assert "  planned: CORRIDOR OUEST → CORRIDOR CENTRAL → SALLE 103 (weight " in out
    assert "  driven: CORRIDOR OUEST 0.0 s–4.5 s → CORRIDOR CENTRAL 4.5 s–21.2 s → SALLE 103 21.2 s–" in lines
    assert "  through: passage CORRIDOR OUEST – CORRIDOR CENTRAL at 4.5 s; door D-103 at 21.2 s" in lines
    assert "  30.0 s arrived: arrived at SALLE 103" in lines
    assert "goal to SALLE 103: stopped after 30 s" in out


def test_birs_missions_json_is_the_records_and_last_keeps_the_newest(
    model: Path, missions: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    first, second = sample_mission()[0], sample_mission(outcome=Outcome.FAILED)[0]
    append_mission(missions, first)
    append_mission(missions, second)
    assert main(["missions", str(model), "--json"]) == 0
    document = json.loads(capsys.readouterr().out)
    assert [decode_record(d) for d in document] == [first, second]
    assert main(["missions", str(model), "--json", "--last", "1"]) == 0
    assert [d["outcome"] for d in json.loads(capsys.readouterr().out)] == ["failed"]


def test_birs_missions_warns_of_a_damaged_line_and_lists_the_rest(
    model: Path, missions: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    append_mission(missions, sample_mission()[0])
    with missions.open("ab") as out:
        out.write(b"{garbage\n")
    append_mission(missions, sample_mission()[0])
    assert main(["missions", str(model), "--json"]) == 0
    captured = capsys.readouterr()
    assert len(json.loads(captured.out)) == 2
    assert captured.err.startswith(f"birs: warning: {missions}:2: not a JSON record")


def test_birs_missions_without_missions_says_so(model: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["missions", str(model)]) == 0
    assert capsys.readouterr().out.startswith("no missions recorded in ")
    assert main(["missions", str(model), "--json"]) == 0
    assert json.loads(capsys.readouterr().out) == []


def test_birs_missions_of_a_missing_model_is_one_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["missions", str(tmp_path / "nope.ifc")]) == 2
    assert capsys.readouterr().err.strip() == f"birs: error: {tmp_path / 'nope.ifc'}: no such file"


def test_birs_missions_reads_beside_a_site_file_given(
    tmp_path: Path, model: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    site = tmp_path / "elsewhere" / "chantier.site.json"
    site.parent.mkdir()
    append_mission(missions_path(site), sample_mission()[0])
    assert main(["missions", str(model), "--site", str(site), "--json"]) == 0
    assert len(json.loads(capsys.readouterr().out)) == 1
