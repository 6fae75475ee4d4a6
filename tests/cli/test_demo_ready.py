"""``birs demo`` prints its URL once the pre-heated page holds the robot's map (issue 25 item 8)."""

from __future__ import annotations

from pathlib import Path

import pytest

from birs_core.cli.demo import page_drawn
from birs_gui.app import tell_when_ready
from birs_gui.state import DashboardState
from tests.gui import replies


def test_the_url_waits_for_the_page_then_for_no_longer_than_its_limit(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    drawn, now, up = tmp_path / "ready", [0.0], [False]
    ready = page_drawn(lambda: up[0], drawn, wait=30.0, clock=lambda: now[0])
    assert not ready()  # the robot or the web server not up yet
    up[0] = True
    assert not ready() and "drawing the page with the robot's map" in capsys.readouterr().err
    now[0] = 29.0
    assert not ready()
    drawn.touch()
    assert ready()  # drawn: the URL now
    drawn.unlink()
    late = page_drawn(lambda: True, drawn, wait=30.0, clock=lambda: now[0])
    assert not late()
    now[0] = 60.0
    assert late() and "no map after 30 s" in capsys.readouterr().err  # a robot serving no map still gets its URL


def test_the_page_says_it_is_drawn_once_it_holds_the_building_and_a_map(tmp_path: Path) -> None:
    state, drawn = DashboardState(), tmp_path / "ready"
    tell_when_ready(state, drawn)
    assert not drawn.exists()
    state.building = dict(replies.building_reply(tmp_path / "site.json"))
    assert not drawn.exists()  # the rooms without the map are not the page yet
    state.maps = {"storey": {"v": 1}}
    assert drawn.exists()
    tell_when_ready(state, None)  # nobody waiting: nothing written
