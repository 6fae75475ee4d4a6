"""A model reads the same whatever the process read before it.

A curtain wall's or a stair's parts come from a set whose order follows ifcopenshell's instance
counter, which counts every instance parsed in the process: unsorted, the curtain wall's materials
and the first vertex of its footprint changed with what had been opened earlier, so ``birs
extract`` alone and a longer process wrote different XML (and the cache kept whichever came first).
Each read here is a fresh interpreter, with and without another model parsed first.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from tests.conftest import sample_path, shared_model

_READ = """
import sys
from pathlib import Path
import ifcopenshell
from birs_core.bim.ifc_io import read_building
from birs_core.bim.xml_db import write_building
for before in sys.argv[3:]:
    ifcopenshell.open(before)
write_building(read_building(Path(sys.argv[1])), Path(sys.argv[2]))
"""


def _xml(model: Path, out: Path, *read_before: Path) -> bytes:
    subprocess.run([sys.executable, "-c", _READ, str(model), str(out), *map(str, read_before)], check=True)
    return out.read_bytes()


@pytest.mark.parametrize("name", ["AC22-Space-CurtainWall-01.ifc", "Ifc4_SampleHouse.ifc"])
def test_a_shared_model_with_curtain_walls_reads_the_same_after_another_model(
    name: str, tmp_path: Path
) -> None:
    model, other = shared_model(name), shared_model("Office_A_20110811.ifc")
    assert _xml(model, tmp_path / "alone.xml") == _xml(model, tmp_path / "after.xml", other)


def test_the_sample_building_reads_the_same_after_another_model(tmp_path: Path) -> None:
    other = shared_model("Office_A_20110811.ifc")
    alone = _xml(sample_path(), tmp_path / "alone.xml")
    assert alone == _xml(sample_path(), tmp_path / "after.xml", other, other)
