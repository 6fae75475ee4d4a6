"""The whole dashboard: the state, the Zenoh client and the panels, laid out as the paper's GUI.

:func:`dashboard` is what ``notebooks/dashboard.ipynb`` shows: ``App.from_env()``, which reads
the robot's endpoint from the environment (``birs dashboard`` and ``birs demo`` set it), opens
the Zenoh session and builds the widgets, or in plain words what stopped it (Voila shows no
traceback); ``App(state, actions)`` builds the same page around any :class:`Actions`
(the tests pass a recorder and write the state themselves).
"""

from __future__ import annotations

import contextlib
import html
from pathlib import Path

import ipywidgets as w
from IPython import get_ipython

from birs_gui.client import RobotClient
from birs_gui.config import DashboardConfig
from birs_gui.errors import DashboardConfigError, GuiError
from birs_gui.geometry import MapStyle
from birs_gui.guard import log_to_file, report_widget_errors
from birs_gui.state import DashboardState
from birs_gui.views import Actions
from birs_gui.views.attributes import AttributePanel
from birs_gui.views.header import Header
from birs_gui.views.lift import LiftActions, LiftPanel
from birs_gui.views.map_view import MapView
from birs_gui.views.missions import MissionsPanel
from birs_gui.views.status import StatusLine
from birs_gui.views.summary import PathSummary
from birs_gui.views.weights_editor import WeightEditor

__all__ = ["CSS", "App", "dashboard"]

CSS = """
<style>
.birs-app { font-family: sans-serif; }
.birs-weight-invalid input { border: 2px solid #d62728 !important; background: #fde2e1 !important; }
.birs-weight-error { color: #d62728; font-size: 12px; }
.birs-glass { color: #0b6fa4; font-weight: bold; background: #dff1fb; }
.birs-hazard-on { color: #d62728; font-weight: bold; }
.birs-scan-stale { color: #c26a00; }
.birs-room-table th { text-align: left; padding-right: 6px; vertical-align: top; }
.birs-walls { margin: 0; padding-left: 14px; }
.birs-room-label { font-size: 11px; font-weight: bold; text-align: center; color: #1b2a49;
  text-shadow: 0 0 3px #fff, 0 0 3px #fff; white-space: normal; line-height: 13px; max-height: 26px;
  overflow: hidden; overflow-wrap: anywhere; pointer-events: auto; cursor: pointer; }
.birs-room-label-small { color: #6b7a99; }
.birs-room-hazard { color: #b00000; }
.birs-room-stale { color: #8a4b00; }
.leaflet-div-icon { background: transparent; border: none; pointer-events: none !important; }
.birs-destination-hint { font-size: 13px; margin: 0 8px 0 90px; }
.birs-destination-none, .birs-destination-ambiguous, .birs-needs-robot { color: #b00000; font-weight: bold; }
.birs-weight-label { font-size: 13px; font-weight: bold; }
.birs-weight-unit, .birs-weight-help { font-size: 11px; color: #555; }
.birs-weight-band-list { margin: 0; padding-left: 16px; font-size: 11px; color: #333; }
.birs-weight-keys { font-size: 11px; color: #555; }
.birs-legend { font-size: 12px; }
.birs-legend-item { margin-right: 10px; white-space: nowrap; }
.birs-legend-item span { display: inline-block; width: 10px; height: 10px; margin-right: 3px; }
.birs-connection-offline { color: #fff; background: #d62728; padding: 2px 6px; border-radius: 3px; }
.birs-connection-online { color: #fff; background: #2ca02c; padding: 2px 6px; border-radius: 3px; }
.birs-state { font-weight: bold; }
.birs-message-list { margin: 0; font-size: 12px; color: #444; }
.birs-site-saved, .birs-weights-saved { color: #2ca02c; font-weight: bold; }
.birs-site-error, .birs-weights-error { color: #d62728; }
.birs-map { background: #ffffff; }
.birs-lift { align-items: center; background: #fff4d6; padding: 4px 8px; }
.birs-lift-text { font-weight: bold; margin-right: 8px; }
.birs-path-chosen { background: #eef5fb; }
.birs-plan-stale, .birs-plan-note { color: #8a4b00; font-weight: bold; font-size: 13px; }
.birs-path-drives { color: #1f77b4; font-size: 12px; }
.birs-tour-current { font-weight: bold; }
.birs-tour-note { font-size: 13px; color: #8a4b00; }
.birs-tour-mark { width: 22px; height: 22px; border-radius: 11px; background: #2ca02c; color: #fff;
  font-weight: bold; text-align: center; line-height: 22px; font-size: 13px; }
.birs-mission-list { margin: 0; padding-left: 18px; font-size: 12px; }
</style>
"""


class App:
    """Header on top; attributes, map and weight editor side by side; summary and status below."""

    def __init__(
        self,
        state: DashboardState,
        actions: Actions,
        style: MapStyle | None = None,
        client: RobotClient | None = None,
    ) -> None:
        self.state = state
        self.client = client
        style = style or MapStyle()
        self.header = Header(state, actions)
        self.attributes = AttributePanel(state, actions)
        self.map = MapView(state, style)
        self.weights = WeightEditor(state, actions)
        self.summary = PathSummary(state, actions, (style.path, *style.alternatives))
        self.status = StatusLine(state)
        # missions across storeys: the Robot is on <storey> button, when the actions can send it
        self.lift = LiftPanel(state, actions) if isinstance(actions, LiftActions) else None
        lift = [] if self.lift is None else [self.lift.widget]
        self.missions = MissionsPanel(state, actions)
        centre = w.VBox(
            [self.map.widget, *lift, self.summary.widget, self.status.widget, self.missions.widget],
            layout=w.Layout(flex="1 1 auto", min_width="440px"),
        )
        body = w.HBox(
            [self.attributes.widget, centre, self.weights.widget],
            layout=w.Layout(align_items="flex-start", width="100%"),
        )
        self.widget = w.VBox([w.HTML(CSS), self.header.widget, body], layout=w.Layout(width="100%"))
        self.widget.add_class("birs-app")

    @classmethod
    def from_env(cls, config: DashboardConfig | None = None) -> App:
        """Read the settings from the environment, open the Zenoh session and build the page."""
        config = config or DashboardConfig.from_env()
        if config.log is not None:
            try:
                log_to_file(config.log)
            except OSError as exc:
                raise DashboardConfigError(
                    f"{config.log}: cannot write the dashboard's log: {exc.strerror or exc}"
                ) from exc
        state = DashboardState(messages_kept=config.messages_kept)
        if config.robot_id is not None:
            state.robot_id = config.robot_id
        client = RobotClient.open(state, config)
        return cls(state, client, client=client)

    def close(self) -> None:
        """Close the Zenoh session (the kernel's shutdown does it too)."""
        if self.client is not None:
            self.client.close()


def tell_when_ready(state: DashboardState, ready_file: Path | None) -> None:
    """Touch ``ready_file`` once ``state`` holds the robot's building and a map: the page is drawn.

    Voila renders the notebook in a pre-heated kernel before anyone asks for it; ``birs demo``
    prints its URL only once that render has the map (``BIRS_PAGE_READY_FILE``), so the first page
    opened shows the building at once instead of Voila's "Executing 1 of 1".
    """
    if ready_file is None:
        return

    def check(_: object = None) -> None:
        if state.building is None or not state.maps:
            return
        state.unobserve(check, names=["building", "maps"])
        with contextlib.suppress(OSError):  # only a signal to the launcher: never the page's concern
            ready_file.touch()

    state.observe(check, names=["building", "maps"])
    check()


_OPEN: list[App] = []
"""The dashboards this kernel shows: they live as long as the kernel (one page, one kernel)."""


def dashboard(config: DashboardConfig | None = None) -> w.Widget:
    """The page: the whole dashboard, or a line saying what keeps it from starting (a bad setting)."""
    try:
        config = config or DashboardConfig.from_env()
        app = App.from_env(config)
    except GuiError as exc:
        text = html.escape(str(exc))
        return w.HTML(f'<div class="birs-dashboard-error"><b>The dashboard cannot start:</b> {text}</div>')
    _OPEN.append(app)
    tell_when_ready(app.state, config.ready_file)
    shell = get_ipython()  # the Voila kernel's; None outside one
    if shell is not None:
        report_widget_errors(shell, app.state.add_message)
    return app.widget
