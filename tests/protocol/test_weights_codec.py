"""The one weights codec: the weights file, ``cmd/weights`` and the editor read weights alike, bounded."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from birs_core.cli import main
from birs_core.protocol import messages as msg
from birs_core.protocol.errors import MessageError, WeightsError
from birs_core.protocol.weights import (
    MAX_WEIGHT,
    SUMMED,
    TABLES,
    WeightsConfig,
    config_from_tables,
    weights_json,
)
from birs_core.topology.weights_file import parse_weights


def test_every_cost_is_bounded_and_only_thresholds_and_the_warning_level_are_not() -> None:
    unbounded = {
        name for keys in [[f"{t}_{k}" for k in ks] for t, ks in TABLES.items()] for name in keys
    } - SUMMED
    assert unbounded == {"area_thresholds_m2", "scan_thresholds_days", "warning_max_path_weight"}
    assert WeightsConfig(warning_max_path_weight=1e12).warning_max_path_weight == 1e12


def test_the_tables_are_the_weights_files_and_the_schemas() -> None:
    schema = msg.schema("weights")["properties"]
    assert {t: tuple(body["properties"]) for t, body in schema.items()} == TABLES


@pytest.mark.parametrize(
    ("document", "field"),
    [
        ({"material": {"glass": 1e308}}, "material.glass"),
        ({"area": {"weights": [1.0, 2.0, 1e10]}}, "area.weights"),
        ({"scan": {"never": 2e9}}, "scan.never"),
        ({"hyperedge": {"pull": 1e300}}, "hyperedge.pull"),
    ],
)
def test_a_weight_too_large_to_add_up_is_refused_everywhere_and_says_why(
    document: dict[str, dict[str, object]], field: str
) -> None:
    with pytest.raises(WeightsError) as caught:
        config_from_tables(document)
    assert caught.value.field == field
    assert f"at most {MAX_WEIGHT:g}" in str(caught.value)
    assert "overflow" in str(caught.value)
    with pytest.raises(MessageError) as wire:
        msg.weights_config(document)  # type: ignore[arg-type]
    assert wire.value.field == f"weights.{field}"
    table, _, key = field.partition(".")
    value = document[table][key]
    text = f"[{table}]\n{key} = {value!r}\n".replace("(", "[").replace(")", "]")
    with pytest.raises(WeightsError) as from_file:
        parse_weights(text, "site.toml")
    assert str(from_file.value) == f"site.toml: {caught.value}"


def test_the_largest_weights_still_add_up_over_a_million_rooms() -> None:
    config = WeightsConfig(
        material_glass=MAX_WEIGHT, area_weights=(MAX_WEIGHT,) * 3, hazard_active=MAX_WEIGHT
    )
    per_room = config.material_glass + max(config.area_weights) + config.hazard_active + MAX_WEIGHT
    total = per_room * 1e6
    assert total < sys.float_info.max / 1e100
    assert total + 1.0 != total  # still exact to the point


def test_an_integer_beyond_floats_range_is_refused_naming_the_field() -> None:
    with pytest.raises(WeightsError) as caught:
        parse_weights("[hazard]\nactive = " + "9" * 400 + "\n")
    assert caught.value.field == "hazard.active"


def test_codec_round_trips_every_field() -> None:
    config = WeightsConfig(
        hazard_active=900.0, scan_thresholds_days=(3.0, 9.0, 30.0), scan_weights=(4.0, 3.0, 2.0, 1.0)
    )
    assert config_from_tables(weights_json(config)) == config
    assert (
        parse_weights(
            "".join(
                f"[{t}]\n" + "".join(f"{k} = {v}\n" for k, v in body.items())
                for t, body in weights_json(config).items()
            )
        )
        == config
    )


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("[material]\nglass = 1e308\n", "material.glass: 1e+308 is too large"),
        ("[hazard]\nactive = " + "1" * 5000 + "\n", "not a usable weights file"),
    ],
)
def test_birs_weights_refuses_a_hostile_file_in_one_line_with_exit_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], text: str, words: str
) -> None:
    path = tmp_path / "w.toml"
    path.write_text(text, encoding="utf-8")
    assert main(["weights", str(path)]) == 2
    err = capsys.readouterr().err
    assert words in err
    assert err.count("\n") == 1
    assert len(err) < 300


def test_the_5000_digit_weights_file_gives_no_traceback_from_the_console_script(tmp_path: Path) -> None:
    path = tmp_path / "w.toml"
    path.write_text("[hazard]\nactive = " + "7" * 5000 + "\n", encoding="utf-8")
    done = subprocess.run(
        [sys.executable, "-m", "birs_core", "weights", str(path)], capture_output=True, text=True, check=False
    )
    assert done.returncode == 2
    assert "Traceback" not in done.stderr
    assert done.stderr.count("\n") == 1
