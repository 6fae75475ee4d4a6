"""The centre map: grid, rooms, doors, paths, waypoints, A* legs, lidar and the robot, in metres.

``crs=projections.Simple`` with no tile layer: a ``(lat, lng)`` is the world ``(y, x)`` [m]
(``birs_gui.geometry``). Layers are created once and updated in place (``locations``, ``url``,
``data``), so the robot's arrow moves at the pose rate without re-creating anything.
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
    grid_bounds,
    latlngs,
    png_data_url,
    ring,
    room_condition,
)
from birs_gui.state import DashboardState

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
            self.legs,
            self.waypoints,
            self.labels,
            self.lidar,
            self.truth,
            self.robot,
        ):
            self.map.add(layer)
        self.truth_toggle = w.Checkbox(description="ground truth", value=state.show_truth, indent=False)
        self.truth_toggle.add_class("birs-truth-toggle")
        w.link((self.truth_toggle, "value"), (state, "show_truth"))
        legend = [
            ("path 1", s.path),
            ("alternatives", s.alternatives[0]),
            ("A* legs", s.astar),
            ("waypoints", s.waypoint),
            ("doors", s.door),
            ("hazard room", s.room_hazard),
            ("stale room", s.room_stale),
            ("robot (AMCL)", s.estimate),
            ("ground truth", s.truth),
            ("lidar", s.lidar),
        ]
        self.legend = w.HTML(
            "".join(
                f'<span class="birs-legend-item"><span style="background:{colour}"></span>{name}</span>'
                for name, colour in legend
            )
        )
        self.legend.add_class("birs-legend")
        self.widget = w.VBox(
            [self.map, w.HBox([self.truth_toggle, self.legend])],
            layout=w.Layout(flex="1 1 auto", min_width="420px"),
        )
        self.widget.add_class("birs-centre")
        # room GlobalId -> (outline, name marker, (what they were drawn from, condition))
        self._room_layers: dict[str, tuple[leaflet.Polygon, leaflet.Marker, tuple[Any, str]]] = {}
        self._fitted: str | None = None
        self._drawn: object = None  # what _on_paths drew last, to skip the 1 Hz status repeats

        state.observe(self._on_grid, names=["maps", "storey"])
        state.observe(self._on_rooms, names=["building", "storey", "weights", "today"])
        state.observe(self._on_highlight, names=["destination"])
        state.observe(self._on_paths, names=["plan", "path", "storey", "status"])
        state.observe(self._on_pose, names=["pose", "show_truth"])
        state.observe(self._on_scan, names=["scan"])
        self._on_rooms()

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
            self.map.fit_bounds(list(self.grid.bounds))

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

    @staticmethod
    def _icon(room: RoomJson, condition: str) -> leaflet.DivIcon:
        """The room's name, styled by its condition (``hazard``, ``stale``, ``ok``)."""
        name = html.escape(room["display_name"])
        return leaflet.DivIcon(
            html=f'<div class="birs-room-label birs-room-{condition}">{name}</div>',
            icon_size=(110, 28),
            icon_anchor=(55, 14),
        )

    def _label(self, room: RoomJson, condition: str) -> leaflet.Marker:
        """A marker at the room's centre showing its name."""
        return leaflet.Marker(
            location=(room["center"][1], room["center"][0]),
            icon=self._icon(room, condition),
            draggable=False,
            keyboard=False,
            title=room["display_name"],
        )

    def _clicker(self, room: str) -> Any:
        def on_click(**_: Any) -> None:
            self.state.selected_room = room

        return on_click

    def _on_highlight(self, _: object = None) -> None:
        for room, (polygon, _, _) in self._room_layers.items():
            polygon.weight = 5 if room == self.state.destination else 2
            polygon.dash_array = "8 4" if room == self.state.destination else None

    # -- the paths -----------------------------------------------------------------------------

    def _on_paths(self, _: object = None) -> None:
        """The robot's path while it has one for the destination, else the last generated plan."""
        state, s = self.state, self.style
        path_message = state.path
        plan = state.plan
        legs: list[list[list[float]]] = []
        under_way = state.status is not None and state.status["state"] in ("planning", "moving", "blocked")
        if path_message is not None and (plan is None or under_way):
            plan = path_message["plan"]
            legs = path_message["legs"]
        key = (id(plan), id(legs))
        if key == self._drawn:
            return
        self._drawn = key
        if plan is None:
            self.route.locations = []
            self.alternatives.layers = ()
            self.waypoints.layers = ()
            self.legs.locations = []
            return
        self.route.locations = latlngs(plan["waypoints"])
        self.alternatives.layers = tuple(
            leaflet.Polyline(
                locations=latlngs(alt["waypoints"]),
                color=s.alternatives[i % len(s.alternatives)],
                weight=3,
                opacity=0.8,
                dash_array="10 6",
                fill=False,
                name=f"path {i + 2}",
            )
            for i, alt in enumerate(plan["alternatives"])
        )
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
            for x, y in plan["waypoints"]
        )
        self.legs.locations = [latlngs(leg) for leg in legs if leg]

    # -- the robot -----------------------------------------------------------------------------

    def _on_pose(self, _: object = None) -> None:
        pose, s = self.state.pose, self.style
        if pose is None:
            self.robot.locations = []
            self.truth.locations = []
            return
        e = pose["estimate"]
        self.robot.locations = arrow(e["x"], e["y"], e["yaw"], s.arrow_length_m, s.arrow_width_m)
        if self.state.show_truth:
            g = pose["truth"]
            self.truth.locations = arrow(g["x"], g["y"], g["yaw"], s.arrow_length_m, s.arrow_width_m)
        elif self.truth.locations:
            self.truth.locations = []

    def _on_scan(self, _: object = None) -> None:
        scan = self.state.scan
        self.lidar.data = _points([] if scan is None else scan.tolist())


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
