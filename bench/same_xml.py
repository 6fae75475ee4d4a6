"""Check that two versions of BIRS extract the same building models, byte for byte.

A speed-up of the reader must not change a result. This extracts every shared model with the
BIRS found under each of two source trees (a subprocess each, ``PYTHONPATH`` set to the tree)
and compares the XML databases (``bim.xml_db.export_building``: every coordinate in full
precision, every warning) byte for byte.

    python bench/same_xml.py BEFORE_TREE [AFTER_TREE] [MODEL.ifc ...]
        (AFTER_TREE defaults to this checkout; models to every one in ../shared/ifc or
        $BIRS_SHARED_IFC)

e.g. ``git archive main | tar -x -C /tmp/main-tree; python bench/same_xml.py /tmp/main-tree``.
Exits 1 when a model differs and names the first differing line.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

SHARED = Path(
    os.environ.get("BIRS_SHARED_IFC", Path(__file__).resolve().parents[1].parent / "shared" / "ifc")
)
DUMP = (
    "import sys; from pathlib import Path; "
    "from birs_core.bim.ifc_io import read_building; from birs_core.bim.xml_db import export_building; "
    "[Path(out).write_bytes(export_building(read_building(src))) "
    "for src, out in zip(sys.argv[1::2], sys.argv[2::2], strict=True)]"
)


def dump(tree: Path, models: list[Path], folder: Path) -> list[Path]:
    """The XML database of each model as extracted by the BIRS in ``tree``."""
    folder.mkdir(parents=True, exist_ok=True)
    outs = [folder / f"{m.stem}.xml" for m in models]
    env = {**os.environ, "PYTHONPATH": str(tree)}
    args = [str(a) for pair in zip(models, outs, strict=True) for a in pair]
    subprocess.run([sys.executable, "-c", DUMP, *args], env=env, check=True, cwd=tree)
    return outs


def first_difference(a: bytes, b: bytes) -> str:
    """The first line where ``a`` and ``b`` differ, both versions."""
    for number, (x, y) in enumerate(zip(a.splitlines(), b.splitlines(), strict=False), 1):
        if x != y:
            return f"line {number}:\n  - {x.decode()[:300]}\n  + {y.decode()[:300]}"
    return f"one is a prefix of the other ({len(a)} vs {len(b)} bytes)"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("before", type=Path)
    parser.add_argument("after", type=Path, nargs="?", default=Path(__file__).resolve().parents[1])
    parser.add_argument("--models", nargs="*", type=Path)
    args = parser.parse_args()
    models = args.models or sorted(SHARED.glob("*.ifc"))
    if not models:
        parser.error(f"no IFC models in {SHARED}: name them or set BIRS_SHARED_IFC")
    differ = 0
    with tempfile.TemporaryDirectory(prefix="birs-same-xml-") as tmp:
        before = dump(args.before.resolve(), models, Path(tmp) / "before")
        after = dump(args.after.resolve(), models, Path(tmp) / "after")
        for model, x, y in zip(models, before, after, strict=True):
            a, b = x.read_bytes(), y.read_bytes()
            same = a == b
            differ += not same
            print(f"{model.name:40} {len(a):>9} bytes  {'identical' if same else 'DIFFERENT'}")
            if not same:
                print(first_difference(a, b))
    sys.exit(1 if differ else 0)


if __name__ == "__main__":
    main()
