"""``birs extract``: the summary and the JSON a user scripts against."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from tests.conftest import sample_path, shared_model


def _birs(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "birs_core", *args], capture_output=True, text=True, check=False
    )


def test_json_has_every_documented_field() -> None:
    result = _birs("extract", str(sample_path()), "--json")
    assert result.returncode == 0, result.stderr
    model = json.loads(result.stdout)
    assert {"storeys", "spaces", "doors", "passages", "vertical_connections", "warnings"} <= set(model)
    space = next(s for s in model["spaces"] if s["display_name"] == "CORRIDOR VITRE")
    assert {
        "global_id",
        "name",
        "long_name",
        "storey",
        "area_m2",
        "center",
        "footprint",
        "walls",
        "bounds_method",
    } <= set(space)
    assert space["has_glass_wall"] is True
    assert any(w["is_glass"] and w["ifc_class"] == "IfcCurtainWall" for w in space["walls"])
    door = next(d for d in model["doors"] if d["name"] == "D-ENTREE")
    assert "OUTSIDE" in door["connects"]
    assert {"center", "width", "storey", "swings_into", "operation_type", "direction_source"} <= set(door)
    assert len(model["passages"]) == 4
    assert all(len(p["spaces"]) == 2 and p["width"] >= 0.6 for p in model["passages"])


def test_summary_counts_and_warnings(tmp_path: Path) -> None:
    out = tmp_path / "xbim.xml"
    result = _birs("extract", str(shared_model("xbim_House_broken_door_geometry.ifc")), "-o", str(out))
    assert result.returncode == 0, result.stderr
    assert "spaces 13, walls" in result.stdout
    assert "doors 19" in result.stdout
    assert "no body geometry" in result.stdout  # the broken doors are named
    assert out.exists() and out.read_bytes().startswith(b"<?xml")


def test_extra_glass_patterns_from_the_command_line() -> None:
    model = str(shared_model("Duplex_A_20110907.ifc"))
    plain = _birs("extract", model)
    brick = _birs("extract", model, "--glass-pattern", "brick")
    assert "glass walls: 0" in plain.stdout
    assert "glass walls: 0" not in brick.stdout
    bad = _birs("extract", model, "--glass-pattern", "(")
    assert bad.returncode == 2 and "not a valid regular expression" in bad.stderr
