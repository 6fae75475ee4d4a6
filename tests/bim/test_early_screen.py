"""The type check's screen, run in a thread beside ifcopenshell's parse, judges as it does after it.

Whatever way ``open_spf`` ends, the thread has ended with it, and the error is the one line it
would be with the screen run after the parse.
"""

from __future__ import annotations

import threading
from pathlib import Path

import ifcopenshell
import pytest

from birs_core.bim import early_screen
from birs_core.bim.early_screen import THREAD_NAME, EarlyScreen
from birs_core.bim.errors import IfcImportError
from birs_core.bim.spf import open_spf
from birs_core.bim.spf_screen import screen_text, suspects
from tests.conftest import SHARED_MODELS, sample_path, shared_model

SMALLHOUSE = "smallhouse_revit2016.ifc"
WRONG_REFERENCE = (b"#2179= IFCMAPPEDITEM(#2049,#1631);", b"#2179= IFCMAPPEDITEM(#1954,#1631);")
UNDEFINED_REFERENCE = (b"#111= IFCLOCALPLACEMENT(#32,#110);", b"#111= IFCLOCALPLACEMENT(#32,#999999);")


@pytest.fixture(autouse=True)
def _every_file_screened_beside_its_parse(monkeypatch: pytest.MonkeyPatch) -> None:
    """The small models here (smallhouse: 110 kB) are otherwise screened after their parse."""
    monkeypatch.setattr(early_screen, "MIN_BYTES", 0)


def _screen_threads() -> list[threading.Thread]:
    return [t for t in threading.enumerate() if t.name == THREAD_NAME]


def _variant(tmp_path: Path, data: bytes, name: str = "variant.ifc") -> Path:
    path = tmp_path / name
    path.write_bytes(data)
    return path


def _damaged(tmp_path: Path, change: tuple[bytes, bytes]) -> Path:
    data = shared_model(SMALLHOUSE).read_bytes()
    assert change[0] in data
    return _variant(tmp_path, data.replace(*change))


def _refusal(path: Path) -> str:
    """The one-line error ``open_spf`` gives for ``path``, once no screen thread runs any more."""
    with pytest.raises(IfcImportError) as caught:
        open_spf(path)
    assert _screen_threads() == []
    message = str(caught.value)
    assert "\n" not in message
    return message


@pytest.mark.parametrize("name", SHARED_MODELS)
def test_the_screen_beside_the_parse_passes_every_instance_of_a_shared_model(name: str) -> None:
    path = shared_model(name)
    screen = EarlyScreen.start(path, str(ifcopenshell.open(str(path)).schema_identifier), path.stat().st_size)
    assert screen is not None
    ifc = ifcopenshell.open(str(path))
    assert screen.suspects(ifc) == suspects(ifc, path.read_bytes()) == []
    assert _screen_threads() == []


def test_the_screen_beside_the_parse_names_the_same_suspects_as_after_it(tmp_path: Path) -> None:
    path = _damaged(tmp_path, WRONG_REFERENCE)
    screen = EarlyScreen.start(path, "IFC2X3", path.stat().st_size)
    assert screen is not None
    ifc = ifcopenshell.open(str(path))
    assert screen.suspects(ifc) == suspects(ifc, path.read_bytes()) == [2179]


def test_a_file_parsed_as_another_schema_than_the_guess_is_screened_again_for_the_parsed_one() -> None:
    path = shared_model(SMALLHOUSE)  # IFC2X3, judged first against IFC4's rules
    screen = EarlyScreen(path, "IFC4")
    ifc = ifcopenshell.open(str(path))
    assert screen.suspects(ifc) == suspects(ifc, path.read_bytes()) == []


def test_a_schema_ifcopenshell_lacks_starts_no_thread() -> None:
    assert EarlyScreen.start(shared_model(SMALLHOUSE), "IFC2X2_FINAL", 10**6) is None
    assert EarlyScreen.start(shared_model(SMALLHOUSE), None, 10**6) is None


def test_a_small_file_is_screened_after_its_parse(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(early_screen, "MIN_BYTES", 256 * 1024)
    path = shared_model(SMALLHOUSE)  # 110 kB
    assert EarlyScreen.start(path, "IFC2X3", path.stat().st_size) is None
    open_spf(path)
    assert _screen_threads() == []


def test_a_stopped_screen_gives_no_verdict() -> None:
    stop = threading.Event()
    stop.set()
    assert screen_text(shared_model(SMALLHOUSE).read_bytes(), "IFC2X3", stop) is None


def test_a_wrong_value_found_beside_the_parse_is_refused_in_the_same_line(tmp_path: Path) -> None:
    path = _damaged(tmp_path, WRONG_REFERENCE)
    assert _refusal(path) == (
        f"{path}: #2179 (IfcMappedItem) has #1954 (IfcCartesianPoint) as its MappingSource, which must "
        "be an IfcRepresentationMap: the file is corrupt"
    )


@pytest.mark.parametrize("percent", [10, 50, 90])
def test_a_truncated_file_is_refused_and_leaves_no_screen_running(tmp_path: Path, percent: int) -> None:
    data = shared_model(SMALLHOUSE).read_bytes()
    path = _variant(tmp_path, data[: len(data) * percent // 100])
    assert _refusal(path) == (
        f"{path}: the IFC file is truncated or incomplete: its {path.stat().st_size} bytes do not end "
        "with END-ISO-10303-21; (was the copy or the export interrupted?)"
    )


def test_a_file_cut_inside_a_statement_reaches_the_parse_which_refuses_it(tmp_path: Path) -> None:
    # the trailer put back: only ifcopenshell's parse, with the screen beside it, sees the cut
    data = sample_path().read_bytes()
    cut = data[: data.index(b"IFCWALL(") + 20] + b"\nENDSEC;\nEND-ISO-10303-21;\n"
    path = _variant(tmp_path, cut)
    assert _refusal(path).startswith(
        f"{path}: the IFC file is corrupt or does not match its declared schema IFC4: Expected "
    )


def test_a_file_the_parse_refuses_is_refused_in_one_line_with_the_screen_joined(tmp_path: Path) -> None:
    path = _damaged(tmp_path, UNDEFINED_REFERENCE)
    assert "#999999" in _refusal(path)


def test_a_bad_header_is_refused_before_any_screen_starts(tmp_path: Path) -> None:
    path = _variant(tmp_path, b"ISO-10303-21;\nHEADER;\nFILE_SCHEMA(('IFC2X2_FINAL'));\nENDSEC;\n")
    assert _refusal(path) == f"{path}: IFC schema IFC2X2_FINAL is not supported (supported: IFC2X3, IFC4, IFC4X3)"


class _ScreenFault(MemoryError):
    """What a screen that runs out of memory on a huge file would raise, here on purpose."""


def _faulty_screen(*args: object) -> None:
    raise _ScreenFault("the screen failed")


def test_an_error_inside_the_screen_surfaces_where_the_type_check_asks_for_its_verdict(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # the file, the parse and the thread are real; only the screen's failure is forced
    monkeypatch.setattr(early_screen, "screen_text", _faulty_screen)
    with pytest.raises(_ScreenFault, match=r"^the screen failed$"):
        open_spf(shared_model(SMALLHOUSE))
    assert _screen_threads() == []


def test_the_parse_s_refusal_wins_over_an_error_inside_the_screen(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # unthreaded, the screen ran only after a parse that succeeded: the parse's error comes first
    monkeypatch.setattr(early_screen, "screen_text", _faulty_screen)
    path = _damaged(tmp_path, UNDEFINED_REFERENCE)
    assert "#999999" in _refusal(path)


def test_the_screen_never_touches_the_file_ifcopenshell_parses(monkeypatch: pytest.MonkeyPatch) -> None:
    """Beside the parse the thread reads bytes and the schema only: every use of the parsed file
    (and the parse itself) is on the caller's thread (docs/big-models.md, stop 21)."""
    callers: set[str] = set()

    def watched(name: str) -> None:
        plain = getattr(ifcopenshell.file, name)

        def call(*args: object, **kwargs: object) -> object:
            callers.add(threading.current_thread().name)
            return plain(*args, **kwargs)

        monkeypatch.setattr(ifcopenshell.file, name, call)

    for name in ("__getattr__", "by_type", "by_id", "__iter__"):
        watched(name)
    plain_open = ifcopenshell.open

    def parse(*args: object, **kwargs: object) -> object:
        callers.add(threading.current_thread().name)
        return plain_open(*args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(ifcopenshell, "open", parse)
    ifc = open_spf(shared_model("Duplex_A_20110907.ifc"))
    assert ifc.by_type("IfcSpace")
    assert callers == {threading.main_thread().name}
