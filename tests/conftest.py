"""Fixtures shared by every test: the real IFC models beside the checkout, read once each.

The shared models live in ``../shared/ifc`` next to the repository (CI lays the same folder);
``BIRS_SHARED_IFC`` points elsewhere. ``tests/data/shared_models.json`` lists them with their
sources, licences and sha256; ``bash scripts/fetch-models.sh`` fetches and checks them. Without
them the session says so once at the start and the tests that read them are skipped, each
naming the missing file (``BIRS_REQUIRE_SHARED_IFC=1``, as CI sets, makes them fail instead).
Reading a model takes up to a few seconds, so every model is read at most once per test session
through :func:`shared_building`.
"""

from __future__ import annotations

import functools
import json
import os
from pathlib import Path

import pytest

from birs_core.bim.ifc_io import read_building
from birs_core.bim.model import Building

REPO = Path(__file__).resolve().parents[1]
SHARED_IFC = Path(os.environ.get("BIRS_SHARED_IFC", REPO.parent / "shared" / "ifc"))
MANIFEST = REPO / "tests" / "data" / "shared_models.json"
SHARED_MODELS: tuple[str, ...] = tuple(
    m["file"] for m in json.loads(MANIFEST.read_text(encoding="utf-8"))["models"]
)
_HOW = "fetch them with `bash scripts/fetch-models.sh`, or set BIRS_SHARED_IFC to their folder"


def missing_models() -> list[str]:
    """The shared models not in :data:`SHARED_IFC`."""
    return [name for name in SHARED_MODELS if not (SHARED_IFC / name).is_file()]


def pytest_collection_finish(session: pytest.Session) -> None:
    """One line once the tests are collected (even under ``-q``) when shared models are missing."""
    missing = missing_models()
    reporter = session.config.pluginmanager.get_plugin("terminalreporter")
    if missing and reporter is not None:
        reporter.write_line(
            f"shared IFC models: {len(missing)} of {len(SHARED_MODELS)} missing in {SHARED_IFC}; "
            f"the tests that read them are skipped: {_HOW}"
        )


def shared_model(name: str) -> Path:
    """Path of one shared model; a missing one skips the test (fails under BIRS_REQUIRE_SHARED_IFC)."""
    path = SHARED_IFC / name
    if not path.is_file():
        message = f"shared IFC model {name} is not in {SHARED_IFC}: {_HOW}"
        if os.environ.get("BIRS_REQUIRE_SHARED_IFC"):
            pytest.fail(message)
        pytest.skip(message)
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
