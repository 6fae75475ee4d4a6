"""Fixtures shared by every test: the real IFC models beside the checkout, read once each.

The shared models live in ``../shared/ifc`` next to the repository (CI lays the same folder);
``BIRS_SHARED_IFC`` points elsewhere. Reading a model takes up to a few seconds, so every
model is read at most once per test session through :func:`shared_building`.
"""

from __future__ import annotations

import functools
import os
from pathlib import Path

import pytest

from birs_core.bim.ifc_io import read_building
from birs_core.bim.model import Building

REPO = Path(__file__).resolve().parents[1]
SHARED_IFC = Path(os.environ.get("BIRS_SHARED_IFC", REPO.parent / "shared" / "ifc"))
SHARED_MODELS = (
    "smallhouse_revit2016.ifc",
    "AC20-FZK-Haus.ifc",
    "Duplex_A_20110907.ifc",
    "Ifc4_SampleHouse.ifc",
    "AC22-Space-CurtainWall-01.ifc",
    "AC20-Institute-Var-2.ifc",
    "Office_A_20110811.ifc",
    "xbim_House_broken_door_geometry.ifc",
)


def shared_model(name: str) -> Path:
    """Path of one shared model; fails loudly when the shared folder is missing."""
    path = SHARED_IFC / name
    if not path.exists():
        pytest.fail(f"shared IFC model {path} is missing (set BIRS_SHARED_IFC)")
    return path


@functools.cache
def shared_building(name: str) -> Building:
    """The building model of one shared IFC file, read once per session."""
    return read_building(shared_model(name))


@functools.cache
def sample_path() -> Path:
    """The generated sample building (docs/sample-building.md), written once per session."""
    from birs_core.bim.sample import default_sample_path

    return default_sample_path()


@functools.cache
def sample_building() -> Building:
    """The sample building's model, read once per session."""
    return read_building(sample_path())


@pytest.fixture(scope="session", autouse=True)
def _cache_dir(tmp_path_factory: pytest.TempPathFactory) -> None:
    """Keep generated files (the cached sample) out of the user's home during tests."""
    os.environ.setdefault("BIRS_CACHE_DIR", str(tmp_path_factory.mktemp("birs-cache")))
