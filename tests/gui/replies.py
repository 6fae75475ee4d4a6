"""Protocol documents of the sample building, made with the library as the robot makes them."""

from __future__ import annotations

import base64
import datetime as dt
import functools
import io
from pathlib import Path
from typing import Any

import numpy as np
from PIL import Image

from birs_core.bim.rooms import resolve_space
from birs_core.bim.site_status import effective_status, with_hazard
from birs_core.protocol import messages as msg
from birs_core.topology.build import build_hypergraph
from birs_core.topology.export import plan_to_json
from birs_core.topology.planner import plan
from birs_core.topology.weights import WeightsConfig, compute_weights
from tests.conftest import sample_building

TODAY = dt.date(2026, 12, 13)


@functools.cache
def building_reply(site: Path) -> msg.BuildingReply:
    """The robot's building reply (``RobotNode.building_reply``), site status kept in ``site``."""
    from birs_core.robot.config import RobotConfig
    from birs_core.robot.node import RobotNode

    node = RobotNode(RobotConfig(site=site), today=lambda: TODAY)
    return msg.check(node.building_reply(), msg.BuildingReply)


def map_reply(storey: str) -> msg.MapReply:
    """A 40 m x 24 m grid at 0.5 m, free inside a wall ring, as a grey PNG."""
    pixels = np.full((48, 80), 254, dtype=np.uint8)
    pixels[[0, -1], :] = 0
    pixels[:, [0, -1]] = 0
    buffer = io.BytesIO()
    Image.fromarray(pixels, mode="L").save(buffer, format="PNG")
    return msg.check(
        {"v": 1, "storey": storey, "storey_name": "Rez-de-chaussée", "resolution": 0.5, "origin": [-0.5, -0.5],
         "width": 80, "height": 48, "png": base64.b64encode(buffer.getvalue()).decode("ascii")},
        msg.MapReply,
    )  # fmt: skip


def plan_reply(start: str, goal: str, hazards: tuple[str, ...] = ()) -> msg.PlanReply:
    """The planner's reply between two rooms named as the supervisor names them."""
    building = sample_building()
    status = effective_status(building, {})
    for room in hazards:
        status = with_hazard(status, resolve_space(building, room).global_id, "works")
    graph = build_hypergraph(building, status)
    weights = compute_weights(graph, WeightsConfig(), TODAY)
    result = plan(
        graph, weights, resolve_space(building, start).global_id, resolve_space(building, goal).global_id
    )
    return msg.check({"v": 1, **plan_to_json(result)}, msg.PlanReply)


def pose(x: float, y: float, yaw: float, room: str | None = "CORRIDOR OUEST") -> msg.Pose:
    """A pose message with the estimate at ``(x, y, yaw)`` and the truth 0.1 m east of it."""
    cov = [[0.01, 0.0, 0.0], [0.0, 0.01, 0.0], [0.0, 0.0, 0.001]]
    return msg.check(
        {"v": 1, "t": 1.0, "estimate": {"x": x, "y": y, "yaw": yaw, "cov": cov},
         "truth": {"x": x + 0.1, "y": y, "yaw": yaw}, "room": room},
        msg.Pose,
    )  # fmt: skip


def event(kind: str, command: str | None, command_id: str | None, message: str = "") -> msg.Event:
    """An event message."""
    document: dict[str, Any] = {"v": 1, "t": 2.0, "kind": kind, "message": message, "id": command_id,
                                "command": command, "field": "", "room": None}  # fmt: skip
    return msg.check(document, msg.Event)


def status(state: str, leg: int = 0, legs: int = 0, room: str | None = "CORRIDOR OUEST") -> msg.Status:
    """A status message."""
    return msg.check(
        {"v": 1, "t": 3.0, "state": state, "leg": leg, "legs": legs, "current_room": room, "goal": None,
         "goal_id": None, "warning": "", "message": ""},
        msg.Status,
    )  # fmt: skip


def tour_reply(start: str, rooms: tuple[str, ...], hazards: tuple[str, ...] = ()) -> msg.TourReply:
    """The robot's answer to ``birs/<id>/tour``: the round from ``start`` through ``rooms`` (names)."""
    from birs_core.topology.tours import plan_tour, tour_to_json

    building = sample_building()
    status = effective_status(building, {})
    for room in hazards:
        status = with_hazard(status, resolve_space(building, room).global_id, "works")
    graph = build_hypergraph(building, status)
    weights = compute_weights(graph, WeightsConfig(), TODAY)
    ids = [resolve_space(building, r).global_id for r in rooms]
    tour = plan_tour(graph, weights, resolve_space(building, start).global_id, ids)
    return msg.check({"v": 1, **tour_to_json(tour)}, msg.TourReply)


WALL_MISSING = {"wall": "2O2Fr$t4X7Zf8NOew3FLOH", "wall_name": "Cloison x=20", "length_m": 3.4, "center": [27.0, 11.0]}


def deviations_reply(building: msg.BuildingReply, bcf: bytes | None = b"PK\x05\x06" + bytes(18)) -> msg.DeviationsReply:
    """A comparison of the sample building as the robot answers ``birs/<id>/deviations``: a box in
    CORRIDOR CENTRAL, a wall missing in CORRIDOR EST, CORRIDOR OUEST as planned."""
    rooms = {r["display_name"]: r for r in building["rooms"]}
    storeys = {s["global_id"]: s["name"] for s in building["storeys"]}

    def room(name: str, coverage: float | None, unexpected: list[Any], missing: list[Any]) -> dict[str, Any]:
        r = rooms[name]
        return {"room": name, "global_id": r["global_id"], "storey": storeys[r["storey"]], "coverage": coverage,
                "unexpected": unexpected, "missing": missing}  # fmt: skip

    document: dict[str, Any] = {
        "v": 1,
        "mission": "jackal-20261213T101500Z",
        "tolerance_m": 0.1,
        "rooms": [
            room("CORRIDOR OUEST", 0.81, [], []),
            room("CORRIDOR CENTRAL", 0.62, [{"center": [12.0, 12.55], "area_m2": 0.3, "size_m": [0.8, 0.4]}], []),
            room("CORRIDOR EST", None, [], [WALL_MISSING]),
        ],
    }
    if bcf is not None:
        document["bcf"] = base64.b64encode(bcf).decode("ascii")
    return msg.check(document, msg.DeviationsReply)
