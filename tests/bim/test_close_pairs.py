"""The doors' duplicate search finds the pairs a k-d tree finds, without importing scipy.spatial."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from scipy.spatial import KDTree

from birs_core.bim.doors import close_pairs
from tests.conftest import shared_model


def _as_set(pairs: np.ndarray) -> set[tuple[int, int]]:
    return {(int(a), int(b)) for a, b in pairs}


@pytest.mark.parametrize("seed", range(6))
def test_close_pairs_are_the_k_d_trees_pairs(seed: int) -> None:
    rng = np.random.default_rng(seed)
    spread = rng.uniform(0.0, 40.0, size=(300, 3))
    twins = spread[:40] + rng.normal(0.0, 0.1, size=(40, 3))  # a door at the place of another
    corridor = np.column_stack([np.full(60, 7.5), np.arange(60) * 0.25, np.zeros(60)])  # one x
    points = np.concatenate([spread, twins, corridor, spread[:5]])  # and exact duplicates
    found = close_pairs(points, 0.3)
    assert len(found) == len(_as_set(found))  # each pair once
    assert (found[:, 0] < found[:, 1]).all()
    assert _as_set(found) == _as_set(KDTree(points).query_pairs(0.3, output_type="ndarray"))


def test_none_or_one_point_has_no_pair() -> None:
    assert close_pairs(np.zeros((0, 3)), 0.3).shape == (0, 2)
    assert close_pairs(np.zeros((1, 3)), 0.3).shape == (0, 2)


def test_reading_a_model_with_doors_does_not_import_scipy_spatial() -> None:
    model = shared_model("smallhouse_revit2016.ifc")  # here, not in the child: a missing one skips
    code = (
        "import sys\n"
        "from birs_core.bim.ifc_io import read_building\n"
        "building = read_building(sys.argv[1])\n"
        "assert len(building.doors) >= 2, len(building.doors)\n"
        "print('scipy.spatial' in sys.modules)\n"
    )
    result = subprocess.run(
        [sys.executable, "-c", code, str(model)], capture_output=True, text=True, check=True
    )
    assert result.stdout.strip() == "False"
