"""The per-user model cache (``bim.cache``): keyed by content, BIRS's version and the options."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from birs_core.bim import cache, ifc_io
from birs_core.bim.load import load_building
from birs_core.bim.model import Building
from birs_core.bim.options import ExtractOptions
from tests.conftest import shared_model

MODEL = "smallhouse_revit2016.ifc"


@pytest.fixture
def model(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.setenv("BIRS_CACHE_DIR", str(tmp_path / "cache"))
    return Path(shutil.copy(shared_model(MODEL), tmp_path / "house.ifc"))


@pytest.fixture
def reads(monkeypatch: pytest.MonkeyPatch) -> list[Path]:
    """The IFC files actually read (not served from the cache) from now on."""
    seen: list[Path] = []
    real = ifc_io.read_building

    def spy(path: Path | str, **kwargs: object) -> Building:
        seen.append(Path(path))
        return real(path, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(ifc_io, "read_building", spy)
    return seen


def test_a_second_load_comes_from_the_cache_and_is_the_same_model(model: Path, reads: list[Path]) -> None:
    first = load_building(model)
    second = load_building(model)
    assert reads == [model]
    assert second == first
    assert len(list((model.parent / "cache" / "buildings").glob("*.xml"))) == 1


def test_editing_the_file_reads_it_again(model: Path, reads: list[Path]) -> None:
    load_building(model)
    with model.open("ab") as handle:
        handle.write(b"\n")  # same model, other bytes
    load_building(model)
    assert reads == [model, model]


def test_a_new_birs_version_reads_the_file_again(
    model: Path, reads: list[Path], monkeypatch: pytest.MonkeyPatch
) -> None:
    load_building(model)
    monkeypatch.setattr(cache, "__version__", "99.0")
    load_building(model)
    assert reads == [model, model]


def test_other_extraction_options_are_cached_apart(model: Path, reads: list[Path]) -> None:
    load_building(model)
    load_building(model, ExtractOptions(glass_patterns=("brick",)))
    load_building(model, ExtractOptions(glass_patterns=("brick",)))
    assert reads == [model, model]


def test_the_same_content_elsewhere_names_its_own_source(model: Path, reads: list[Path]) -> None:
    load_building(model)
    twin = Path(shutil.copy(model, model.with_name("twin.ifc")))
    assert load_building(twin).source == str(twin)
    assert reads == [model]


def test_a_damaged_entry_is_rebuilt(model: Path, reads: list[Path]) -> None:
    first = load_building(model)
    (entry,) = (model.parent / "cache" / "buildings").glob("*.xml")
    entry.write_bytes(b"<building")
    assert load_building(model) == first
    assert reads == [model, model]
    assert load_building(model) == first
    assert reads == [model, model]


def test_an_unwritable_cache_folder_still_reads_the_model(
    model: Path, reads: list[Path], monkeypatch: pytest.MonkeyPatch
) -> None:
    blocker = model.parent / "not-a-folder"
    blocker.write_text("a file where the cache folder should be", encoding="utf-8")
    monkeypatch.setenv("BIRS_CACHE_DIR", str(blocker))
    assert load_building(model).spaces
    assert load_building(model).spaces
    assert reads == [model, model]


def test_cache_false_always_reads_the_ifc(model: Path, reads: list[Path]) -> None:
    load_building(model)
    load_building(model, cache=False)
    assert reads == [model, model]
