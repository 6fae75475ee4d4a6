"""Done when: every route ``birs plan`` returns on a shared model is one ``birs simulate`` drives.

For each shared model a few room pairs on one storey are drawn at random (seeded); each pair
``birs plan`` joins is then driven by ``birs simulate --speed max``, which must arrive. Pairs the
planner refuses (no drivable route) are fine: that is the point of the drivability check. Routes
that change storey are left to the multi-storey missions (the simulation drives one storey).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from birs_core.bim.load import load_building
from birs_core.cli import main
from tests.conftest import SHARED_MODELS, shared_model

pytestmark = [pytest.mark.slow, pytest.mark.timeout(900)]

PAIRS_PER_MODEL = 3
ATTEMPTS = 12  # pairs tried per model to find PAIRS_PER_MODEL the planner joins on one storey


@pytest.mark.parametrize("name", SHARED_MODELS)
def test_every_route_birs_plan_returns_is_driven_by_birs_simulate(
    name: str, capsys: pytest.CaptureFixture[str]
) -> None:
    path = shared_model(name)
    building = load_building(path)
    storey_of = {s.global_id: s.storey for s in building.spaces}
    rooms = sorted(building.spaces, key=lambda s: s.global_id)
    rng = np.random.default_rng(12)
    driven: list[str] = []
    for _ in range(ATTEMPTS):
        if len(driven) == PAIRS_PER_MODEL:
            break
        start = rooms[int(rng.integers(len(rooms)))]
        mates = [s for s in rooms if s.storey == start.storey and s.global_id != start.global_id]
        if not mates:
            continue
        goal = mates[int(rng.integers(len(mates)))]
        route = ["--from", start.global_id, "--to", goal.global_id]
        if main(["plan", str(path), *route, "--json"]) != 0:
            capsys.readouterr()
            continue  # refused: no route the robot can drive
        plan = json.loads(capsys.readouterr().out)
        if len({storey_of[r] for r in plan["room_ids"]}) != 1:
            continue
        code = main(["simulate", str(path), *route, "--speed", "max", "--json"])
        report = json.loads(capsys.readouterr().out)
        assert code == 0 and report["reached"], (
            f"{name}: birs plan returned {' → '.join(plan['rooms'])}, birs simulate did not drive it: "
            f"{report['state']} ({report['message']})"
        )
        driven.append(" → ".join(plan["rooms"]))
    per_storey = [sum(1 for s in rooms if s.storey == storey) for storey in {s.storey for s in rooms}]
    if max(per_storey) >= 2:  # AC22-Space-CurtainWall-01 has a single room
        assert driven, f"{name}: no pair of rooms on one storey that birs plan joins"
