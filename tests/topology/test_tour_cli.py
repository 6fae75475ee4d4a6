"""``birs tour`` end to end on a copy of the sample building (it tests ``birs_core/cli/tour.py``).

The order is checked against brute force over ``birs plan --json`` between every pair of rooms,
so the command is held to the planner the supervisor already knows.
"""

from __future__ import annotations

import itertools
import json
import shutil
import subprocess
import sys
from pathlib import Path

import ifcopenshell
import pytest

from birs_core.bim.sample import default_sample_path
from birs_core.cli import main
from birs_core.topology.tours import TourJson
from tests.bim.tiny_ifc import tiny_model

NOW = "2026-12-13"


@pytest.fixture
def model(tmp_path: Path) -> Path:
    """A private copy of the sample, so that no other test's site file beside it leaks in."""
    return Path(shutil.copy(default_sample_path(), tmp_path / "sample.ifc"))


def tour_json(capsys: pytest.CaptureFixture[str], *argv: str) -> TourJson:
    assert main(["tour", *argv, "--json", "--now", NOW]) == 0
    document: TourJson = json.loads(capsys.readouterr().out)
    return document


def plan_weight(capsys: pytest.CaptureFixture[str], model: Path, a: str, b: str, *extra: str) -> float:
    argv = ["plan", str(model), "--from", a, "--to", b, "--alternatives", "1", "--json", "--now", NOW, *extra]
    assert main(argv) == 0
    weight: float = json.loads(capsys.readouterr().out)["total_weight"]
    return weight


def refused(capsys: pytest.CaptureFixture[str], *argv: str) -> str:
    """The one error line of a refused ``birs tour``; argparse's refusals exit 2 as well."""
    try:
        code = main(["tour", *argv])
    except SystemExit as exc:
        code = int(exc.code or 0)
    assert code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err, "no error message"
    assert err[-1].startswith(("birs: error: ", "birs tour: error: "))
    assert "Traceback" not in "\n".join(err)
    return err[-1]


def test_the_order_printed_as_json_is_the_lightest_of_every_order(
    model: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    start, rooms, hazard = (
        "CORRIDOR OUEST",
        ["ARCHIVES 105", "SALLE 103", "BUREAU 101", "ATELIER 107"],
        "BUREAU 104",
    )
    document = tour_json(capsys, str(model), "--from", start, "--rooms", *rooms, "--hazard", hazard)
    stops = [start, *rooms]
    # W(a → b) from birs plan; a room's own W_V is the weight of the path from it to itself
    w = {(a, b): plan_weight(capsys, model, a, b, "--hazard", hazard) for a in stops for b in stops}

    def round_weight(order: tuple[str, ...]) -> float:
        path = [start, *order]
        return w[start, start] + sum(w[a, b] - w[a, a] for a, b in itertools.pairwise(path))

    assert sorted(document["order"]) == sorted(rooms)
    assert document["total_weight"] == min(round_weight(order) for order in itertools.permutations(rooms))
    assert document["total_weight"] == round_weight(tuple(document["order"]))
    legs = [(leg["rooms"][0], leg["rooms"][-1]) for leg in document["legs"]]
    assert legs == list(itertools.pairwise([start, *document["order"]]))
    assert [leg["total_weight"] for leg in document["legs"]] == [w[a, b] for a, b in legs]
    assert document["method"] == "exact"
    assert document["warning"]["active"]
    assert "BUREAU 104" in document["warning"]["rooms"]


def test_the_text_shows_the_order_each_leg_and_the_total(
    model: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = [
        "tour",
        str(model),
        "--from",
        "corridor ouest",
        "--rooms",
        "salle 103",
        "BUREAU 101",
        "--now",
        NOW,
    ]
    assert main(argv) == 0
    out = capsys.readouterr().out
    lines = out.splitlines()
    # D-103 swings into the corridor: pulled on the way into SALLE 103, pushed on the way out,
    # and D-101 the other way round, so SALLE 103 comes first
    assert lines[0] == "scan round of 2 rooms (exact): CORRIDOR OUEST → SALLE 103 → BUREAU 101"
    assert lines[1].startswith("leg 1 of 2: CORRIDOR OUEST → SALLE 103, cost ")
    assert "  path 1: CORRIDOR OUEST → CORRIDOR CENTRAL → SALLE 103" in lines
    assert any(line.startswith("leg 2 of 2: SALLE 103 → BUREAU 101, cost ") for line in lines)
    assert "    through: door D-103 (push); door D-101 (push)" in lines
    assert lines[-1].startswith("total cost ")
    assert "WARNING" not in out


def test_a_round_that_returns_ends_in_the_start_room(model: Path, capsys: pytest.CaptureFixture[str]) -> None:
    document = tour_json(capsys, str(model), "--from", "C01", "--rooms", "103", "101", "--return")
    assert len(document["legs"]) == 3
    assert document["legs"][-1]["rooms"][-1] == "CORRIDOR OUEST"


def test_stale_days_picks_the_rooms_not_scanned_for_that_long_or_never(
    model: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # the sample dates SALLE DE REUNION 106 2026-12-01: 12 days old on the 13th
    everything = tour_json(capsys, str(model), "--from", "CORRIDOR OUEST", "--stale-days", "12")
    assert len(everything["order"]) == 11  # every room of the start's storey, as the robot's round
    assert not {"COULOIR ETAGE", "BUREAU 201"} & set(everything["order"])  # upstairs: not this round
    assert everything["here"] and everything["order"][0] == "CORRIDOR OUEST"  # the start scanned first
    assert "SALLE DE REUNION 106" in everything["order"]
    recent = tour_json(
        capsys, str(model), "--from", "CORRIDOR OUEST", "--stale-days", "13",
        "--scanned", "BUREAU 101=2026-12-10", "CORRIDOR EST=2026-11-30",
    )  # fmt: skip
    assert "SALLE DE REUNION 106" not in recent["order"]
    assert "BUREAU 101" not in recent["order"]
    assert "CORRIDOR EST" in recent["order"]
    assert len(recent["order"]) == 9


def test_a_room_scanned_after_the_reference_date_is_not_stale(
    model: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    document = tour_json(
        capsys,
        str(model),
        "--from",
        "CORRIDOR OUEST",
        "--stale-days",
        "1",
        "--scanned",
        "SALLE 103=2026-12-20",
    )
    assert "SALLE 103" not in document["order"]
    assert "BUREAU 101" in document["order"]


def test_stale_days_reads_the_site_file(
    model: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from birs_core.bim.load import load_building

    ids = {s.display_name: s.global_id for s in load_building(model).spaces}
    site = {
        "v": 1,
        "spaces": {gid: {"last_scan_date": "2026-12-12"} for name, gid in ids.items() if name != "SALLE 103"},
    }
    (tmp_path / "sample.site.json").write_text(json.dumps(site), encoding="utf-8")
    document = tour_json(capsys, str(model), "--from", "CORRIDOR OUEST", "--stale-days", "7")
    assert document["order"] == ["SALLE 103"]


def test_unknown_and_ambiguous_rooms_are_refused_in_one_line(
    model: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert "no room 'SALLE 999'" in refused(capsys, str(model), "--from", "C01", "--rooms", "SALLE 999")
    assert "no room 'nowhere'" in refused(capsys, str(model), "--from", "nowhere", "--rooms", "C02")
    twin = tmp_path / "twin.ifc"
    ifc = ifcopenshell.open(str(model))
    space = next(s for s in ifc.by_type("IfcSpace") if s.LongName == "BUREAU 104")
    space.LongName = "BUREAU 101"
    ifc.write(str(twin))
    line = refused(capsys, str(twin), "--from", "C01", "--rooms", "bureau 101")
    assert "ambiguous" in line


@pytest.mark.parametrize("days", ["0", "-3", "two", "1.5"])
def test_a_bad_number_of_days_is_refused(model: Path, capsys: pytest.CaptureFixture[str], days: str) -> None:
    assert "--stale-days" in refused(capsys, str(model), "--from", "C01", "--stale-days", days)


def test_a_round_of_the_start_alone_scans_it_where_it_stands(model: Path, capsys: pytest.CaptureFixture[str]) -> None:
    document = tour_json(capsys, str(model), "--from", "C01", "--rooms", "CORRIDOR OUEST")
    assert document["here"] and document["order"] == ["CORRIDOR OUEST"]
    assert [leg["rooms"] for leg in document["legs"]] == [["CORRIDOR OUEST"]]


def test_an_empty_set_of_rooms_is_refused(model: Path, capsys: pytest.CaptureFixture[str]) -> None:
    line = refused(
        capsys, str(model), "--from", "C01", "--stale-days", "30", "--now", NOW,
        "--scanned", *(f"{r}=2026-12-12" for r in ("C01", "C02", "C03", "C04", "101", "102", "103", "104", "105", "106", "107", "C11", "201")),
    )  # fmt: skip
    assert "storey has gone 30 days without a scan" in line
    assert "expected at least one argument" in refused(capsys, str(model), "--from", "C01", "--rooms")


def test_rooms_and_stale_days_together_are_refused(model: Path, capsys: pytest.CaptureFixture[str]) -> None:
    line = refused(capsys, str(model), "--from", "C01", "--rooms", "C02", "--stale-days", "3")
    assert "not allowed with" in line


def test_rooms_cut_off_from_the_start_are_named(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    islands = tmp_path / "islands.ifc"
    tiny_model(space_bodies=(True, True, True)).write(str(islands))  # three rooms, no doors
    assert "none of the rooms can be reached from S0" in refused(
        capsys, str(islands), "--from", "S0", "--rooms", "S1", "S2"
    )


def test_the_console_script_prints_the_round(model: Path) -> None:
    done = subprocess.run(
        [sys.executable, "-m", "birs_core", "tour", str(model), "--from", "C01", "--rooms", "105", "--json"],
        capture_output=True,
        text=True,
        check=False,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["order"] == ["ARCHIVES 105"]


def test_a_round_weighs_with_the_weights_the_robot_saved_beside_the_site_file(
    model: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """The dashboard's weights (saved by ``cmd/weights`` as ``<site stem>.weights.toml``) are the CLI's too."""
    from birs_core.topology.weights import WeightsConfig
    from birs_core.topology.weights_file import dump_weights

    argv = (str(model), "--from", "CORRIDOR OUEST", "--rooms", "CORRIDOR EST", "--hazard", "CORRIDOR CENTRAL")
    paper = tour_json(capsys, *argv)
    (tmp_path / "sample.weights.toml").write_text(dump_weights(WeightsConfig(hazard_active=0.0)), encoding="utf-8")
    saved = tour_json(capsys, *argv)
    assert "CORRIDOR CENTRAL" not in paper["legs"][0]["rooms"]  # the paper's 500 for the hazard: round it
    assert "CORRIDOR CENTRAL" in saved["legs"][0]["rooms"] and saved["total_weight"] < paper["total_weight"]
    given = tour_json(capsys, *argv, "--weights", str(tmp_path / "sample.weights.toml"))
    assert given["total_weight"] == saved["total_weight"]
    weight = plan_weight(capsys, model, "CORRIDOR OUEST", "CORRIDOR EST", "--hazard", "CORRIDOR CENTRAL")
    assert weight == saved["total_weight"]  # birs plan reads the same file


def test_a_round_with_a_room_on_another_storey_is_refused_as_the_robot_refuses_it(
    model: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    line = refused(capsys, str(model), "--from", "CORRIDOR OUEST", "--rooms", "BUREAU 101", "BUREAU 201")
    assert "BUREAU 201 not on the storey of CORRIDOR OUEST: a round drives one storey" in line
