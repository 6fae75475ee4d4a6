"""Commands checked at the door (robot/commands.py): room names looked up once, the queue wakes for motion."""

from __future__ import annotations

import pytest

from birs_core.bim import rooms
from birs_core.robot import commands as cmd
from birs_core.robot.errors import CommandError
from tests.conftest import sample_building


def test_a_room_name_is_looked_up_once_also_when_it_names_no_room(monkeypatch: pytest.MonkeyPatch) -> None:
    calls: list[str] = []
    real = rooms.resolve_space

    def counted(building: object, name: str) -> object:
        calls.append(name)
        return real(building, name)  # type: ignore[arg-type]

    monkeypatch.setattr(cmd, "resolve_space", counted)
    names = cmd.RoomNames(sample_building())
    assert names.resolve("BUREAU 104", "to").display_name == names.resolve("BUREAU 104", "to").display_name
    for _ in range(3):
        with pytest.raises(CommandError) as refused:
            names.resolve("CUISINE", "room")
        assert refused.value.field == "room"
    assert calls == ["BUREAU 104", "CUISINE"]


def test_a_room_name_too_long_is_refused_unread() -> None:
    with pytest.raises(CommandError, match="at most 256") as refused:
        cmd.RoomNames(sample_building()).resolve("x" * (cmd.MAX_NAME + 1), "from")
    assert refused.value.field == "from"


def test_only_motion_commands_wake_the_loop_and_the_queue_keeps_their_order() -> None:
    woken: list[int] = []
    inbox = cmd.Inbox(lambda: woken.append(1))
    inbox.put(cmd.LiftDone("a"))
    inbox.put(cmd.InitialPose((0.0, 0.0, 0.0), (0.1, 0.1, 0.1), "b"))
    assert woken == []
    inbox.put(cmd.Stop("c"))
    assert woken == [1]
    assert [c.command_id for c in inbox.take()] == ["a", "b", "c"]
    assert inbox.take() == []
