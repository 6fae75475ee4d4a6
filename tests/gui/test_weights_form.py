"""The weight editor's logic: every field of the weights file, as text and as the protocol's JSON."""

from __future__ import annotations

import dataclasses

import pytest

from birs_core.protocol import messages
from birs_core.protocol.weights import MAX_WEIGHT, WeightsConfig, config_from_tables, weights_json
from birs_core.topology.weights_file import parse_weights
from birs_gui.weights_form import FIELDS, default_texts, parse_value, texts_of, validate
from birs_gui.words import WEIGHTS, plain


def test_the_editor_has_a_box_for_every_weight_and_threshold() -> None:
    assert [spec.name for spec in FIELDS] == [f.name for f in dataclasses.fields(WeightsConfig)]
    schema = messages.schema("weights")["properties"]
    assert {spec.path for spec in FIELDS} == {
        f"{t}.{k}" for t, body in schema.items() for k in body["properties"]
    }


def test_the_defaults_are_the_papers() -> None:
    assert validate(default_texts()).config == WeightsConfig()
    assert default_texts()["area_weights"] == "2, 8, 12"
    assert default_texts()["hazard_active"] == "500"


@pytest.mark.parametrize(
    "config",
    [
        WeightsConfig(),
        WeightsConfig(material_glass=0.5, hazard_active=1e4),
        WeightsConfig(area_thresholds_m2=(10.0, 20.0, 30.0), area_weights=(1.0, 2.0, 3.0, 4.0)),
    ],
)
def test_text_and_json_round_trip(config: WeightsConfig) -> None:
    assert validate(texts_of(config)).config == config
    document = weights_json(config)
    assert config_from_tables(document) == config
    messages.check({"v": 1, "weights": document}, messages.WeightsReply)


def test_the_json_matches_the_weights_file() -> None:
    text = "[scan]\nthresholds_days = [3.0, 9.0]\nweights = [1.0, 2.0, 3.0]\n[hazard]\nactive = 42.0\n"
    config = parse_weights(text)
    document = weights_json(config)
    assert document["scan"] == {"thresholds_days": [3.0, 9.0], "weights": [1.0, 2.0, 3.0], "never": 0.0}
    assert document["hazard"] == {"active": 42.0}


@pytest.mark.parametrize(
    ("name", "text", "message"),
    [
        ("material_glass", "inf", "material.glass: inf is not a finite number >= 0"),
        ("material_glass", "1, 2", "material.glass: '1, 2' is not a number"),
        ("area_weights", "", "area.weights: needs at least one number"),
        ("area_weights", "1, x, 3", "area.weights: 'x' is not a number"),
        ("scan_thresholds_days", "7, 7", "scan.thresholds_days: thresholds must be strictly increasing"),
        ("material_glass", "1e308", "material.glass: 1e+308 is too large: every value must be at most 1e+09"),
        (
            "scan_weights",
            "10, 6",
            "scan.weights: needs 3 values, one per band of scan.thresholds_days, got 2",
        ),
    ],
)
def test_a_refused_box_names_its_field(name: str, text: str, message: str) -> None:
    result = validate({**default_texts(), name: text})
    assert result.config is None
    assert list(result.errors) == [name]
    assert result.errors[name].startswith(message)


def test_a_list_box_takes_spaces_and_integers() -> None:
    spec = next(s for s in FIELDS if s.name == "area_thresholds_m2")
    assert parse_value(" 40 ,90 ", spec) == (40.0, 90.0)


def test_every_box_has_a_label_a_unit_and_help_in_words() -> None:
    assert set(WEIGHTS) == {spec.name for spec in FIELDS}
    for spec in FIELDS:
        assert spec.words.label and spec.words.unit and spec.words.help
        assert "." not in spec.words.label and "_" not in spec.words.label


def test_a_refused_box_is_explained_in_words() -> None:
    result = validate({**default_texts(), "scan_weights": "10, 6"})
    assert plain(result.errors["scan_weights"]).startswith(
        "“Cost by time since the last scan”: needs 3 values"
    )


def test_the_largest_weight_the_form_takes_is_the_codecs() -> None:
    assert validate({"hazard_active": f"{MAX_WEIGHT:g}"}).config == WeightsConfig(hazard_active=MAX_WEIGHT)
    assert validate({"hazard_active": f"{MAX_WEIGHT * 10:g}"}).config is None
