"""Key expressions: every key under birs/<id>/, reversible storey chunks, ids checked."""

from __future__ import annotations

import pytest
import zenoh
from hypothesis import given
from hypothesis import strategies as st

from birs_core.protocol import keys
from birs_core.protocol.errors import InvalidKeyError

IFC_GUID = st.text(
    alphabet="0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz_$", min_size=22, max_size=22
)


@given(IFC_GUID)
def test_storey_key_round_trips_and_is_a_valid_key_chunk(global_id: str) -> None:
    chunk = keys.storey_key(global_id)
    assert keys.storey_id(chunk) == global_id
    zenoh.KeyExpr(keys.map_("jackal", global_id))  # raises on a reserved character


@pytest.mark.parametrize("name", keys.COMMANDS)
def test_every_command_key_falls_under_cmd_any(name: str) -> None:
    assert zenoh.KeyExpr(keys.cmd_any("r1")).intersects(zenoh.KeyExpr(keys.cmd("r1", name)))
    assert not zenoh.KeyExpr(keys.cmd_any("r2")).intersects(zenoh.KeyExpr(keys.cmd("r1", name)))


def test_alive_any_matches_every_robot_and_nothing_else() -> None:
    pattern = zenoh.KeyExpr(keys.ALIVE_ANY)
    assert pattern.intersects(zenoh.KeyExpr(keys.alive("jackal")))
    assert not pattern.intersects(zenoh.KeyExpr(keys.pose("jackal")))


@pytest.mark.parametrize("robot_id", ["", "a/b", "a*", "é", "a b", "$x"])
def test_robot_ids_that_are_not_one_plain_chunk_are_refused(robot_id: str) -> None:
    with pytest.raises(InvalidKeyError):
        keys.pose(robot_id)


def test_unknown_command_is_refused() -> None:
    with pytest.raises(InvalidKeyError, match="unknown command"):
        keys.cmd("jackal", "dance")


def test_robot_id_of_refuses_foreign_keys() -> None:
    with pytest.raises(InvalidKeyError):
        keys.robot_id_of("ros/jackal/pose")
