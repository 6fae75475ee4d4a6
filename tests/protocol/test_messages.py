"""The message schemas: JSON Schema files, TypedDicts and example messages agree, and bad payloads are named."""

from __future__ import annotations

import copy
import typing
from dataclasses import fields
from typing import Any

import jsonschema
import pytest

from birs_core.protocol import messages as msg
from birs_core.protocol.errors import MessageError
from birs_core.protocol.weights import WeightsConfig

PLAN: dict[str, Any] = {
    "rooms": ["CORRIDOR OUEST", "CORRIDOR CENTRAL"],
    "room_ids": ["a", "b"],
    "hyperedges": [{"kind": "passage", "global_id": None, "name": "", "center": [2.9, 11.5], "push": None}],
    "waypoints": [[1.5, 12.0], [2.9, 11.5], [15.5, 11.5]],
    "total_weight": 24.0,
    "breakdown": {"w_m": 8.0, "w_a": 16.0, "w_s": 0.0, "w_h": 0.0, "w_d": 0.0},
    "warning": {"active": False, "message": "", "rooms": []},
}
ROOM: dict[str, Any] = {
    "global_id": "a",
    "name": "C01",
    "long_name": "CORRIDOR OUEST",
    "display_name": "CORRIDOR OUEST",
    "storey": "s",
    "center": [1.5, 12.0],
    "area_m2": 65.8,
    "walls": [
        {"global_id": "w", "name": "W", "ifc_class": "IfcWall", "materials": ["Béton"], "is_glass": False}
    ],
    "has_glass": False,
    "last_scan_date": "2026-12-01",
    "hazard": False,
    "hazard_description": "",
    "footprint": [[0.15, 0.15], [2.9, 0.15], [2.9, 23.85], [0.15, 0.15]],
    "floor_z": 0.0,
    "weight": 12.0,
    "weight_terms": {"w_m": 4.0, "w_a": 8.0, "w_s": 0.0, "w_h": 0.0},
}
EXAMPLES: dict[str, dict[str, Any]] = {
    "plan_query": {"v": 1, "from": "CORRIDOR OUEST", "to": "CORRIDOR EST", "weights": {}, "alternatives": 2},
    "plan_reply": {"v": 1, **PLAN, "plan_id": "a1-1", "alternatives": [{**PLAN, "plan_id": "a1-2"}]},
    "building_reply": {
        "v": 1,
        "robot_id": "jackal",
        "name": "B",
        "schema": "IFC4",
        "storeys": [{"global_id": "0$x", "name": "RDC", "elevation": 0.0, "map_key": "0-x"}],
        "rooms": [ROOM],
        "doors": [
            {
                "global_id": "d",
                "name": "D-101",
                "storey": "s",
                "center": [6.5, 13.0],
                "width": 0.9,
                "depth": 0.15,
                "normal": [0.0, 1.0],
                "connects": ["a", "OUTSIDE"],
                "swings_into": "a",
                "operation_type": "SINGLE_SWING_LEFT",
                "direction_source": "operation_type+placement",
            }
        ],
        "passages": [
            {"spaces": ["a", "b"], "storey": "s", "center": [2.9, 11.5], "width": 2.8, "kind": "edge"},
            {
                "spaces": ["a", "c"],
                "storey": "s",
                "center": [4.0, 8.1],
                "width": 1.2,
                "kind": "opening",
                "global_id": "0pEnInG$Arch0000000001",
                "name": "Arch",
                "depth": 0.2,
                "axis": [0.0, 1.0],
            },
        ],
        "vertical_connections": [
            {
                "global_id": "r",
                "ifc_class": "IfcRamp",
                "name": "R",
                "storeys": ["s", "t"],
                "spaces": ["a", "c"],
                "center": [1.0, 1.0],
                "passable": True,
            }
        ],
        "warnings": [],
    },
    "map_reply": {
        "v": 1,
        "storey": "0$x",
        "storey_name": "RDC",
        "resolution": 0.05,
        "origin": [-1.15, -1.15],
        "width": 846,
        "height": 526,
        "png": "iVBORw==",
    },
    "weights_reply": {"v": 1, "weights": msg.weights_json(WeightsConfig())},
    "error_reply": {"v": 1, "error": "from: no room 'x'", "field": "from"},
    "cmd_goal": {
        "v": 1,
        "id": "g1",
        "to": "BUREAU 101",
        "from": "CORRIDOR OUEST",
        "weights": {"hazard": {"active": 900}},
        "plan_id": "a1-2",
        "requested_by": "dashboard",
    },
    "cmd_stop": {"v": 1, "id": 3},
    "cmd_lift_done": {"v": 1, "id": "lift-1"},
    "cmd_tour": {"v": 1, "id": "t1", "rooms": ["BUREAU 101", "SALLE 103"], "requested_by": "dashboard"},
    "missions_query": {"v": 1, "last": 5},
    "deviations_query": {"v": 1, "mission": "r1-20261225T053000Z", "bcf": True},
    "deviations_reply": {
        "v": 1,
        "mission": "r1-20261225T053000Z",
        "tolerance_m": 0.1,
        "rooms": [
            {
                "room": "CORRIDOR CENTRAL",
                "global_id": "b",
                "storey": "RDC",
                "coverage": 0.62,
                "unexpected": [{"center": [12.0, 12.5], "area_m2": 0.3, "size_m": [0.8, 0.4]}],
                "missing": [{"wall": "w1", "wall_name": "Cloison", "length_m": 3.4, "center": [20.0, 5.0]}],
            }
        ],
        "bcf": "UEsFBgAAAAAAAAAAAAAAAAAAAAAAAA==",
    },
    "tour_query": {"v": 1, "stale_days": 14},
    "tour_reply": {
        "v": 1,
        "start": "CORRIDOR OUEST",
        "order": ["CORRIDOR CENTRAL"],
        "order_ids": ["b"],
        "legs": [{**PLAN, "alternatives": []}],
        "total_weight": 24.0,
        "warning": {"active": False, "message": "", "rooms": []},
        "unreachable": [],
        "method": "exact",
        "here": False,
    },
    "missions_reply": {
        "v": 1,
        "missions": [
            {
                "v": 1,
                "robot_id": "jackal",
                "kind": "goal",
                "requested_by": "dashboard",
                "command_id": "g1",
                "plan_id": "p1",
                "started": "2026-12-13T09:30:00+00:00",
                "ended": "2026-12-13T09:30:30+00:00",
                "targets": [{"id": "b", "name": "CORRIDOR CENTRAL"}],
                "planned_rooms": [{"id": "a", "name": "CORRIDOR OUEST"}, {"id": "b", "name": "CORRIDOR CENTRAL"}],
                "planned_edges": [{"kind": "passage", "id": None, "name": ""}],
                "planned_weight": 24.0,
                "stays": [{"room": {"id": "a", "name": "CORRIDOR OUEST"}, "entered": 0.0, "left": 4.5}],
                "doors": [],
                "events": [],
                "outcome": "arrived",
                "message": "arrived at CORRIDOR CENTRAL",
                "truncated": False,
            }
        ],
        "skipped": [],
    },
    "cmd_weights": {
        "v": 1,
        "id": "w",
        "weights": {"area": {"thresholds_m2": [40, 90], "weights": [1, 2, 3]}},
    },
    "cmd_site": {
        "v": 1,
        "id": "s",
        "room": "BUREAU 101",
        "hazard": True,
        "hazard_description": "Ponçage",
        "last_scan_date": None,
    },
    "cmd_initialpose": {"v": 1, "id": "p", "x": 1.0, "y": 2.0, "yaw": 0.5, "std": [0.1, 0.1, 0.05]},
    "pose": {
        "v": 1,
        "t": 1.25,
        "estimate": {"x": 1.0, "y": 2.0, "yaw": 0.1, "cov": [[0.01, 0, 0], [0, 0.01, 0], [0, 0, 0.002]]},
        "truth": {"x": 1.02, "y": 1.98, "yaw": 0.11},
        "room": "CORRIDOR OUEST",
    },
    "status": {
        "v": 1,
        "t": 1.25,
        "state": "moving",
        "leg": 1,
        "legs": 4,
        "current_room": "CORRIDOR OUEST",
        "goal": "BUREAU 101",
        "goal_id": "g1",
        "warning": "",
        "message": "leg 1 of 4",
        "tour_room": 1,
        "tour_rooms": 3,
    },
    "path": {
        "v": 1,
        "t": 1.0,
        "goal_id": None,
        "plan": {**PLAN, "alternatives": []},
        "legs": [[[1, 2], [3, 4]]],
        "leg": 1,
        "plan_id": None,
        "tour_order": ["CORRIDOR CENTRAL", "BUREAU 101"],
        "tour_room": 1,
    },
    "scan": {"v": 1, "t": 1.0, "points": [[0.1, 0.2], [3.0, 4.0]]},
    "event": {
        "v": 1,
        "t": 2.0,
        "kind": "error",
        "message": "goal command: to: 'to' is a required property",
        "id": None,
        "command": "goal",
        "field": "to",
        "room": None,
    },
}


def _keys(kind: type[Any]) -> tuple[set[str], set[str]]:
    return set(kind.__required_keys__), set(kind.__optional_keys__)


def test_every_schema_is_valid_draft_2020_12() -> None:
    for name in [*msg.MESSAGES, "weights"]:
        jsonschema.Draft202012Validator.check_schema(msg.schema(name))


@pytest.mark.parametrize("name", sorted(msg.MESSAGES))
def test_schema_properties_match_the_typeddict(name: str) -> None:
    kind = msg.MESSAGES[name]
    required, optional = _keys(kind)
    document = msg.schema(name)
    assert set(document["properties"]) == required | optional
    assert set(document["required"]) == required
    assert document["properties"]["v"] == {"const": 1, "description": "protocol version"}
    assert document["additionalProperties"] is False


@pytest.mark.parametrize("name", sorted(msg.MESSAGES))
def test_example_message_passes_its_schema_and_has_the_typeddict_keys(name: str) -> None:
    kind = msg.MESSAGES[name]
    example = EXAMPLES[name]
    assert msg.decode(msg.encode(example), kind) == example
    required, optional = _keys(kind)
    assert required <= set(example) <= required | optional


def test_every_message_type_has_an_example() -> None:
    assert set(EXAMPLES) == set(msg.MESSAGES)


def test_weights_schema_lists_every_weights_config_field() -> None:
    tables = msg.schema("weights")["properties"]
    names = {f"{t}_{k}" for t, body in tables.items() for k in body["properties"]}
    assert names == {f.name for f in fields(WeightsConfig)}


def test_weights_json_round_trips_through_the_config() -> None:
    config = WeightsConfig(hazard_active=900.0, area_weights=(1.0, 2.0, 3.0))
    assert msg.weights_config(msg.weights_json(config)) == config


def test_missing_weights_keep_the_defaults() -> None:
    assert msg.weights_config({}) == WeightsConfig()


@pytest.mark.parametrize(
    ("name", "payload", "field"),
    [
        ("cmd_goal", b'{"v": 1}', "to"),
        ("cmd_goal", b'{"v": 1, "to": 7}', "to"),
        ("cmd_goal", b'{"v": 2, "to": "A"}', "v"),
        ("cmd_goal", b'{"v": 1, "to": "A", "speed": 3}', "speed"),
        (
            "cmd_goal",
            b'{"v": 1, "to": "A", "weights": {"area": {"weights": [1, "x"]}}}',
            "weights.area.weights.1",
        ),
        ("cmd_goal", b'{"v": 1, "to": "A", "weights": {"aera": {}}}', "weights.aera"),
        ("cmd_weights", b'{"v": 1, "weights": {"hazard": {"active": -1}}}', "weights.hazard.active"),
        ("cmd_site", b'{"v": 1, "room": "A", "last_scan_date": "01/12/2026"}', "last_scan_date"),
        ("cmd_initialpose", b'{"v": 1, "x": 1, "y": 2}', "yaw"),
        ("cmd_initialpose", b'{"v": 1, "x": 1, "y": 2, "yaw": 0, "std": [1, 2]}', "std"),
        ("plan_query", b'{"v": 1, "from": "A", "to": "B", "alternatives": 0}', "alternatives"),
        ("cmd_goal", b"[1, 2]", ""),
        ("cmd_goal", b"{not json", ""),
        ("cmd_goal", b"\xff\xfe", ""),
    ],
)
def test_a_bad_payload_names_the_offending_field(name: str, payload: bytes, field: str) -> None:
    with pytest.raises(MessageError) as caught:
        msg.decode(payload, msg.MESSAGES[name])
    assert caught.value.field == field
    assert str(caught.value).startswith(name.removeprefix("cmd_").replace("_", " "))


def test_a_site_command_must_set_something() -> None:
    with pytest.raises(MessageError):
        msg.decode(b'{"v": 1, "room": "A"}', msg.SiteCommand)


def test_weights_breaking_the_config_rules_name_the_field() -> None:
    with pytest.raises(MessageError) as caught:
        msg.weights_config({"scan": {"weights": [1.0, 2.0]}})
    assert caught.value.field == "weights.scan.weights"


def test_encode_refuses_nan() -> None:
    with pytest.raises(MessageError):
        msg.encode({"v": 1, "t": float("nan")})


def test_event_kinds_and_states_are_the_schema_enums() -> None:
    assert msg.schema("event")["properties"]["kind"]["enum"] == list(msg.EVENT_KINDS)
    assert msg.schema("status")["properties"]["state"]["enum"] == list(msg.STATES)
    assert set(typing.get_args(msg.EventKind)) == set(msg.EVENT_KINDS)


def test_mutating_a_decoded_message_leaves_the_schema_intact() -> None:
    decoded = msg.decode(msg.encode(EXAMPLES["cmd_goal"]), msg.GoalCommand)
    broken = copy.deepcopy(decoded)
    broken["to"] = ""
    with pytest.raises(MessageError) as caught:
        msg.check(broken, msg.GoalCommand)
    assert caught.value.field == "to"
    assert msg.check(decoded, msg.GoalCommand) == EXAMPLES["cmd_goal"]


def test_a_weight_too_large_to_add_up_is_refused_and_says_why() -> None:
    with pytest.raises(MessageError) as caught:
        msg.weights_config(
            msg.decode(b'{"v": 1, "weights": {"material": {"glass": 1e308}}}', msg.WeightsCommand)["weights"]
        )
    assert caught.value.field == "weights.material.glass"
    assert "cannot overflow" in str(caught.value)


def test_the_messages_module_reexports_the_one_weights_codec() -> None:
    from birs_core.protocol import weights

    assert msg.weights_config is weights.weights_config
    assert msg.weights_json is weights.weights_json
    assert msg.WeightsJson is weights.WeightsJson
