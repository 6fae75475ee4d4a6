"""A small in-memory building for the mapping tests, built from the model records.

Plan (x east, y north, metres; walls on centre lines, exterior 0.2 m, interior 0.1 m)::

    y=6  +---------opaque----------+~~~~ glass plate ~~~~+
         |    A        |    B2     |     C    [shaft]    |
         |  (column)   |- passage -|                     |
    D0   |    |bulkhead [D1]  B1   |  (no door to C)     |
    y=0  +-------------+-----------+---------------------+
        x=0           x=4         x=8                  x=12

A reaches the outside through D0 and B1 through D1; B1 and B2 share an open edge (a passage);
C has no door. A bulkhead hangs across A above the band and a slab lies under everything.
"""

from __future__ import annotations

from shapely.geometry import Polygon, box

from birs_core.bim.model import (
    OUTSIDE,
    BoundsMethod,
    Building,
    DirectionSource,
    Door,
    Passage,
    Space,
    Storey,
    Wall,
)

GROUND = "storey-0"


def make_wall(
    gid: str,
    footprint: Polygon,
    *,
    glass: bool = False,
    z: tuple[float, float] = (0.0, 3.0),
    cls: str = "IfcWall",
) -> Wall:
    return Wall(
        global_id=gid,
        ifc_class=cls,
        name=gid,
        storey=GROUND,
        materials=("Verre",) if glass else ("Béton",),
        is_glass=glass,
        footprint=footprint,
        z_min=z[0],
        z_max=z[1],
    )


def make_space(gid: str, footprint: Polygon, center: tuple[float, float]) -> Space:
    return Space(
        global_id=gid,
        name=gid,
        long_name=None,
        display_name=f"ROOM {gid}",
        storey=GROUND,
        footprint=footprint,
        center=center,
        area_m2=footprint.area,
        stored_area_m2=None,
        floor_z=0.0,
        walls=(),
        bounds_method=BoundsMethod.NONE,
    )


def make_door(
    gid: str,
    center: tuple[float, float],
    *,
    width: float,
    depth: float,
    axis: tuple[float, float],
    normal: tuple[float, float],
    connects: tuple[str, ...],
) -> Door:
    return Door(
        global_id=gid,
        name=gid,
        storey=GROUND,
        center=center,
        width=width,
        depth=depth,
        axis=axis,
        normal=normal,
        connects=connects,
        swings_into=None,
        operation_type="NOTDEFINED",
        direction_source=DirectionSource.UNKNOWN,
    )


def small_building() -> Building:
    shaft = box(10.0, 2.0, 11.0, 3.0)
    walls = (
        make_wall("south", box(-0.1, -0.1, 12.1, 0.1)),
        make_wall("north", box(-0.1, 5.9, 8.05, 6.1)),
        make_wall("glass", box(8.05, 5.99, 11.9, 6.01), glass=True, cls="IfcPlate"),
        make_wall("west", box(-0.1, -0.1, 0.1, 6.1)),
        make_wall("east", box(11.9, -0.1, 12.1, 6.1)),
        make_wall("x4", box(3.95, 0.1, 4.05, 5.9)),
        make_wall("x8", box(7.95, 0.1, 8.05, 5.9)),
        make_wall(
            "shaft",
            shaft.buffer(0.05, join_style="mitre").difference(shaft.buffer(-0.05, join_style="mitre")),
        ),
        make_wall("column", box(0.85, 4.35, 1.15, 4.65), cls="IfcColumn"),
        make_wall("bulkhead", box(1.95, 0.1, 2.05, 5.9), z=(2.2, 3.0)),
        make_wall("slab", box(-0.1, -0.1, 12.1, 6.1), z=(-0.2, 0.0), cls="IfcSlab"),
        make_wall("desk", box(5.0, 1.0, 6.0, 1.5), cls="IfcFurniture"),
    )
    spaces = (
        make_space("A", box(0.1, 0.1, 3.95, 5.9), (1.0, 2.5)),
        make_space("B1", box(4.05, 0.1, 7.95, 3.0), (6.0, 2.0)),
        make_space("B2", box(4.05, 3.0, 7.95, 5.9), (6.0, 4.5)),
        make_space("C", box(8.05, 0.1, 11.9, 5.99).difference(shaft), (9.0, 4.5)),
    )
    doors = (
        make_door(
            "D0",
            (0.0, 1.5),
            width=1.0,
            depth=0.2,
            axis=(0.0, 1.0),
            normal=(-1.0, 0.0),
            connects=("A", OUTSIDE),
        ),
        make_door(
            "D1", (4.0, 1.5), width=0.9, depth=0.1, axis=(0.0, 1.0), normal=(1.0, 0.0), connects=("A", "B1")
        ),
    )
    passages = (Passage(spaces=("B1", "B2"), storey=GROUND, center=(6.0, 3.0), width=3.9),)
    return Building(
        name="small",
        schema="IFC4",
        source="memory",
        storeys=(Storey(GROUND, "Ground", 0.0), Storey("storey-empty", "Roof", 6.0)),
        spaces=spaces,
        walls=walls,
        doors=doors,
        passages=passages,
        verticals=(),
    )
