"""Fuzzing ``birs extract``: random bytes and mutated real IFC files end in exit 0, or exit 2 with one
line on stderr; never a traceback, never a signal.

Random bytes never pass the header check and run in this process; mutated IFC files reach
ifcopenshell's parser and geometry kernel, which can crash, so each runs in a forked child.
"""

from __future__ import annotations

import re
import tempfile
from pathlib import Path

from hypothesis import given
from hypothesis import strategies as st

from tests.conftest import sample_path, shared_model
from tests.fuzzing import budget, run_cli, run_cli_forked

SMALLHOUSE = "smallhouse_revit2016.ifc"
REFERENCE = re.compile(rb"#\d+")
TOKEN = re.compile(rb"(?<=[(,])(?:'[^']*'|[-0-9.E]+|\.[A-Z_]+\.|\$|\*|#\d+)(?=[,)])")
REPLACEMENTS = [
    b"$",
    b"*",
    b"''",
    b"'x'",
    b"0.",
    b"-1.E300",
    b"1",
    b".T.",
    b".NOTANENUM.",
    b"()",
    b"(#1)",
    b"#1",
]


def _birs_extract(data: bytes, forked: bool) -> None:
    with tempfile.TemporaryDirectory(prefix="birs-fuzz-") as tmp:
        path = Path(tmp) / "model.ifc"
        path.write_bytes(data)
        outcome = (run_cli_forked if forked else run_cli)(["extract", str(path)])
        outcome.assert_clean()


@budget(30)
@given(data=st.binary(max_size=2000))
def test_random_bytes_are_refused_in_one_line(data: bytes) -> None:
    _birs_extract(data, forked=False)


Edit = tuple[str, int, int]  # (kind, where: a byte offset or an index, argument)


@st.composite
def edits(draw: st.DrawFn) -> list[Edit]:
    """One to three edits of a model: bytes, ranges, references or attribute values."""
    return [
        (
            draw(st.sampled_from(["bytes", "delete", "duplicate", "reference", "token"])),
            draw(st.integers(0, 10**6)),
            draw(st.integers(0, 3000)),
        )
        for _ in range(draw(st.integers(1, 3)))
    ]


def mutate(data: bytes, changes: list[Edit]) -> bytes:
    """``data`` with ``changes`` applied; offsets and indices wrap around what there is."""
    out = bytearray(data)
    for kind, where, argument in changes:
        at = where % len(out)
        if kind == "bytes":
            out[at : at + 1 + argument % 4] = argument.to_bytes(2, "little")[: 1 + argument % 2]
        elif kind == "delete":
            del out[at : at + 1 + argument % 400]
        elif kind == "duplicate":
            out[at:at] = out[at : at + 1 + argument % 400]
        elif kind == "reference":  # point an attribute at another entity: cycles, wrong types
            spans = [m.span() for m in REFERENCE.finditer(out)]
            if spans:
                start, end = spans[where % len(spans)]
                out[start:end] = b"#%d" % (1 + argument)
        else:  # an attribute value of another kind: a string for a number, $ for a list, ...
            spans = [m.span() for m in TOKEN.finditer(out)]
            if spans:
                start, end = spans[where % len(spans)]
                out[start:end] = REPLACEMENTS[argument % len(REPLACEMENTS)]
    return bytes(out)


@budget(40, shrink=False)
@given(changes=edits())
def test_mutated_ifc_files_are_read_or_refused_in_one_line(changes: list[Edit]) -> None:
    _birs_extract(mutate(shared_model(SMALLHOUSE).read_bytes(), changes), forked=True)


@budget(15, shrink=False)
@given(changes=edits())
def test_a_mutated_sample_building_is_read_or_refused_in_one_line(changes: list[Edit]) -> None:
    _birs_extract(mutate(sample_path().read_bytes(), changes), forked=True)  # IFC4, from ifcopenshell.api
