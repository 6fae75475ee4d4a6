"""The bulk name lookup gives exactly what cutting each name out and looking it up gives."""

from __future__ import annotations

import re

import numpy as np
import pytest

from birs_core.bim import spf_names
from birs_core.bim.spf_names import names_between
from birs_core.bim.spf_screen import _entity_index
from tests.conftest import SHARED_MODELS, shared_model

INDEX = _entity_index("IFC4")


def _one_by_one(data: bytes, starts: np.ndarray, ends: np.ndarray) -> np.ndarray:
    """The reference: each name cut out, stripped, upper-cased and looked up on its own."""
    return np.array(
        [INDEX.get(data[s:e].strip(b" \t\r\n").upper(), -1) for s, e in zip(starts, ends, strict=True)],
        dtype=np.int64,
    )


def _spans(data: bytes, pattern: bytes) -> tuple[np.ndarray, np.ndarray]:
    found = [m.span(1) for m in re.finditer(pattern, data)]
    return np.array([s for s, _ in found], dtype=np.int64), np.array([e for _, e in found], dtype=np.int64)


@pytest.mark.parametrize("name", SHARED_MODELS)
def test_every_statement_name_and_typed_value_of_a_shared_model_is_found_as_one_by_one(name: str) -> None:
    data = shared_model(name).read_bytes()
    for pattern in (rb"=\s*([A-Za-z0-9_ ]+)\(", rb"[(,]([A-Z][A-Z0-9_]*)\("):  # statements, typed values
        starts, ends = _spans(data, pattern)
        assert len(starts) > 10
        found = names_between(data, starts, ends, INDEX)
        assert np.array_equal(found, _one_by_one(data, starts, ends))
        assert (found >= 0).mean() > 0.9  # and the shared models' names are the schema's


def test_spellings_lengths_and_the_text_end_are_found_as_one_by_one() -> None:
    long_name = b"IFCCARTESIANTRANSFORMATIONOPERATOR2DNONUNIFORM"  # 46 bytes, the longest in IFC4
    names = [
        b"IFCWALL",
        b"ifcwall",  # any case
        b" IFCWALL\t",  # whitespace around
        b"IFCWALLSTANDARDCASE",
        b"IFCWAL",
        b"IFCWALLX",  # 8 bytes: one whole word
        b"IFCDOOR",
        long_name,
        long_name + b"X" * 10,  # over 48 bytes: one by one
        b"NOTANENTITY",
        b"",
    ]
    text = b"(" + b"(".join(names) + b"("
    starts, ends = [], []
    at = 1
    for name in names:
        starts.append(at)
        ends.append(at + len(name))
        at += len(name) + 1
    starts_a, ends_a = np.array(starts, dtype=np.int64), np.array(ends, dtype=np.int64)
    found = names_between(text, starts_a, ends_a, INDEX)
    assert np.array_equal(found, _one_by_one(text, starts_a, ends_a))
    assert found[0] == found[1] == found[2] == INDEX[b"IFCWALL"]
    assert found[7] == INDEX[long_name] and found[8] == found[9] == found[10] == -1
    reversed_span = names_between(text, starts_a[:1] + 3, starts_a[:1], INDEX)
    assert reversed_span.tolist() == [-1]


def test_names_that_share_a_slot_are_each_found(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(spf_names, "_SLOT_BITS", 1)  # two slots: most names collide
    data = shared_model("smallhouse_revit2016.ifc").read_bytes()
    starts, ends = _spans(data, rb"=\s*([A-Za-z0-9_ ]+)\(")
    found = names_between(data, starts, ends, INDEX)
    assert np.array_equal(found, _one_by_one(data, starts, ends))
    assert len(set(found.tolist())) > 10
