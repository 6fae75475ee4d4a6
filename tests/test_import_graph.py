"""birs_core has no import circle: no module imports, even inside a function, one that imports it back.

A circle works until someone imports its other end first (a module then meets the other half
initialised), and it ties two modules that should have one direction between them. Issue 24
broke the last three: ``robot/drives.py`` ↔ ``robot/ros2_drive.py`` (the drive records moved to
``robot/drive_site.py``), ``robot/service.py`` ↔ ``robot/warmup.py`` (the kernels to
``robot/kernels.py``) and ``bim/sample.py`` ↔ ``bim/sample_path.py`` (the file name to
``bim/sample_cache.py``). The graph is read from the source with :mod:`ast`: every ``import`` and
``from … import`` naming a ``birs_core`` module, at module level, in a function or under
``TYPE_CHECKING``. The command modules that ``birs_core/cli/__init__.py`` loads by name
(``importlib.import_module``) are not edges: nothing imports the package back from them.
"""

from __future__ import annotations

import ast
import importlib.util
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
PACKAGE = REPO / "birs_core"

ALLOWED: dict[frozenset[str], str] = {}
"""Circles kept on purpose, each with why; none is needed today."""

BROKEN = [
    "birs_core.robot.drives",
    "birs_core.robot.ros2_drive",
    "birs_core.robot.service",
    "birs_core.robot.warmup",
    "birs_core.bim.sample",
    "birs_core.bim.sample_path",
]
"""The ends of the circles issue 24 broke: each must import first in a fresh interpreter."""


def module_names() -> dict[str, Path]:
    """Every module of birs_core by dotted name (a package by its own name)."""
    names = {}
    for path in PACKAGE.rglob("*.py"):
        parts = path.relative_to(REPO).with_suffix("").parts
        names[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return names


def _owner(name: str, modules: dict[str, Path]) -> str:
    """The module ``name`` is, or the nearest package holding it (``birs_core.x.y`` of an attribute ``y``)."""
    while name not in modules and "." in name:
        name = name.rsplit(".", 1)[0]
    return name


def imported(path: Path, name: str, modules: dict[str, Path]) -> Iterator[str]:
    """The birs_core modules the module ``name`` at ``path`` imports, anywhere in its source."""
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            yield from (_owner(a.name, modules) for a in node.names if a.name.split(".")[0] == "birs_core")
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*up, *([base] if base else [])])
            if base.split(".")[0] != "birs_core":
                continue
            for alias in node.names:  # ``from pkg import module`` imports the module
                yield _owner(f"{base}.{alias.name}", modules)


def import_graph() -> dict[str, set[str]]:
    """Module → the birs_core modules it imports (itself left out)."""
    modules = module_names()
    return {name: set(imported(path, name, modules)) - {name} for name, path in modules.items()}


def circles(graph: dict[str, set[str]]) -> list[frozenset[str]]:
    """The strongly connected components of more than one module (Tarjan 1972, iteratively)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[frozenset[str]] = []
    for root in sorted(graph):
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            node, edges = work[-1]
            for nxt in edges:
                if nxt not in index:
                    index[nxt] = low[nxt] = len(index)
                    stack.append(nxt)
                    on_stack.add(nxt)
                    work.append((nxt, iter(sorted(graph.get(nxt, ())))))
                    break
                if nxt in on_stack:
                    low[node] = min(low[node], index[nxt])
            else:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[node])
                if low[node] == index[node]:
                    component = set()
                    while True:
                        member = stack.pop()
                        on_stack.discard(member)
                        component.add(member)
                        if member == node:
                            break
                    if len(component) > 1:
                        found.append(frozenset(component))
    return found


def test_the_graph_finds_a_circle_through_a_function_local_import(tmp_path: Path) -> None:
    """The check means something: a circle closed only inside a function is found."""
    assert circles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [frozenset({"a", "b", "c"})]
    modules = {"birs_core.robot.service": tmp_path / "s.py", "birs_core.robot.warmup": tmp_path / "w.py"}
    late = tmp_path / "w.py"
    late.write_text("def main():\n    from birs_core.robot.service import MissionService\n", encoding="utf-8")
    assert list(imported(late, "birs_core.robot.warmup", modules)) == ["birs_core.robot.service"]


def test_birs_core_has_no_import_circle() -> None:
    graph = import_graph()
    assert graph.get("birs_core.robot.service")
    unexpected = [sorted(c) for c in circles(graph) if c not in ALLOWED]
    assert unexpected == []


@pytest.mark.parametrize("module", BROKEN)
def test_each_end_of_a_broken_circle_imports_first(module: str) -> None:
    """In a fresh interpreter, so that nothing imported earlier hides a half-initialised module."""
    if module.endswith("ros2_drive") and importlib.util.find_spec("rclpy") is None:
        pytest.skip("rclpy is not installed")
    done = subprocess.run(
        [sys.executable, "-c", f"import {module}"],
        capture_output=True,
        text=True,
        cwd=REPO,
        timeout=300,
        check=False,
    )
    assert done.returncode == 0, done.stderr[-2000:]


def test_the_inspection_stage_sits_between_navigation_and_robot() -> None:
    """Issue 23: only the command line and the robot may import ``birs_core.inspection``; it imports
    neither of them, nor the topology or protocol stages above navigation."""
    graph = import_graph()
    users = sorted(
        name
        for name, deps in graph.items()
        if any(d.startswith("birs_core.inspection") for d in deps)
        and not name.startswith(("birs_core.inspection", "birs_core.cli", "birs_core.robot"))
    )
    assert users == []
    above = ("birs_core.cli", "birs_core.robot", "birs_core.protocol", "birs_core.topology")
    reaches = sorted(
        f"{name} -> {d}"
        for name, deps in graph.items()
        if name.startswith("birs_core.inspection")
        for d in deps
        if d.startswith(above)
    )
    assert reaches == []
