"""What differs from the model on the dashboard (issue 23 item 4): the map's toggle draws the last
comparison's unexpected objects and missing walls, the attribute panel says each scanned room's
coverage, and Export BCF is a download of the reply's BCF file."""

from __future__ import annotations

import base64
import html
import re
from typing import Any

import ipyleaflet as leaflet
import numpy as np
import pytest

from birs_gui.state import DashboardState
from tests.gui import replies
from tests.gui.test_views import gid, open_app


@pytest.fixture(scope="module")
def building(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    return dict(replies.building_reply(tmp_path_factory.mktemp("site") / "site.json"))


def test_the_toggle_draws_the_deviations_of_the_last_comparison_on_the_map(building: dict[str, Any]) -> None:
    application, state, _ = open_app(building)
    view = application.map
    assert view.differs.description == "What differs from the model" and view.differs.disabled
    assert "No mission compared with the model yet" in view.differs_note.value
    state.apply_deviations(replies.deviations_reply(building))
    assert not view.differs.disabled and view.deviations.layers == ()  # off until asked for
    view.differs.value = True
    (box,) = [layer for layer in view.deviations.layers if isinstance(layer, leaflet.Rectangle)]
    assert box.name == "Unexpected object 0.3 m² in CORRIDOR CENTRAL" and box.color == view.style.unexpected
    assert np.allclose(box.bounds, ((12.35, 11.6), (12.75, 12.4)))
    (wall,) = [layer for layer in view.deviations.layers if isinstance(layer, leaflet.Marker)]
    assert wall.title == "Wall Cloison x=20 missing over 3.4 m in CORRIDOR EST"
    assert view.style.missing in wall.icon.html and tuple(wall.location) == (11.0, 27.0)
    assert ("unexpected object", view.style.unexpected) in view.legend_items()
    view.differs.value = False
    assert view.deviations.layers == ()


def test_a_new_comparison_replaces_the_drawing(building: dict[str, Any]) -> None:
    application, state, _ = open_app(building)
    state.show_deviations = True
    state.apply_deviations(replies.deviations_reply(building))
    assert len(application.map.deviations.layers) == 2
    clean = replies.deviations_reply(building)
    for room in clean["rooms"]:
        room["unexpected"], room["missing"] = [], []
    state.apply_deviations(clean)
    assert application.map.deviations.layers == ()
    assert "nothing differs from the model in the 3 rooms scanned" in application.map.differs_note.value


def test_export_bcf_is_a_download_of_the_replys_bcf_file(building: dict[str, Any]) -> None:
    application, state, _ = open_app(building)
    bcf = b"PK\x05\x06" + bytes(18)
    state.apply_deviations(replies.deviations_reply(building, bcf))
    note = application.map.differs_note.value
    link = re.search(
        r'<a class="birs-export-bcf" download="([^"]+)" href="data:[^;]+;base64,([^"]+)">Export BCF</a>', note
    )
    assert link is not None, note
    assert link.group(1) == "deviations-jackal-20261213T101500Z.bcf"
    assert base64.b64decode(html.unescape(link.group(2))) == bcf
    assert (
        "Mission jackal-20261213T101500Z: 1 unexpected object and 1 missing wall in the 3 rooms scanned"
        in note
    )
    state.apply_deviations(replies.deviations_reply(building, None))
    assert "Export BCF" not in application.map.differs_note.value


def test_the_attribute_panel_says_how_much_of_a_scanned_rooms_walls_were_seen(
    building: dict[str, Any],
) -> None:
    application, state, _ = open_app(building)
    state.selected_room = gid(state, "CORRIDOR CENTRAL")
    assert "Walls seen on the last scan" not in application.attributes.table.value
    state.apply_deviations(replies.deviations_reply(building))
    table = application.attributes.table.value
    assert (
        '<th>Walls seen on the last scan</th><td><span class="birs-coverage">62 % (1 unexpected object)'
        in table
    )
    state.selected_room = gid(state, "CORRIDOR EST")
    assert "no opaque wall to see (1 missing wall)" in application.attributes.table.value
    state.selected_room = gid(state, "SALLE 103")
    assert "Walls seen on the last scan" not in application.attributes.table.value


def test_the_state_finds_a_room_of_the_comparison_by_its_global_id(building: dict[str, Any]) -> None:
    state = DashboardState()
    state.apply_building(building)
    assert state.deviations_room(gid(state, "CORRIDOR OUEST")) is None
    state.apply_deviations(replies.deviations_reply(building))
    found = state.deviations_room(gid(state, "CORRIDOR OUEST"))
    assert found is not None and found["coverage"] == 0.81
