"""Fuzzing ``decode``: any JSON value, any bytes and mutated good messages, decoded as every message
type, give a valid message or a :class:`MessageError` naming a field of the payload, in one short
line; never another exception."""

from __future__ import annotations

import copy
import json
from typing import Any

import pytest
from hypothesis import given
from hypothesis import strategies as st

from birs_core.protocol import messages as msg
from birs_core.protocol.errors import MessageError
from tests.fuzzing import budget
from tests.protocol.test_messages import EXAMPLES

SHORT = 400  # the longest error message [characters]
NAMES = sorted(msg.MESSAGES)

scalars = (
    st.none()
    | st.booleans()
    | st.integers()
    | st.integers(min_value=-(10**30), max_value=10**30)
    | st.floats()  # NaN and infinities included: json.dumps spells them NaN, Infinity
    | st.text(max_size=40)
    | st.sampled_from(["v", "id", "to", "from", "x", "std", "2026-12-01", "BUREAU 101", "x" * 2000])
)
json_values = st.recursive(
    scalars,
    lambda children: (
        st.lists(children, max_size=5)
        | st.dictionaries(
            st.text(max_size=12) | st.sampled_from(["v", "id", "to", "weights"]), children, max_size=5
        )
    ),
    max_leaves=25,
)


def _resolves(document: object, field: str) -> bool:
    """Whether ``field`` is a path into ``document``; its last step may be a missing required key."""
    if field == "":
        return True
    node = document
    steps = field.split(".")
    for i, step in enumerate(steps):
        last = i == len(steps) - 1
        if isinstance(node, dict):
            if step not in node:
                return last
            node = node[step]
        elif isinstance(node, list) and step.isdigit() and int(step) < len(node):
            node = node[int(step)]
        else:
            return False
    return True


def _decodes_or_names_a_field(payload: bytes, name: str) -> None:
    kind = msg.MESSAGES[name]
    try:
        message = msg.decode(payload, kind)
    except MessageError as exc:
        text = str(exc)
        assert "\n" not in text and len(text) <= SHORT, text[:1000]
        assert text.startswith(name.removeprefix("cmd_").replace("_", " ")), text
        assert isinstance(exc.field, str)
        try:
            document = json.loads(payload)
        except (ValueError, RecursionError):
            assert exc.field == ""
        else:
            assert _resolves(document, exc.field), (exc.field, payload[:200])
        return
    assert isinstance(message, dict)
    assert msg.check(copy.deepcopy(message), kind) == message
    assert msg.decode(msg.encode(message), kind) == message  # a valid message re-encodes


@pytest.mark.parametrize("name", NAMES)
@budget(40)
@given(value=json_values)
def test_any_json_value_decodes_or_names_a_field(name: str, value: Any) -> None:
    _decodes_or_names_a_field(json.dumps(value).encode(), name)


@pytest.mark.parametrize("name", NAMES)
@budget(40)
@given(payload=st.binary(max_size=200) | st.binary(max_size=40).map(lambda b: b'{"v": 1, ' + b))
def test_any_bytes_decode_or_name_a_field(name: str, payload: bytes) -> None:
    _decodes_or_names_a_field(payload, name)


def _leaves(value: Any, path: tuple[str | int, ...] = ()) -> list[tuple[str | int, ...]]:
    """Every path into ``value`` (objects and arrays included)."""
    found = [path]
    if isinstance(value, dict):
        for key, item in value.items():
            found += _leaves(item, (*path, key))
    elif isinstance(value, list):
        for i, item in enumerate(value):
            found += _leaves(item, (*path, i))
    return found


@st.composite
def mutated(draw: st.DrawFn, name: str) -> Any:
    """A good example of message ``name`` with one to three parts replaced, removed or added."""
    document = copy.deepcopy(EXAMPLES[name])
    for _ in range(draw(st.integers(1, 3))):
        path = draw(st.sampled_from(_leaves(document)))
        if not path:
            continue
        parent = document
        for step in path[:-1]:
            parent = parent[step]
        action = draw(st.sampled_from(["replace", "remove", "add"]))
        if action == "replace":
            parent[path[-1]] = draw(json_values)
        elif action == "remove":
            del parent[path[-1]]
        elif isinstance(parent, dict):
            parent[draw(st.text(max_size=8))] = draw(json_values)
        else:
            parent.append(draw(json_values))
    return document


@pytest.mark.parametrize("name", NAMES)
@budget(60)
@given(data=st.data())
def test_mutated_good_messages_decode_or_name_a_field(name: str, data: st.DataObject) -> None:
    document = data.draw(mutated(name))
    _decodes_or_names_a_field(json.dumps(document).encode(), name)


@pytest.mark.parametrize("name", ["cmd_goal", "map_reply"])
@budget(150)
@given(value=json_values)
def test_the_quick_cap_check_never_passes_what_the_full_walk_refuses(name: str, value: Any) -> None:
    quick = msg._within_caps(value, msg.LIMITS[name])
    try:
        msg._check_values(value, name)
    except MessageError:
        assert not quick
