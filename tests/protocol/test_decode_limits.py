"""Hostile payloads: non-finite numbers, huge payloads, strings, names, integers and nesting are
refused by ``decode`` with an error naming the field and quoting an excerpt at most."""

from __future__ import annotations

import json
import math
from typing import Any

import pytest

from birs_core.protocol import messages as msg
from birs_core.protocol.errors import MessageError

SHORT = 400  # the longest error message a hostile payload may produce [characters]


def _refused(payload: bytes | str, kind: type[Any]) -> MessageError:
    with pytest.raises(MessageError) as caught:
        msg.decode(payload, kind)
    assert len(str(caught.value)) <= SHORT
    assert "\n" not in str(caught.value)
    return caught.value


@pytest.mark.parametrize("token", ["NaN", "Infinity", "-Infinity", "1e400", "-1e400"])
def test_a_non_finite_number_is_refused_naming_its_field(token: str) -> None:
    error = _refused(f'{{"v": 1, "x": {token}, "y": 2, "yaw": 0}}', msg.InitialPoseCommand)
    assert error.field == "x"
    assert "is not a finite number" in str(error)


def test_a_non_finite_number_deep_in_a_message_names_the_path() -> None:
    payload = b'{"v": 1, "to": "A", "weights": {"area": {"weights": [1, NaN, 3]}}}'
    assert _refused(payload, msg.GoalCommand).field == "weights.area.weights.1"


def test_check_refuses_a_nan_built_in_python_too() -> None:
    with pytest.raises(MessageError) as caught:
        msg.check({"v": 1, "x": math.nan, "y": 0.0, "yaw": 0.0}, msg.InitialPoseCommand)
    assert caught.value.field == "x"


@pytest.mark.parametrize(
    ("document", "field", "words"),
    [
        ({"x": 1e308}, "x", "greater than the maximum of 10000000"),
        ({"y": -2e7}, "y", "less than the minimum of -10000000"),
        ({"yaw": 7.0}, "yaw", "greater than the maximum of 6.28"),
        ({"std": [1e300, 0.1, 0.1]}, "std.0", "greater than the maximum of 100"),
        ({"std": [0.1, 0.0, 0.1]}, "std.1", "less than or equal to the minimum of 0"),
        ({"std": [0.1, 0.1, -0.05]}, "std.2", "less than or equal to the minimum of 0"),
        ({"std": [0.1, 0.1, 7.0]}, "std.2", "greater than the maximum of 6.28"),
    ],
)
def test_an_initial_pose_out_of_range_is_refused(document: dict[str, Any], field: str, words: str) -> None:
    payload = json.dumps({"v": 1, "x": 1.0, "y": 2.0, "yaw": 0.5, **document})
    error = _refused(payload, msg.InitialPoseCommand)
    assert error.field == field
    assert words in str(error)


def test_an_initial_pose_within_range_is_accepted() -> None:
    pose = {"v": 1, "x": -9.9e6, "y": 9.9e6, "yaw": -6.28, "std": [100, 1e-3, 6.28]}
    assert msg.decode(json.dumps(pose), msg.InitialPoseCommand) == pose


def test_a_plan_query_asks_for_at_most_ten_paths() -> None:
    payload = b'{"v": 1, "from": "A", "to": "B", "alternatives": 11}'
    assert _refused(payload, msg.PlanQuery).field == "alternatives"


def test_a_10_mb_command_is_refused_by_size_without_echoing_it() -> None:
    payload = json.dumps({"v": 1, "to": "x" * 10_000_000})
    error = _refused(payload.encode(), msg.GoalCommand)
    assert error.field == ""
    assert str(error) == f"goal command: a payload of {len(payload)} bytes, at most 65536"


@pytest.mark.parametrize(
    ("document", "field", "words"),
    [
        ({"to": "x" * 2000}, "to", "a string of 2000 characters ('xxxxx"),
        ({"to": "x" * 300}, "to", "has 300 characters, at most 256"),
        ({"id": "i" * 129}, "id", "has 129 characters, at most 128"),
        ({"id": 2**60}, "id", "is out of range"),
        ({"y" * 100: 1}, "", "a field name of 100 characters"),
    ],
)
def test_a_long_string_name_or_integer_is_refused_with_an_excerpt(
    document: dict[str, Any], field: str, words: str
) -> None:
    error = _refused(json.dumps({"v": 1, "to": "A", **document}), msg.GoalCommand)
    assert error.field == field
    assert words in str(error)


def test_an_unknown_field_is_named_by_an_excerpt() -> None:
    name = "z" * 60
    error = _refused(json.dumps({"v": 1, "to": "A", name: 1}), msg.GoalCommand)
    assert error.field == name
    assert "Additional properties are not allowed ('zzz" in str(error)


def test_an_integer_of_5000_digits_is_one_error() -> None:
    error = _refused('{"v": 1, "id": ' + "9" * 5000 + "}", msg.StopCommand)
    assert error.field == ""


@pytest.mark.parametrize("depth", [20, 1_000, 100_000])
def test_deep_nesting_is_refused(depth: int) -> None:
    payload = '{"v": 1, "error": "e", "field": ' + "[" * depth + "]" * depth + "}"
    error = _refused(payload, msg.ErrorReply)
    assert "nested deeper than 16 levels" in str(error)


def test_a_map_png_may_exceed_the_string_cap_but_other_strings_may_not() -> None:
    reply = {
        "v": 1,
        "storey": "s",
        "storey_name": "RDC",
        "resolution": 0.05,
        "origin": [0.0, 0.0],
        "width": 1,
        "height": 1,
        "png": "A" * 2_000_000,
    }
    assert msg.decode(json.dumps(reply), msg.MapReply) == reply
    error = _refused(json.dumps({**reply, "storey_name": "A" * 2_000_000}), msg.MapReply)
    assert error.field == "storey_name"


def test_schema_errors_quote_an_excerpt_of_a_huge_instance() -> None:
    error = _refused(json.dumps({"v": 1, "to": ["x" * 900] * 60}), msg.GoalCommand)
    assert error.field == "to"
    assert "is not of type 'string'" in str(error)


def test_command_id_gives_a_valid_id_and_none_for_anything_else() -> None:
    assert msg.command_id(b'{"v": 1, "id": 7, "to": 3}') == 7
    assert msg.command_id('{"id": "g1"}') == "g1"
    assert msg.command_id(json.dumps({"id": "x" * 129})) is None
    assert msg.command_id(json.dumps({"id": 2**60})) is None
    assert msg.command_id(b'{"id": true}') is None
    assert msg.command_id(b'{"id": 1.5}') is None
    assert msg.command_id(b"[1]") is None
    assert msg.command_id(b"{not json") is None
    assert msg.command_id(b"[" * 100_000) is None
    assert msg.command_id(json.dumps({"id": "g", "pad": "x" * 100_000})) is None


@pytest.mark.parametrize("name", sorted({*msg.INBOUND, "tour_query", "missions_query", "deviations_query"}))
@pytest.mark.parametrize(
    "payload",
    ["[" * 20_000 + "]" * 20_000, '{"a":' * 10_000 + "1" + "}" * 10_000],  # objects: 10 000 within 64 KiB
    ids=["arrays", "objects"],
)
def test_every_command_and_query_nested_thousands_deep_is_one_documented_error(name: str, payload: str) -> None:
    error = _refused(payload, msg.MESSAGES[name])
    words = name.removeprefix("cmd_").replace("_", " ")
    assert str(error) in {f"{words} command: nested deeper than 16 levels", f"{words}: nested deeper than 16 levels"}
    assert error.field == ""


@pytest.mark.parametrize("text", [str, str.encode])
def test_nesting_is_counted_outside_strings_up_to_the_level_the_schema_check_names(text: Any) -> None:
    deepest = "[" * 17 + "]" * 17  # values at level 16 at most: the schema check's to judge
    assert not msg.nested_too_deep(text(deepest))
    assert msg.nested_too_deep(text("[" * 18 + "]" * 18))
    quoted = '{"v": 1, "to": "' + '\\"[{' * 40 + '", "from": "]]"}'
    assert not msg.nested_too_deep(text(quoted))
    assert msg.nested_too_deep(text('{"a": "\\\\", "b": ' + "[" * 30 + "]" * 30 + "}"))


def test_command_id_of_a_payload_nested_too_deep_is_none_without_reading_it() -> None:
    assert msg.command_id(b'{"id": "deep", "x": ' + b"[" * 20 + b"]" * 20 + b"}") is None
