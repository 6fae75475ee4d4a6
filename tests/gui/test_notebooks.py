"""The notebooks run headless from top to bottom, as ``jupyter nbconvert --execute`` would run them."""

from __future__ import annotations

import os
import re
from pathlib import Path

import nbclient
import nbformat
import pytest

from tests.gui.processes import REPO, free_port

pytestmark = pytest.mark.timeout(300)


def execute(path: Path, env: dict[str, str] | None = None) -> nbformat.NotebookNode:
    notebook = nbformat.read(path, as_version=4)
    old = dict(os.environ)
    os.environ.update(env or {})
    try:
        nbclient.NotebookClient(notebook, timeout=240, kernel_name="python3",
                                resources={"metadata": {"path": str(path.parent)}}).execute()  # fmt: skip
    finally:
        os.environ.clear()
        os.environ.update(old)
    return notebook


def outputs(notebook: nbformat.NotebookNode) -> list[dict[str, object]]:
    return [o for cell in notebook.cells if cell.cell_type == "code" for o in cell.outputs]


def test_the_weights_exploration_notebook_plots_how_the_path_changes() -> None:
    notebook = execute(REPO / "notebooks" / "weights_exploration.ipynb")
    found = outputs(notebook)
    assert not [o for o in found if o["output_type"] == "error"]
    text = "".join(str(o.get("text", "")) for o in found if o["output_type"] == "stream")
    assert "route: CORRIDOR OUEST → CORRIDOR CENTRAL → CORRIDOR EST" in text
    assert "cost 40 = 28 for room sizes + 12 for walls (glass costs more)" in text
    assert "the route leaves CORRIDOR VITRE once a room with a glass wall costs 4 points or more" in text
    prose = "".join(str(cell.source) for cell in notebook.cells if cell.cell_type == "markdown")
    words = text + re.sub(r"\(?\*For experts:\*[^\n]*", "", prose)  # the file's keys only behind "for experts"
    for symbol in ("w_m", "w_h", "material.glass", "{'"):  # the paper's symbols, the file's keys, a raw dict
        assert symbol not in words
    images = [o for o in found if "image/png" in o.get("data", {})]  # type: ignore[operator]
    assert len(images) == 3


def test_the_dashboard_notebook_builds_the_app_with_no_robot_up() -> None:
    nobody = f"tcp/127.0.0.1:{free_port()}"
    notebook = execute(REPO / "notebooks" / "dashboard.ipynb", {"BIRS_ZENOH_CONNECT": nobody})
    found = outputs(notebook)
    assert not [o for o in found if o["output_type"] == "error"]
    widgets = [o for o in found if "application/vnd.jupyter.widget-view+json" in o.get("data", {})]  # type: ignore[operator]
    assert len(widgets) == 1
