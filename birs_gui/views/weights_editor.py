"""The right panel: every weight and threshold, checked as typed, Save and Reset to defaults.

A refused box turns red with the reason under it and Save is disabled, so a value the robot
would reject never leaves the page; Save sends ``cmd/weights`` and says "saved" only on the
robot's acknowledgement. Reset fills the paper's defaults back in (Save then sends them).
"""

from __future__ import annotations

import html
from typing import Any

import ipywidgets as w

from birs_core.topology.weights import WeightsConfig
from birs_gui.state import DashboardState
from birs_gui.views import Actions
from birs_gui.weights_form import FIELDS, config_from_json, default_texts, texts_of, validate

__all__ = ["WeightEditor"]


class WeightEditor:
    """One text box per :class:`~birs_core.topology.weights.WeightsConfig` field."""

    def __init__(self, state: DashboardState, actions: Actions) -> None:
        self.state = state
        self.actions = actions
        self.boxes: dict[str, w.Text] = {}
        rows: list[w.Widget] = []
        for spec in FIELDS:
            box = w.Text(
                description=spec.path,
                description_allow_html=False,
                continuous_update=True,
                style={"description_width": "145px"},
                layout=w.Layout(width="255px"),
            )
            box.add_class("birs-weight")
            box.add_class("birs-weight-" + spec.path.replace(".", "-"))
            box.observe(self._on_typed, names=["value"])
            self.boxes[spec.name] = box
            rows.append(box)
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
            [w.HTML("<b>Weights</b>"), *rows, self.errors, w.HBox([self.save, self.reset]), self.feedback],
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
        for name, box in self.boxes.items():
            if name in result.errors:
                box.add_class("birs-weight-invalid")
            else:
                box.remove_class("birs-weight-invalid")
        self.save.disabled = result.config is None
        self.errors.value = "".join(
            f'<div class="birs-weight-error">{html.escape(message)}</div>'
            for message in result.errors.values()
        )

    def _on_weights(self, change: dict[str, Any]) -> None:
        """The robot's weights in force arrived: show them unless the supervisor is editing."""
        if change["new"] is None:
            return
        in_force = texts_of(config_from_json(change["new"]))
        previous = None if change["old"] is None else texts_of(config_from_json(change["old"]))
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
