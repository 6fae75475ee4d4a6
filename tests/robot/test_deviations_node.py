"""Issue 23 item 5 on a real ``birs robot`` process: a mission driven in a world as built is compared
with the model once its bag is closed, a ``compared`` event says what differs, and
``birs/<id>/deviations`` answers the report (and its BCF file), or an error naming why not."""

from __future__ import annotations

import base64
import io
import json
import math
import zipfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from birs_core.protocol import keys
from birs_core.protocol import messages as msg
from tests.robot.harness import ServedRobot, put, query, served_robot

RID = "t-deviations"
BOX = {"center": [12.0, 12.55], "size": [0.8, 0.5]}  # against CORRIDOR CENTRAL's north wall

pytestmark = pytest.mark.timeout(300)


@pytest.fixture(scope="module")
def robot(tmp_path_factory: pytest.TempPathFactory) -> Iterator[ServedRobot]:
    folder = tmp_path_factory.mktemp("deviations")
    as_built = folder / "as-built.json"
    as_built.write_text(json.dumps({"add_boxes": [BOX]}), encoding="utf-8")
    with served_robot(
        ServedRobot, folder, RID, "--start", "CORRIDOR OUEST", "--as-built", str(as_built)
    ) as robot:
        yield robot


def deviations(robot: ServedRobot, payload: dict[str, Any] | bytes | None) -> msg.DeviationsReply:
    reply = query(robot.session, keys.deviations(RID), payload)
    assert reply.ok is not None, reply.err.payload.to_string() if reply.err else "no reply"
    return msg.decode(reply.ok.payload.to_bytes(), msg.DeviationsReply)


def refused(robot: ServedRobot, payload: dict[str, Any] | bytes | None) -> msg.ErrorReply:
    reply = query(robot.session, keys.deviations(RID), payload)
    assert reply.err is not None, "an error reply was expected"
    return msg.decode(reply.err.payload.to_bytes(), msg.ErrorReply)


def test_before_any_comparison_the_query_says_so(robot: ServedRobot) -> None:
    assert "no mission has been compared" in refused(robot, None)["error"]


def test_a_mission_past_a_box_ends_compared_naming_it_and_the_query_answers_the_report(
    robot: ServedRobot,
) -> None:
    e0 = len(robot.events)
    put(robot.session, RID, "goal", {"v": 1, "id": "d1", "to": "CORRIDOR EST"})
    robot.event(e0, "d1", "arrived", timeout=180.0)
    compared = robot.event(e0, "d1", "compared", timeout=90.0)
    assert "CORRIDOR CENTRAL: 1 unexpected object" in compared["message"], compared["message"]
    assert "Traceback" not in robot.process.stderr()
    report = deviations(robot, {"v": 1})
    central = next(r for r in report["rooms"] if r["room"] == "CORRIDOR CENTRAL")
    assert any(math.dist(u["center"], BOX["center"]) < 0.5 for u in central["unexpected"]), central
    assert central["coverage"] is not None and 0.0 < central["coverage"] <= 1.0
    assert "bcf" not in report
    mission = report["mission"]
    assert mission in compared["message"]
    with_bcf = deviations(robot, {"v": 1, "mission": mission, "bcf": True})
    assert with_bcf["rooms"] == report["rooms"]
    assert zipfile.is_zipfile(io.BytesIO(base64.b64decode(with_bcf["bcf"])))
    record = next(m for m in json.loads(json.dumps(_missions(robot))) if m["mission_id"] == mission)
    folder = Path(robot.process.site).parent / record["bag"]["path"]
    assert (folder / "report.json").is_file() and (folder / "deviations.bcf").is_file()


def _missions(robot: ServedRobot) -> list[dict[str, Any]]:
    reply = query(robot.session, keys.missions(RID), {"v": 1})
    assert reply.ok is not None
    return msg.decode(reply.ok.payload.to_bytes(), msg.MissionsReply)["missions"]


@pytest.mark.parametrize(
    ("payload", "words"),
    [
        ({"v": 1, "mission": "nope"}, "unknown mission"),
        ({"v": 1, "mission": "../../etc"}, "mission"),
        ({"v": 1, "mission": 7}, "mission"),
        ({"v": 1, "bcf": "yes"}, "bcf"),
        ({"v": 1, "extra": 1}, "extra"),
        (b"\xff\xfe", "UTF-8"),
        (b"[" * 20000, "deep"),
        (b'{"v": 1, "mission": "' + b"a" * 70000 + b'"}', "refused"),
    ],
)
def test_a_hostile_or_unknown_deviations_query_is_one_error_reply(
    robot: ServedRobot, payload: dict[str, Any] | bytes, words: str
) -> None:
    error = refused(robot, payload)
    assert words in error["error"] or words in error["field"], error
    assert "\n" not in error["error"] and len(error["error"]) <= 1000
