"""Fuzzing ``birs site show --site FILE``: random bytes and mutated site files end in exit 0, or
exit 2 with one line on stderr; never a traceback. Pure Python: run in this process, on the sample
building's XML database (read in milliseconds)."""

from __future__ import annotations

import copy
import datetime as dt
import functools
import json
import tempfile
from pathlib import Path
from typing import Any

from hypothesis import given
from hypothesis import strategies as st

from birs_core.bim.site_file import encode_site_status
from birs_core.bim.site_status import with_hazard, with_scan
from birs_core.bim.xml_db import write_building
from tests.conftest import sample_building
from tests.fuzzing import budget, run_cli

LEAVES = (
    st.none()
    | st.booleans()
    | st.integers()
    | st.floats()
    | st.text(max_size=20)
    | st.sampled_from(["2026-12-01", "2026-02-30", "2999-01-01", "", "x" * 5000])
)
VALUES = st.recursive(
    LEAVES, lambda c: st.lists(c, max_size=3) | st.dictionaries(st.text(max_size=8), c, max_size=3)
)


@functools.cache
def _model() -> Path:
    """The sample building as an XML database, written once per session."""
    path = Path(tempfile.mkdtemp(prefix="birs-fuzz-site-")) / "sample.xml"
    write_building(sample_building(), path)
    return path


def _good_document() -> dict[str, Any]:
    spaces = sample_building().spaces
    status = with_hazard({}, spaces[0].global_id, "Ponçage")
    status = with_scan(status, spaces[1].global_id, dt.date(2026, 12, 1))
    return dict(encode_site_status(status, {s.global_id: s.display_name for s in spaces}))


def _birs_site_show(data: bytes) -> None:
    with tempfile.TemporaryDirectory(prefix="birs-fuzz-") as tmp:
        site = Path(tmp) / "model.site.json"
        site.write_bytes(data)
        run_cli(["site", "show", str(_model()), "--site", str(site)]).assert_clean()


@budget(60)
@given(data=st.binary(max_size=300) | VALUES.map(lambda v: json.dumps(v).encode()))
def test_random_site_files_are_refused_in_one_line(data: bytes) -> None:
    _birs_site_show(data)


@budget(80)
@given(data=st.data())
def test_mutated_site_files_are_read_or_refused_in_one_line(data: st.DataObject) -> None:
    document = copy.deepcopy(_good_document())
    for _ in range(data.draw(st.integers(1, 3), label="edits")):
        spaces = document.get("spaces")
        objects = [document] + (
            [spaces, *(e for e in spaces.values() if isinstance(e, dict))] if isinstance(spaces, dict) else []
        )
        target = data.draw(st.sampled_from(objects), label="object")
        key = data.draw(st.sampled_from([*target, "v", "spaces", "hazzard", "GID-NONE"]), label="key")
        if data.draw(st.booleans(), label="remove"):
            target.pop(key, None)
        else:
            target[key] = data.draw(VALUES, label="value")
    _birs_site_show(json.dumps(document).encode())


def test_a_site_file_nested_100000_deep_is_one_line() -> None:
    _birs_site_show(b"[" * 100_000 + b"]" * 100_000)
