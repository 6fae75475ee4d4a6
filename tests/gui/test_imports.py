"""The dashboard talks to robots only through ``protocol/``: its kernel loads no stage, numba or scipy."""

from __future__ import annotations

import ast
import json
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
ALLOWED = ("birs_core", "birs_core.errors", "birs_core.excerpt", "birs_core.protocol")  # roots, stage-free helpers, the protocol
FORBIDDEN = (
    "numba",
    "scipy",
    "birs_core.topology",
    "birs_core.bim",
    "birs_core.robot",
    "birs_core.navigation",
)


def _notebook_imports(path: Path) -> list[str]:
    """The import statements of a notebook's code cells, as source lines."""
    notebook = json.loads(path.read_text(encoding="utf-8"))
    lines = []
    for cell in notebook["cells"]:
        if cell["cell_type"] != "code":
            continue
        tree = ast.parse("".join(cell["source"]))
        lines += [ast.unparse(node) for node in tree.body if isinstance(node, ast.Import | ast.ImportFrom)]
    return lines


def _modules_after(statements: list[str]) -> set[str]:
    """The modules a fresh interpreter has loaded after running ``statements``."""
    program = "\n".join([*statements, "import sys, json", "print(json.dumps(sorted(sys.modules)))"])
    done = subprocess.run(
        [sys.executable, "-c", program], capture_output=True, text=True, check=True, cwd=REPO
    )
    return set(json.loads(done.stdout.splitlines()[-1]))


def _offending(modules: set[str]) -> list[str]:
    bad = [m for m in modules if m.split(".")[0] in ("numba", "scipy")]
    bad += [
        m
        for m in modules
        if m.startswith("birs_core") and m not in ALLOWED and not m.startswith("birs_core.protocol.")
    ]
    return sorted(bad)


def test_importing_the_whole_dashboard_loads_only_the_protocol() -> None:
    views = sorted(p.stem for p in (REPO / "birs_gui" / "views").glob("*.py") if p.stem != "__init__")
    modules = sorted(p.stem for p in (REPO / "birs_gui").glob("*.py") if p.stem != "__init__")
    statements = [f"import birs_gui.{m}" for m in modules] + [f"import birs_gui.views.{v}" for v in views]
    loaded = _modules_after(statements)
    assert "birs_gui.app" in loaded and "birs_core.protocol.messages" in loaded
    assert _offending(loaded) == []


def test_the_dashboard_notebooks_imports_load_only_the_protocol() -> None:
    statements = _notebook_imports(REPO / "notebooks" / "dashboard.ipynb")
    assert statements, "the dashboard notebook imports nothing"
    assert _offending(_modules_after(statements)) == []


def test_the_protocol_imports_no_stage() -> None:
    loaded = _modules_after(
        [f"import birs_core.protocol.{p.stem}" for p in (REPO / "birs_core" / "protocol").glob("*.py")]
    )
    assert _offending(loaded) == []
    assert not [m for m in loaded if m.startswith(FORBIDDEN)]
