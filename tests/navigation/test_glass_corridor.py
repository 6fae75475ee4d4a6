"""Issue 22, item 8: localisation along a 34 m corridor glazed along one side.

Through the glass the lidar sees the partitions of the meeting rooms behind it, or the street,
but nothing that bounds the robot across the corridor: only the opaque wall on the other side
does. Thrun's likelihood field scores an endpoint inside a wall as a perfect hit, so a pose
moved into that wall by up to its thickness fitted the scan as well as the true one and the
estimate sat 0.05-0.1 m off (RMSE 0.048-0.074 m on these missions against 0.007-0.024 m with
``AmclConfig.laser_surface_distance``, which scores such an endpoint by its depth).
"""

from __future__ import annotations

import numpy as np
import pytest

from birs_core.navigation.simulation import SimulationConfig, run_mission
from tests.mapping.synthetic_ifc import GLASS_CORRIDOR_LENGTH
from tests.navigation.glass_corridor import Mission, glass_corridor_mission


@pytest.fixture(scope="module", params=[True, False], ids=["meeting rooms behind", "street behind"])
def mission(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory) -> Mission:
    path = tmp_path_factory.mktemp("glass_corridor") / "corridor.ifc"
    return glass_corridor_mission(path, rooms_behind=request.param)


def test_the_route_runs_the_whole_glazed_corridor(mission: Mission) -> None:
    _, waypoints, _ = mission
    xs = [x for x, _ in waypoints]
    assert min(xs) < 0.0 and max(xs) > GLASS_CORRIDOR_LENGTH


def test_the_robot_localises_within_5_cm_along_the_glass(mission: Mission) -> None:
    grid, waypoints, rooms = mission
    report = run_mission(grid, waypoints, np.random.default_rng(0), rooms=rooms, config=SimulationConfig())
    assert report.reached and report.collisions == 0
    assert report.localisation.rmse_m <= 0.05
