"""The documents the robot answers about its building: the building itself and each storey's map.

Pure functions of what the mission service holds (:mod:`birs_core.robot.service`): the building,
the site weights in force and the storey grids. The building reply is built afresh for every
query, since the site status and the weights change; a map reply once per storey, at start.
"""

from __future__ import annotations

import base64

from birs_core.bim.json_view import door_json, passage_json, rings, vertical_json
from birs_core.bim.model import Building
from birs_core.mapping.grid import OccupancyGrid
from birs_core.mapping.preview import grid_png
from birs_core.protocol import keys
from birs_core.protocol import messages as msg
from birs_core.topology.export import hypergraph_to_json
from birs_core.topology.site_plan import SiteWeights

__all__ = ["building_reply", "map_reply"]


def building_reply(robot_id: str, building: Building, site: SiteWeights) -> msg.BuildingReply:
    """``birs/<id>/building``'s answer: storeys, rooms with their weights on ``site``, doors, passages, lifts."""
    nodes = hypergraph_to_json(site.graph)["nodes"]
    rooms: list[msg.RoomJson] = []
    for i, node in enumerate(nodes):
        space = building.space(node["global_id"])
        terms = site.weights.node_terms[i]
        rooms.append(
            {
                **node,
                "footprint": rings(space.footprint)[0][0],
                "floor_z": round(space.floor_z, 4),
                "weight": float(site.weights.node[i]),
                "weight_terms": {
                    k: float(v) for k, v in zip(("w_m", "w_a", "w_s", "w_h"), terms, strict=True)
                },
            }
        )
    return {
        "v": msg.VERSION,
        "robot_id": robot_id,
        "name": building.name,
        "schema": building.schema,
        "storeys": [
            {
                "global_id": s.global_id,
                "name": s.name,
                "elevation": s.elevation,
                "map_key": keys.storey_key(s.global_id),
            }
            for s in building.storeys
        ],
        "rooms": rooms,
        "doors": [door_json(d) for d in building.doors],  # type: ignore[misc]
        "passages": [passage_json(p) for p in building.passages],  # type: ignore[misc]
        "vertical_connections": [vertical_json(v) for v in building.verticals],  # type: ignore[misc]
        "warnings": list(building.warnings),
    }


def map_reply(grid: OccupancyGrid) -> msg.MapReply:
    """``birs/<id>/map/<storey>``'s answer: the storey's grid as a PNG, with its resolution and origin."""
    h, w = grid.shape
    return {
        "v": msg.VERSION,
        "storey": grid.storey,
        "storey_name": grid.storey_name,
        "resolution": grid.resolution,
        "origin": [float(grid.origin[0]), float(grid.origin[1])],
        "width": w,
        "height": h,
        "png": base64.b64encode(grid_png(grid)).decode("ascii"),
    }
