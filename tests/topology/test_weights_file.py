"""The weights file: the shipped defaults, round trips, and bad files refused by field."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from birs_core.topology.errors import WeightsError
from birs_core.topology.weights import WeightsConfig
from birs_core.topology.weights_file import default_weights_text, dump_weights, load_weights, parse_weights


def test_the_shipped_file_is_the_paper_defaults() -> None:
    assert default_weights_text() == dump_weights(WeightsConfig())
    assert parse_weights(default_weights_text()) == WeightsConfig()


def test_every_table_has_a_comment_in_the_file() -> None:
    lines = default_weights_text().splitlines()
    for i, line in enumerate(lines):
        if line.startswith("["):
            assert lines[i - 1].startswith("# "), line


def test_a_partial_file_keeps_the_other_defaults() -> None:
    config = parse_weights("[hazard]\nactive = 1000\n[hyperedge]\nneutral = 5\n")
    assert config == dataclasses.replace(WeightsConfig(), hazard_active=1000.0, hyperedge_neutral=5.0)
    assert parse_weights("") == WeightsConfig()


@st.composite
def configs(draw: st.DrawFn) -> WeightsConfig:
    """Any valid configuration: thresholds increasing, one weight per band."""
    value = st.floats(0, 1e9)
    thresholds = tuple(sorted(draw(st.lists(st.floats(0, 1e5), min_size=1, max_size=4, unique=True))))
    weights = tuple(draw(st.lists(value, min_size=len(thresholds) + 1, max_size=len(thresholds) + 1)))
    return WeightsConfig(
        material_glass=draw(value),
        area_thresholds_m2=thresholds,
        area_weights=weights,
        hazard_active=draw(value),
        hyperedge_pull=draw(st.floats(0, 1e-300)),
        warning_max_path_weight=draw(st.floats(0, 1e12)),
    )


@settings(max_examples=50, deadline=None)
@given(configs())
def test_dump_then_parse_gives_the_same_config(config: WeightsConfig) -> None:
    assert parse_weights(dump_weights(config)) == config


@pytest.mark.parametrize(
    ("text", "field", "message"),
    [
        ("[hazzard]\nactive = 1\n", "hazzard", "unknown table"),
        ("[hazard]\nactiv = 1\n", "hazard.activ", "unknown field"),
        ('[hazard]\nactive = "high"\n', "hazard.active", "expected a number"),
        ("[hazard]\nactive = true\n", "hazard.active", "expected a number"),
        ("[hazard]\nactive = -500\n", "hazard.active", ">= 0"),
        ("[hazard]\nactive = inf\n", "hazard.active", "finite"),
        ("[hazard]\nactive = nan\n", "hazard.active", "finite"),
        ("[area]\nthresholds_m2 = 50\n", "area.thresholds_m2", "array"),
        ("[area]\nthresholds_m2 = [100, 50]\n", "area.thresholds_m2", "increasing"),
        ("[scan]\nweights = [1, 2]\n", "scan.weights", "needs 3 values"),
        ("hazard = 3\n", "hazard", "must be a table"),
        ("[hazard\n", "", "not valid TOML"),
    ],
)
def test_a_bad_file_is_refused_with_a_message_naming_the_field(text: str, field: str, message: str) -> None:
    with pytest.raises(WeightsError, match=message) as caught:
        parse_weights(text, "site.toml")
    assert caught.value.field == field
    assert str(caught.value).startswith("site.toml: ")
    assert field in str(caught.value)


def test_load_weights_reads_a_file_and_names_it_in_errors(tmp_path: Path) -> None:
    good = tmp_path / "w.toml"
    good.write_text("[material]\nglass = 20\n", encoding="utf-8")
    assert load_weights(good).material_glass == 20.0
    with pytest.raises(WeightsError, match="cannot read"):
        load_weights(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_bytes(b"\xff\xfe")
    with pytest.raises(WeightsError, match="UTF-8"):
        load_weights(bad)
