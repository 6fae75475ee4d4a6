"""Fuzzing ``birs weights FILE``: random text, random bytes and mutated weights files end in exit 0,
or exit 2 with one line on stderr; never a traceback. Pure Python: run in this process."""

from __future__ import annotations

import re
import tempfile
from pathlib import Path

from hypothesis import given
from hypothesis import strategies as st

from birs_core.topology.weights_file import default_weights_text
from tests.fuzzing import budget, run_cli

VALUE = re.compile(r"(?<== )[^\n]+")
VALUES = st.sampled_from(
    [
        "-1",
        "1e308",
        "inf",
        "nan",
        "'x'",
        "[]",
        "[1, 2]",
        "true",
        "1979-05-27",
        "{a = 1}",
        "9" * 30,
        "9" * 5000,
    ]
) | st.floats().map(repr)


def _birs_weights(data: bytes) -> None:
    with tempfile.TemporaryDirectory(prefix="birs-fuzz-") as tmp:
        path = Path(tmp) / "weights.toml"
        path.write_bytes(data)
        run_cli(["weights", str(path)]).assert_clean()


@budget(60)
@given(data=st.binary(max_size=400) | st.text(max_size=400).map(str.encode))
def test_random_weights_files_are_refused_in_one_line(data: bytes) -> None:
    _birs_weights(data)


@budget(80)
@given(data=st.data())
def test_mutated_weights_files_are_read_or_refused_in_one_line(data: st.DataObject) -> None:
    text = default_weights_text()
    spans = [m.span() for m in VALUE.finditer(text)]
    for _ in range(data.draw(st.integers(1, 3), label="edits")):
        start, end = data.draw(st.sampled_from(spans), label="value")
        text = text[:start] + data.draw(VALUES, label="replacement") + text[end:]
        spans = [m.span() for m in VALUE.finditer(text)]
    _birs_weights(text.encode())
