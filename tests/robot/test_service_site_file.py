"""The site file beside a model is written when its site status changes, never just because the robot stopped.

``birs demo MODEL`` left a ``<model>.site.json`` in the user's model folder at every Ctrl-C, though
nothing had changed (issue 25, item 7). The service runs in process on a copy of the sample
building, so that the site file goes where it goes for a user's model: beside it.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from birs_core.robot.config import RobotConfig
from birs_core.robot.service import MissionService
from tests.conftest import sample_path

pytestmark = pytest.mark.timeout(300)


@pytest.fixture
def model(tmp_path: Path) -> Path:
    """The sample building in a folder of its own, as a user's model sits in theirs."""
    path = tmp_path / "building.ifc"
    shutil.copyfile(sample_path(), path)
    return path


def run_and_stop(model: Path, room: str | None = None) -> None:
    """Start the robot's service on ``model``, mark ``room`` as a hazard if given, stop it."""
    service = MissionService(RobotConfig(model=model))
    service.start()
    try:
        if room is not None:
            service.set_site({"v": 1, "room": room, "hazard": True, "hazard_description": "wet floor"})
    finally:
        service.close()


def test_a_robot_started_and_stopped_with_no_change_leaves_no_site_file(model: Path) -> None:
    run_and_stop(model)
    assert sorted(p.name for p in model.parent.iterdir()) == ["building.ifc"]


def test_a_site_file_nothing_changed_is_left_as_the_user_wrote_it(model: Path) -> None:
    site = model.with_name("building.site.json")
    site.write_text('{"v": 1, "spaces": {}}', encoding="utf-8")  # not as BIRS would format it
    run_and_stop(model)
    assert site.read_text(encoding="utf-8") == '{"v": 1, "spaces": {}}'


def test_a_change_is_written_to_the_site_file_beside_the_model(model: Path) -> None:
    run_and_stop(model, room="SALLE 103")
    site = model.with_name("building.site.json")
    assert '"hazard_description": "wet floor"' in site.read_text(encoding="utf-8")
