"""``birs plan`` and ``birs weights`` end to end on a copy of the sample building.

(They test ``birs_core/cli/plan.py`` and ``weights.py``; they sit here with the planner they drive.)
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from birs_core.bim.sample import default_sample_path
from birs_core.cli import main
from birs_core.topology.export import PlanJson
from birs_core.topology.weights import WeightsConfig
from birs_core.topology.weights_file import default_weights_text, dump_weights, parse_weights


@pytest.fixture
def model(tmp_path: Path) -> Path:
    """A private copy of the sample, so that no other test's site file beside it leaks in."""
    return Path(shutil.copy(default_sample_path(), tmp_path / "sample.ifc"))


def run_json(capsys: pytest.CaptureFixture[str], *argv: str) -> PlanJson:
    assert main(["plan", *argv, "--json", "--now", "2026-12-13"]) == 0
    document: PlanJson = json.loads(capsys.readouterr().out)
    return document


def test_plan_json_reproduces_paper_run_1(model: Path, capsys: pytest.CaptureFixture[str]) -> None:
    document = run_json(capsys, str(model), "--from", "corridor ouest", "--to", "C04")
    assert document["rooms"] == ["CORRIDOR OUEST", "CORRIDOR CENTRAL", "CORRIDOR EST"]
    assert document["total_weight"] == 40.0
    assert document["breakdown"] == {"w_m": 12.0, "w_a": 28.0, "w_s": 0.0, "w_h": 0.0, "w_d": 0.0}
    assert document["warning"] == {"active": False, "message": "", "rooms": []}
    alternatives = document["alternatives"]
    assert len(alternatives) == 2
    assert alternatives[0]["rooms"] == ["CORRIDOR OUEST", "CORRIDOR VITRE", "CORRIDOR EST"]


def test_plan_with_a_hazard_and_one_path(model: Path, capsys: pytest.CaptureFixture[str]) -> None:
    document = run_json(
        capsys, str(model), "--from", "CORRIDOR OUEST", "--to", "CORRIDOR EST",
        "--hazard", "CORRIDOR CENTRAL", "--alternatives", "1",
    )  # fmt: skip
    assert document["rooms"] == ["CORRIDOR OUEST", "CORRIDOR VITRE", "CORRIDOR EST"]
    assert document["total_weight"] == 48.0
    assert document["alternatives"] == []


def test_scanned_rooms_cost_more(model: Path, capsys: pytest.CaptureFixture[str]) -> None:
    document = run_json(
        capsys, str(model), "--from", "CORRIDOR OUEST", "--to", "CORRIDOR EST",
        "--scanned", "CORRIDOR CENTRAL=2026-12-10", "--alternatives", "1",
    )  # fmt: skip
    # CENTRAL scanned 3 days ago: +10, so 50 > 48 along the glass corridor
    assert document["rooms"] == ["CORRIDOR OUEST", "CORRIDOR VITRE", "CORRIDOR EST"]


def test_a_weights_file_changes_the_choice(
    model: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    weights = tmp_path / "w.toml"
    weights.write_text("[material]\nglass = 4\n", encoding="utf-8")
    document = run_json(
        capsys, str(model), "--from", "CORRIDOR OUEST", "--to", "CORRIDOR VITRE", "--weights", str(weights),
    )  # fmt: skip
    assert document["total_weight"] == 12 + 12


def test_a_site_file_is_read(model: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from birs_core.bim.load import load_building
    from birs_core.bim.rooms import resolve_space

    central = resolve_space(load_building(model), "CORRIDOR CENTRAL").global_id
    site = tmp_path / "site.json"
    site.write_text(json.dumps({"v": 1, "spaces": {central: {"hazard": True}}}), encoding="utf-8")
    document = run_json(
        capsys, str(model), "--from", "CORRIDOR OUEST", "--to", "CORRIDOR EST", "--site", str(site)
    )
    assert document["rooms"][1] == "CORRIDOR VITRE"


def test_the_text_output_names_rooms_doors_and_the_warning(
    model: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = ["plan", str(model), "--from", "CORRIDOR OUEST", "--to", "ARCHIVES 105", "--hazard", "BUREAU 104"]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "path 1: CORRIDOR OUEST → CORRIDOR CENTRAL → BUREAU 104 → ARCHIVES 105" in out
    assert "door D-104 (push)" in out
    assert "WARNING: " in out
    assert "path 2: " in out


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--from", "CORRIDOR OUEST", "--to", "CUISINE"], "no room 'CUISINE'"),
        (["--from", "CORRIDOR", "--to", "CORRIDOR EST"], "did you mean: CORRIDOR OUEST"),
        (["--from", "CORRIDOR OUEST", "--to", "CORRIDOR EST", "--hazard", "NOWHERE"], "NOWHERE"),
        (
            ["--from", "CORRIDOR OUEST", "--to", "CORRIDOR EST", "--site", "/nonexistent.json"],
            "no such site file",
        ),
    ],
)
def test_bad_rooms_and_files_exit_2_with_a_message(
    model: Path, capsys: pytest.CaptureFixture[str], argv: list[str], message: str
) -> None:
    assert main(["plan", str(model), *argv]) == 2
    assert message in capsys.readouterr().err


def test_a_bad_weights_file_is_refused_naming_the_field(
    model: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    weights = tmp_path / "w.toml"
    weights.write_text("[area]\nweights = [1, -2, 3]\n", encoding="utf-8")
    assert main(["plan", str(model), "--from", "C01", "--to", "C04", "--weights", str(weights)]) == 2
    assert "area.weights" in capsys.readouterr().err
    assert main(["weights", str(weights)]) == 2
    assert "area.weights" in capsys.readouterr().err


@pytest.mark.parametrize("argv", [["--now", "13/12/2026"], ["--alternatives", "0"], ["--scanned", "C01"]])
def test_bad_arguments_are_usage_errors(model: Path, argv: list[str]) -> None:
    with pytest.raises(SystemExit) as caught:
        main(["plan", str(model), "--from", "C01", "--to", "C04", *argv])
    assert caught.value.code == 2


def test_weights_defaults_prints_the_paper_file(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["weights", "--defaults"]) == 0
    out = capsys.readouterr().out
    assert out == default_weights_text()
    assert parse_weights(out) == WeightsConfig()


def test_weights_file_prints_the_complete_weights(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    weights = tmp_path / "w.toml"
    weights.write_text("[hazard]\nactive = 900\n", encoding="utf-8")
    assert main(["weights", str(weights)]) == 0
    assert capsys.readouterr().out == dump_weights(WeightsConfig(hazard_active=900.0))


def test_a_plan_to_the_first_storey_lists_its_storey_changes_in_json_and_text(
    model: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    document = run_json(capsys, str(model), "--from", "CORRIDOR OUEST", "--to", "COULOIR ETAGE")
    assert document["rooms"] == ["CORRIDOR OUEST", "CORRIDOR CENTRAL", "CORRIDOR EST", "COULOIR ETAGE"]
    (change,) = document["storey_changes"]
    assert change["kind"] == "lift" and change["step"] == 2
    assert (change["from_storey_name"], change["to_storey_name"]) == ("Rez-de-chaussée", "1er étage")
    assert change["message"] == "take the robot to 1er étage by lift Ascenseur A"
    assert document["hyperedges"][2]["kind"] == "vertical"
    ground = run_json(capsys, str(model), "--from", "CORRIDOR OUEST", "--to", "CORRIDOR EST")
    assert "storey_changes" not in ground  # a path on one storey has none
    assert main(["plan", str(model), "--from", "CORRIDOR EST", "--to", "BUREAU 201", "--alternatives", "1"]) == 0
    assert "  storey change: the robot drives to 1er étage by ramp Rampe R" in capsys.readouterr().out
