"""The centre map: grid, rooms, doors, paths, waypoints, A* legs, lidar and the robot, in metres.

``crs=projections.Simple`` with no tile layer: a ``(lat, lng)`` is the world ``(y, x)`` [m]
(``birs_gui.geometry``). Layers are created once and updated in place (``locations``, ``url``,
``data``), so the robot's arrow moves at the pose rate without re-creating anything.

The view is fitted to the storey's rooms (at the map's real size once the page reports it); room
names are sized to their room at each zoom, shortened or hidden when it is small, the full name
on hover. The legend speaks the supervisor's words; the A* legs and the simulator's ground truth
are for engineers, behind the **expert** switch.
"""

from __future__ import annotations

import html
from typing import Any

import ipyleaflet as leaflet
import ipywidgets as w

from birs_core.protocol.messages import MapReply, RoomJson, png_from_map
from birs_gui.geometry import (
    MapStyle,
    arrow,
    colour_of,
    fit_view,
    grid_bounds,
    label_fit,
    latlngs,
    png_data_url,
    ring,
    room_condition,
    rooms_bounds,
)
from birs_gui.state import DashboardState
from birs_gui.views.lift import line_on, waypoints_on

__all__ = ["MapView"]


class MapView:
    """The ipyleaflet map of one storey, following the state."""

    def __init__(self, state: DashboardState, style: MapStyle | None = None) -> None:
        self.state = state
        self.style = s = style or MapStyle()
        self.map = leaflet.Map(
            crs=leaflet.projections.Simple,
            layers=(),
            center=(12.0, 20.0),
            zoom=3,
            min_zoom=-2,
            max_zoom=8,
            zoom_snap=0.25,
            scroll_wheel_zoom=True,
            attribution_control=False,
            layout=w.Layout(height="560px", width="100%"),
        )
        self.map.add_class("birs-map")
        self.grid = leaflet.ImageOverlay(url="", bounds=((0.0, 0.0), (1.0, 1.0)), name="occupancy grid")
        self.rooms = leaflet.LayerGroup(name="rooms")
        self.labels = leaflet.LayerGroup(name="room names")
        self.doors = leaflet.LayerGroup(name="doors")
        self.alternatives = leaflet.LayerGroup(name="alternatives")
        self.route = leaflet.Polyline(
            locations=[], color=s.path, weight=5, opacity=0.85, fill=False, name="path"
        )
        self.waypoints = leaflet.LayerGroup(name="waypoints")
        self.tour_marks = leaflet.LayerGroup(name="scan round order")
        self.mission = leaflet.Polyline(
            locations=[], color=s.mission, weight=4, opacity=0.9, dash_array="2 6", fill=False, name="mission"
        )
        self.legs = leaflet.Polyline(
            locations=[], color=s.astar, weight=2, fill=False, dash_array="4 3", name="A* legs"
        )
        self.lidar = leaflet.GeoJSON(
            data=_points([]),
            point_style={
                "radius": s.lidar_radius_px,
                "color": s.lidar,
                "fillColor": s.lidar,
                "weight": 0,
                "fillOpacity": 0.9,
            },
            name="lidar",
        )
        self.truth = leaflet.Polygon(
            locations=[], color=s.truth, fill_color=s.truth, fill_opacity=0.4, weight=1, name="ground truth"
        )
        self.deviations = leaflet.LayerGroup(name="what differs from the model")
        self.robot = leaflet.Polygon(
            locations=[],
            color=s.estimate,
            fill_color=s.estimate,
            fill_opacity=0.85,
            weight=2,
            name="robot (AMCL)",
        )
        for layer in (
            self.grid,
            self.rooms,
            self.doors,
            self.alternatives,
            self.route,
            self.mission,
            self.legs,
            self.waypoints,
            self.labels,
            self.tour_marks,
            self.lidar,
            self.deviations,
            self.truth,
            self.robot,
        ):
            self.map.add(layer)
        self.truth_toggle = w.Checkbox(description="ground truth", value=state.show_truth, indent=False)
        self.truth_toggle.add_class("birs-truth-toggle")
        w.link((self.truth_toggle, "value"), (state, "show_truth"))
        self.expert = w.Checkbox(
            description="expert", value=state.expert, indent=False, layout=w.Layout(width="80px")
        )
        self.expert.add_class("birs-expert")
        w.link((self.expert, "value"), (state, "expert"))
        self.differs = w.Checkbox(
            description="What differs from the model", value=state.show_deviations, indent=False
        )
        self.differs.add_class("birs-deviations-toggle")
        w.link((self.differs, "value"), (state, "show_deviations"))
        self.differs_note = w.HTML()  # the last comparison in words, and its Export BCF link
        self.differs_note.add_class("birs-deviations-note")
        self.legend = w.HTML()
        self.legend.add_class("birs-legend")
        self.widget = w.VBox(
            [
                self.map,
                w.HBox([self.expert, self.truth_toggle, self.legend]),
                w.HBox([self.differs, self.differs_note]),
            ],
            layout=w.Layout(flex="1 1 auto", min_width="420px"),
        )
        self.widget.add_class("birs-centre")
        # room GlobalId -> (outline, name marker, (what they were drawn from, condition))
        self._room_layers: dict[str, tuple[leaflet.Polygon, leaflet.Marker, tuple[Any, str]]] = {}
        self._fitted: str | None = None  # the storey the view was fitted to
        self._refit = False  # fitted before the page reported the map's size: fit again once it does
        self._label_zoom: float | None = None  # the zoom the labels were sized for
        self._drawn: object = None  # what _on_paths drew last, to skip the 1 Hz status repeats
        self._tour_drawn: tuple[str | None, ...] = ()  # the scan round order numbered on the map, and its storey

        state.observe(self._on_grid, names=["maps", "storey"])
        state.observe(self._on_rooms, names=["building", "storey", "weights", "today"])
        state.observe(self._on_highlight, names=["destination"])
        state.observe(self._on_paths, names=["plan", "plan_error", "path", "storey", "status", "expert", "chosen"])
        state.observe(self._on_mission, names=["missions", "mission_shown", "building"])
        state.observe(self._on_tour, names=["path", "building", "tour_preview", "storey"])
        state.observe(self._on_pose, names=["pose", "show_truth", "expert"])
        state.observe(self._on_scan, names=["scan"])
        state.observe(self._on_expert, names=["expert", "weights", "show_deviations"])
        state.observe(self._on_deviations, names=["deviations", "show_deviations", "storey", "building"])
        self.map.observe(self._on_zoom, names=["zoom"])
        self.map.observe(self._on_map_size, names=["bounds"])
        self._on_rooms()
        self._on_expert()
        self._on_deviations()

    # -- the legend ----------------------------------------------------------------------------

    def legend_items(self) -> list[tuple[str, str]]:
        """The legend's ``(words, colour)``: what a supervisor needs, plus the engineers' in expert mode."""
        s = self.style
        items = [
            ("planned route", s.path),
            ("other routes", s.alternatives[0]),
            ("route points", s.waypoint),
            ("doors", s.door),
            ("hazard", s.room_hazard),
            (f"not scanned for {self.state.stale_days():g} days or more", s.room_stale),
            ("never scanned (dotted)", s.room),
            ("robot", s.estimate),
            ("what the lidar sees", s.lidar),
        ]
        if self.state.show_deviations:
            items += [("unexpected object", s.unexpected), ("wall missing", s.missing)]
        if self.state.expert:
            items += [("A* legs", s.astar), ("ground truth (simulator)", s.truth)]
        return items

    def _on_expert(self, _: object = None) -> None:
        self.legend.value = "".join(
            f'<span class="birs-legend-item"><span style="background:{colour}"></span>{html.escape(name)}</span>'
            for name, colour in self.legend_items()
        )
        self.truth_toggle.layout.display = None if self.state.expert else "none"

    # -- the storey ----------------------------------------------------------------------------

    def _on_grid(self, _: object = None) -> None:
        reply: MapReply | None = self.state.maps.get(self.state.storey) if self.state.storey else None
        if reply is None:
            self.grid.url = ""
            return
        self.grid.bounds = grid_bounds(reply)
        self.grid.url = png_data_url(png_from_map(reply))
        if self._fitted != reply["storey"]:
            self._fitted = reply["storey"]
            self.fit_storey()

    def fit_storey(self) -> None:
        """Centre and zoom the view on the storey's rooms (the grid when it has none)."""
        state = self.state
        bounds = rooms_bounds([r["footprint"] for r in state.rooms_on(state.storey)])
        if bounds is None:
            if not self.grid.url:
                return
            (s0, w0), (n0, e0) = self.grid.bounds
            bounds = ((s0, w0), (n0, e0))
        size = self._view_px()
        self._refit = size is None
        centre, zoom = fit_view(bounds, size or (900.0, 560.0))
        self.map.center = centre
        self.map.zoom = zoom

    def _view_px(self) -> tuple[float, float] | None:
        """The map's size on the page [px], from the view's bounds the page reports; None before."""
        view = self.map.bounds
        if not view:
            return None
        (south, west), (north, east) = view
        scale = 2.0 ** float(self.map.zoom)
        width, height = (east - west) * scale, (north - south) * scale
        return (width, height) if width > 50 and height > 50 else None

    def _on_map_size(self, _: object = None) -> None:
        if self._refit and self._view_px() is not None:
            self.fit_storey()

    def _on_zoom(self, _: object = None) -> None:
        """Labels resized to their rooms at the new zoom (markers stay; only their icons change)."""
        zoom = float(self.map.zoom)
        if zoom == self._label_zoom:
            return
        self._label_zoom = zoom
        for room_id, (_, label, (_, condition)) in self._room_layers.items():
            room = self.state.room(room_id)
            if room is not None:
                label.icon = self._icon(room, condition)

    def _on_rooms(self, _: object = None) -> None:
        """Room outlines and names; a room already drawn keeps its layers and only changes colour."""
        state, s = self.state, self.style
        stale = state.stale_days()
        rooms, labels = [], []
        drawn = self._room_layers
        self._room_layers = {}
        for room in state.rooms_on(state.storey):
            key = (room["global_id"], tuple(map(tuple, room["footprint"])), room["display_name"])
            condition = room_condition(room, state.today, stale)
            colour = colour_of(condition, s)
            polygon, label, was = drawn.get(room["global_id"], (None, None, None))
            if polygon is None or label is None or was is None or was[0] != key:
                polygon = leaflet.Polygon(
                    locations=ring(room["footprint"]), weight=2, name=room["display_name"]
                )
                polygon.on_click(self._clicker(room["global_id"]))
                label = None
            polygon.color = polygon.fill_color = colour
            polygon.fill_opacity = 0.25 if condition == "hazard" else 0.08
            polygon.dash_array = "2 5" if condition == "never" else None
            if label is None:
                label = self._label(room, condition)
            elif was is not None and was[1] != condition:
                label.icon = self._icon(room, condition)  # the marker stays: no layer is re-created
            self._room_layers[room["global_id"]] = (polygon, label, (key, condition))
            rooms.append(polygon)
            labels.append(label)
        building = state.building
        doors = [
            leaflet.CircleMarker(
                location=(door["center"][1], door["center"][0]),
                radius=4,
                color=s.door,
                fill_color=s.door,
                fill_opacity=1.0,
                weight=1,
                name=door["name"],
            )
            for door in ([] if building is None else building["doors"])
            if door["storey"] == state.storey
        ]
        self.rooms.layers = tuple(rooms)
        self.labels.layers = tuple(labels)
        self.doors.layers = tuple(doors)
        self._on_highlight()

    def _icon(self, room: RoomJson, condition: str) -> leaflet.DivIcon:
        """The room's name sized to the room at the current zoom, styled by its condition
        (``hazard``, ``stale``, ``never``, ``ok``); the full name on hover."""
        xy = [p for p in room["footprint"]]
        xs, ys = [p[0] for p in xy], [p[1] for p in xy]
        text, width, lines = label_fit(
            room["display_name"], max(xs) - min(xs), max(ys) - min(ys), float(self.map.zoom)
        )
        full = html.escape(room["display_name"], quote=True)
        shown = html.escape(text) if text else "·"
        css = f"birs-room-label birs-room-{condition}" + ("" if text else " birs-room-label-small")
        width = max(width, 10)
        height = 13 * max(lines, 1)
        return leaflet.DivIcon(
            html=f'<div class="{css}" title="{full}" style="width:{width}px">{shown}</div>',
            icon_size=(width, height),
            icon_anchor=(width // 2, height // 2),
        )

    def _label(self, room: RoomJson, condition: str) -> leaflet.Marker:
        """A marker at the room's centre showing its name; clicking it selects the room."""
        marker = leaflet.Marker(
            location=(room["center"][1], room["center"][0]),
            icon=self._icon(room, condition),
            draggable=False,
            keyboard=False,
            title=room["display_name"],
        )
        marker.on_click(self._clicker(room["global_id"]))
        return marker

    def _clicker(self, room: str) -> Any:
        def on_click(**_: Any) -> None:
            self.state.selected_room = room

        return on_click

    def _on_highlight(self, _: object = None) -> None:
        for room, (polygon, _, (_, condition)) in self._room_layers.items():
            polygon.weight = 5 if room == self.state.destination else 2
            dotted = "2 5" if condition == "never" else None
            polygon.dash_array = "8 4" if room == self.state.destination else dotted

    # -- the paths -----------------------------------------------------------------------------

    def _on_paths(self, _: object = None) -> None:
        """The robot's path while it drives one, else the last generated plan; nothing after a
        refused plan (an old path left drawn would look like the new route)."""
        state, s = self.state, self.style
        path_message = state.path
        plan = state.plan
        legs: list[list[list[float]]] = []
        under_way = state.status is not None and state.status["state"] in ("planning", "moving", "blocked")
        chosen = 0
        numbers: list[int] = []  # the plan's path number of each route drawn dashed, 0-based
        if path_message is not None and (under_way or (plan is None and not state.plan_error)):
            plan = path_message["plan"]
            legs = path_message["legs"] if state.expert else []
        source = plan  # what the drawing is made from, for the skip below
        if plan is not None and plan is state.plan:
            paths = [plan, *plan["alternatives"]]
            chosen = min(max(state.chosen, 0), len(paths) - 1)  # drawn as the route, the others dashed
            numbers = [i for i in range(len(paths)) if i != chosen]
            plan = {**paths[chosen], "alternatives": [paths[i] for i in numbers]}
        key = (id(source), chosen, id(legs), state.expert, state.storey)
        if key == self._drawn:
            return
        self._drawn = key
        if plan is None:
            self.route.locations = []
            self.alternatives.layers = ()
            self.waypoints.layers = ()
            self.legs.locations = []
            return
        self.route.locations = latlngs(line_on(plan, state.storey))  # on the rooms' floor; this storey's part
        lines = []
        for i, alt in enumerate(plan["alternatives"]):
            number = numbers[i] if numbers else i + 1
            line = leaflet.Polyline(
                locations=latlngs(line_on(alt, state.storey)),
                color=s.path if number == 0 else s.alternatives[(number - 1) % len(s.alternatives)],
                weight=3,
                opacity=0.8,
                dash_array="10 6",
                fill=False,
                name=f"path {number + 1}",
            )
            if numbers:
                line.on_click(self._chooser(number))  # a click on a dashed route chooses it
            lines.append(line)
        self.alternatives.layers = tuple(lines)
        self.waypoints.layers = tuple(
            leaflet.CircleMarker(
                location=(y, x),
                radius=s.waypoint_radius_px,
                color="#333333",
                weight=1,
                fill_color=s.waypoint,
                fill_opacity=1.0,
                name="waypoint",
            )
            for x, y in waypoints_on(plan, state.storey)
        )
        self.legs.locations = [latlngs(leg) for leg in legs if leg]

    def _on_tour(self, _: object = None) -> None:
        """A scan round's rooms numbered on the map in visiting order: the order Show order asked
        for (until the robot starts another mission: ``DashboardState.apply_path``), else the robot's round."""
        path, preview = self.state.path, self.state.tour_preview
        if preview is not None:
            order = list(preview["order"])
        else:
            order = [] if path is None else list(path.get("tour_order", []))
        key = (*order, self.state.storey)
        if key == self._tour_drawn:
            return
        self._tour_drawn = key
        # this storey's rooms only: a round's numbers never float over another storey's map
        centres = {r["display_name"]: r["center"] for r in self.state.rooms_on(self.state.storey)}
        self.tour_marks.layers = tuple(
            leaflet.Marker(
                location=(centres[name][1], centres[name][0]),
                icon=leaflet.DivIcon(
                    html=f'<div class="birs-tour-mark" title="{html.escape(name, quote=True)}">{i}</div>',
                    icon_size=(22, 22),
                    icon_anchor=(11, 30),
                ),
                draggable=False,
                name=f"round room {i}",
            )
            for i, name in enumerate(order, start=1)
            if name in centres
        )

    def _chooser(self, number: int) -> Any:
        def on_click(**_: Any) -> None:
            self.state.chosen = number

        return on_click

    def _on_mission(self, _: object = None) -> None:
        """The mission record chosen in the missions panel: its planned rooms, centre to centre."""
        state = self.state
        if not 0 <= state.mission_shown < len(state.missions):
            self.mission.locations = []
            return
        record = state.missions[state.mission_shown]
        centres = [room["center"] for r in record["planned_rooms"] if (room := state.room(r["id"])) is not None]
        self.mission.locations = latlngs(centres)

    # -- what differs from the model -------------------------------------------------------------

    def _on_deviations(self, _: object = None) -> None:
        """The last comparison's deviations on this storey, when the toggle is on: unexpected
        objects as red rectangles, missing walls as magenta markers named after the wall."""
        state, s = self.state, self.style
        reply = state.deviations
        self.differs.disabled = reply is None
        self.differs_note.value = _deviations_note(state)
        if reply is None or not state.show_deviations:
            self.deviations.layers = ()
            return
        layers: list[leaflet.Layer] = []
        for room in reply["rooms"]:
            known = state.room(room["global_id"])
            if known is None or known["storey"] != state.storey:
                continue
            for u in room["unexpected"]:
                (x, y), (dx, dy) = u["center"], u["size_m"]
                words = f"Unexpected object {u['area_m2']:.1f} m² in {room['room']}"
                layers.append(
                    leaflet.Rectangle(
                        bounds=((y - dy / 2, x - dx / 2), (y + dy / 2, x + dx / 2)),
                        color=s.unexpected,
                        fill_color=s.unexpected,
                        fill_opacity=0.35,
                        weight=2,
                        name=words,
                        popup=w.HTML(html.escape(words)),
                    )
                )
            for m in room["missing"]:
                words = f"Wall {m['wall_name'] or m['wall']} missing over {m['length_m']:.1f} m in {room['room']}"
                layers.append(
                    leaflet.Marker(
                        location=(m["center"][1], m["center"][0]),
                        icon=leaflet.DivIcon(
                            html=f'<div class="birs-missing-wall" style="background:{s.missing}" '
                            f'title="{html.escape(words, quote=True)}"></div>',
                            icon_size=(14, 14),
                            icon_anchor=(7, 7),
                        ),
                        title=words,
                        draggable=False,
                        keyboard=False,
                        name=words,
                    )
                )
        self.deviations.layers = tuple(layers)

    # -- the robot -----------------------------------------------------------------------------

    def _on_pose(self, _: object = None) -> None:
        pose, s = self.state.pose, self.style
        if pose is None:
            self.robot.locations = []
            self.truth.locations = []
            return
        e = pose["estimate"]
        self.robot.locations = arrow(e["x"], e["y"], e["yaw"], s.arrow_length_m, s.arrow_width_m)
        if self.state.show_truth and self.state.expert:
            g = pose["truth"]
            self.truth.locations = arrow(g["x"], g["y"], g["yaw"], s.arrow_length_m, s.arrow_width_m)
        elif self.truth.locations:
            self.truth.locations = []

    def _on_scan(self, _: object = None) -> None:
        scan = self.state.scan
        self.lidar.data = _points([] if scan is None else scan.tolist())


def _deviations_note(state: DashboardState) -> str:
    """Beside the toggle: the last comparison in words, and the Export BCF download (a data: URI)."""
    reply = state.deviations
    if reply is None:
        return '<span class="birs-deviations-none">No mission compared with the model yet</span>'
    note = f"<span>{html.escape(state.deviations_summary())}</span>"
    bcf = reply.get("bcf")
    if bcf:
        name = html.escape(f"deviations-{reply['mission']}.bcf", quote=True)
        note += (
            f' <a class="birs-export-bcf" download="{name}" '
            f'href="data:application/octet-stream;base64,{html.escape(bcf, quote=True)}">Export BCF</a>'
        )
    elif reply.get("bcf_omitted"):
        note += f' <span class="birs-export-bcf-none">No BCF file here: {html.escape(reply["bcf_omitted"])}</span>'
    return note


def _points(points: list[list[float]]) -> dict[str, Any]:
    """Lidar hits ``[[x, y], ...]`` [m] as one GeoJSON MultiPoint (GeoJSON is [lng, lat] = [x, y])."""
    return {
        "type": "FeatureCollection",
        "features": [
            {"type": "Feature", "properties": {}, "geometry": {"type": "MultiPoint", "coordinates": points}}
        ]
        if points
        else [],
    }
