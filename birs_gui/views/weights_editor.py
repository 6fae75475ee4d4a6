"""The right panel: every weight and threshold, checked as typed, Save and Reset to defaults.

A refused box turns red with the reason right under it, every refused box at once (beside Save
only how many wait), and Save is disabled, so a value the robot would reject never leaves the page; Save sends ``cmd/weights`` and says "saved" only on the
robot's acknowledgement, and only while the boxes hold the weights the robot has in force (an
edit, or Reset, takes "saved" away). Reset fills the paper's defaults back in (Save then sends
them).
"""

from __future__ import annotations

import html
from typing import Any

import ipywidgets as w

from birs_core.protocol.errors import WeightsError
from birs_core.protocol.weights import WeightsConfig, config_from_tables
from birs_gui.state import DashboardState
from birs_gui.views import Actions
from birs_gui.weights_form import FIELDS, default_texts, parse_value, texts_of, validate
from birs_gui.words import band_names, plain

__all__ = ["WeightEditor"]


class WeightEditor:
    """One text box per :class:`~birs_core.protocol.weights.WeightsConfig` field."""

    def __init__(self, state: DashboardState, actions: Actions) -> None:
        self.state = state
        self.actions = actions
        self.boxes: dict[str, w.Text] = {}
        self.bands: dict[str, w.HTML] = {}  # band weights: what each value of the list is for
        self.reasons: dict[str, w.HTML] = {}  # under each box: why it is refused, or nothing
        rows: list[w.Widget] = []
        for spec in FIELDS:
            words = spec.words
            label = w.HTML(
                f'<span class="birs-weight-label" title="{html.escape(words.help)}">{html.escape(words.label)}</span>'
                f' <span class="birs-weight-unit">[{html.escape(words.unit)}]</span>'
            )
            box = w.Text(continuous_update=True, layout=w.Layout(width="250px"), tooltip=words.help)
            box.add_class("birs-weight")
            box.add_class("birs-weight-" + spec.path.replace(".", "-"))
            box.observe(self._on_typed, names=["value"])
            self.boxes[spec.name] = box
            help_line = w.HTML(f'<div class="birs-weight-help">{html.escape(words.help)}</div>')
            reason = w.HTML()
            reason.add_class("birs-weight-reason")
            reason.add_class("birs-weight-reason-" + spec.path.replace(".", "-"))
            self.reasons[spec.name] = reason
            parts: list[w.Widget] = [label, box, reason]
            if spec.name in ("area_weights", "scan_weights"):
                self.bands[spec.name] = w.HTML()
                self.bands[spec.name].add_class("birs-weight-bands")
                parts.append(self.bands[spec.name])
            parts.append(help_line)
            row = w.VBox(parts, layout=w.Layout(margin="0 0 4px 0"))
            row.add_class("birs-weight-row")
            rows.append(row)
        self.expert = w.Checkbox(description="show file keys (expert)", value=False, indent=False)
        self.expert.add_class("birs-weights-expert")
        self.keys = w.HTML(
            "<div class='birs-weight-keys'>"
            + "".join(
                f"<div>{html.escape(spec.words.label)}: <code>{spec.path}</code></div>" for spec in FIELDS
            )
            + "</div>"
        )
        self.keys.layout.display = "none"
        self.expert.observe(
            lambda c: setattr(self.keys.layout, "display", None if c["new"] else "none"), names=["value"]
        )
        self.errors = w.HTML()
        self.errors.add_class("birs-weight-errors")
        self.save = w.Button(
            description="Save", icon="save", button_style="primary", layout=w.Layout(width="90px")
        )
        self.save.add_class("birs-weights-save")
        self.reset = w.Button(description="Reset to defaults", icon="undo", layout=w.Layout(width="auto"))
        self.reset.add_class("birs-weights-reset")
        self.feedback = w.HTML()
        self.feedback.add_class("birs-weights-state")
        self.widget = w.VBox(
            [
                w.HTML(
                    "<b>How the route is chosen</b><div class='birs-weight-help'>Each room and door costs "
                    "points; the robot takes the route of least total cost.</div>"
                ),
                *rows,
                self.errors,
                w.HBox([self.save, self.reset]),
                self.feedback,
                self.expert,
                self.keys,
            ],
            layout=w.Layout(width="270px", min_width="270px"),
        )
        self.widget.add_class("birs-right")
        self.save.on_click(lambda _: self.on_save())
        self.reset.on_click(lambda _: self.fill(default_texts()))
        state.observe(self._on_weights, names=["weights"])
        state.observe(self._on_feedback, names=["weights_state"])
        self.fill(default_texts())

    def fill(self, texts: dict[str, str]) -> None:
        """Put these texts in the boxes and check them."""
        for name, text in texts.items():
            self.boxes[name].value = text
        self._on_typed()

    def texts(self) -> dict[str, str]:
        """Every box's text by field name."""
        return {name: box.value for name, box in self.boxes.items()}

    def config(self) -> WeightsConfig | None:
        """The boxes as a config, or None while any is refused."""
        return validate(self.texts()).config

    def _on_typed(self, _: object = None) -> None:
        result = validate(self.texts())
        for spec in FIELDS:
            box, message = self.boxes[spec.name], result.errors.get(spec.name)
            if message is not None:
                box.add_class("birs-weight-invalid")
            else:
                box.remove_class("birs-weight-invalid")
            self.reasons[spec.name].value = "" if message is None else _reason_html(message, spec.path)
        self.save.disabled = result.config is None
        if self.state.weights_state == "saved" and result.config != self._in_force():
            self.state.weights_state = ""  # "saved" spoke of other values than the boxes hold now
        refused = len(result.errors)
        self.errors.value = (
            f'<div class="birs-weight-error">Save waits for {refused} value{"s" if refused != 1 else ""} '
            "in red: each says why under its box</div>"
            if refused
            else ""
        )
        for name, bands in self.bands.items():
            thresholds_name = "area_thresholds_m2" if name == "area_weights" else "scan_thresholds_days"
            bands.value = _bands_html(name, self.boxes[thresholds_name].value, self.boxes[name].value)

    def _in_force(self) -> WeightsConfig | None:
        """The weights the robot has in force, once it has said."""
        if self.state.weights is None:
            return None
        try:
            return config_from_tables(self.state.weights)
        except WeightsError:
            return None

    def _on_weights(self, change: dict[str, Any]) -> None:
        """The robot's weights in force arrived: show them unless the supervisor is editing."""
        if change["new"] is None:
            return
        in_force = texts_of(config_from_tables(change["new"]))
        previous = None if change["old"] is None else texts_of(config_from_tables(change["old"]))
        if previous is None or self.texts() == previous:
            self.fill(in_force)

    def _on_feedback(self, change: dict[str, Any]) -> None:
        text = change["new"]
        css = "saved" if text == "saved" else "pending" if text.startswith("saving") else "error"
        self.feedback.value = f'<span class="birs-weights-{css}">{html.escape(text)}</span>' if text else ""

    def on_save(self) -> None:
        """Send the weights to the robot (only ever a valid set: Save is disabled otherwise)."""
        config = self.config()
        if config is not None:
            self.actions.save_weights(config)


def _reason_html(message: str, path: str) -> str:
    """A codec error in words, shown under the box of ``path``: without that box's name in front.

    >>> _reason_html("scan.weights: needs 3 values, one per band of scan.thresholds_days, got 2", "scan.weights")
    '<div class="birs-weight-error">needs 3 values, one per band of “Scan age limits”, got 2</div>'
    """
    return f'<div class="birs-weight-error">{html.escape(plain(message.removeprefix(f"{path}: ")))}</div>'


def _bands_html(name: str, thresholds_text: str, weights_text: str) -> str:
    """Each band of a band-weights box in words with the value typed for it ("Not scanned for
    1–2 weeks: 6"), or nothing while either box does not parse."""
    specs = {spec.name: spec for spec in FIELDS}
    thresholds_name = "area_thresholds_m2" if name == "area_weights" else "scan_thresholds_days"
    try:
        thresholds = parse_value(thresholds_text, specs[thresholds_name])
        weights = parse_value(weights_text, specs[name])
    except WeightsError:
        return ""
    assert isinstance(thresholds, tuple) and isinstance(weights, tuple)
    names = band_names(name, thresholds)
    items = [f"<li>{html.escape(n)}: <b>{v:g}</b></li>" for n, v in zip(names, weights, strict=False)]
    return f"<ul class='birs-weight-band-list'>{''.join(items)}</ul>"
