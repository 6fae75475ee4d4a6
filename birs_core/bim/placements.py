"""Check the object placements of an IFC model before any geometry is computed.

Every product is placed relative to a chain of ``IfcObjectPlacement`` (``PlacementRelTo``) that
must end at a placement relative to the world. ifcopenshell follows that chain without a guard: an
``IFCLOCALPLACEMENT`` placed relative to itself, or any cycle of placements, recurses until the
process dies with SIGSEGV inside its geometry kernel, and a ``PlacementRelTo`` naming something
that is no placement (or a local placement whose axes are no ``IfcAxis2Placement``) ends in an
``AttributeError`` or a failed assertion. :func:`check_placements` finds both in the
model and raises :class:`~birs_core.bim.errors.IfcImportError` naming the placements at fault.

Cycles are found by pointer doubling over the ``(n,)`` array of parents: after ``k`` rounds each
placement points to its ``2**k``-th ancestor, so after ``ceil(log2(n + 1))`` rounds every chain
that ends has reached the root and what has not lies on, or leads into, a cycle.
"""

from __future__ import annotations

import math
from pathlib import Path

import ifcopenshell
import numpy as np

from birs_core.bim.errors import IfcImportError

__all__ = ["check_placements", "placement_cycle"]

SHOWN = 6  # placements of a cycle named in the message
_AT_RELATIVE_TO, _AT_RELATIVE_PLACEMENT = 0, 1  # IfcLocalPlacement, the same in every schema: by position


def check_placements(ifc: ifcopenshell.file, where: Path | str) -> None:
    """Raise :class:`IfcImportError` when a placement is relative to a non-placement or lies on a cycle.

    ``where`` (the file's path) prefixes the message.
    """
    placements = ifc.by_type("IfcObjectPlacement")
    index = {p.id(): i for i, p in enumerate(placements)}
    parents = np.full(len(placements), -1, dtype=np.int64)
    for i, placement in enumerate(placements):
        if placement.is_a("IfcLocalPlacement"):
            axes = placement.get_argument(_AT_RELATIVE_PLACEMENT)
            if not isinstance(axes, ifcopenshell.entity_instance) or not (
                axes.is_a("IfcAxis2Placement3D") or axes.is_a("IfcAxis2Placement2D")
            ):
                raise IfcImportError(
                    f"{where}: placement #{placement.id()} (IfcLocalPlacement) has {_name(axes)} as its "
                    "RelativePlacement, which is no IfcAxis2Placement"
                )
            relative = placement.get_argument(_AT_RELATIVE_TO)
        else:  # IFC2X3's grid placements have none; IFC4's have it first
            relative = getattr(placement, "PlacementRelTo", None)
        if relative is None:
            continue
        if not isinstance(relative, ifcopenshell.entity_instance) or not relative.is_a("IfcObjectPlacement"):
            raise IfcImportError(
                f"{where}: placement #{placement.id()} ({placement.is_a()}) is placed relative to "
                f"{_name(relative)}, which is no placement"
            )
        parents[i] = index[relative.id()]
    cycle = placement_cycle(parents)
    if cycle:
        ids = [f"#{placements[i].id()}" for i in cycle]
        if len(ids) == 1:
            what = f"placement {ids[0]} ({placements[cycle[0]].is_a()}) is placed relative to itself"
        else:
            shown = " → ".join([*ids[:SHOWN], "…" if len(ids) > SHOWN else ids[0]])
            what = f"{len(ids)} placements are placed relative to each other in a cycle ({shown})"
        raise IfcImportError(f"{where}: {what}, so the elements placed there have no position")


def placement_cycle(parents: np.ndarray) -> list[int]:
    """The indices of one cycle of ``parents`` ``(n,) int`` (``-1`` for a root), in order; ``[]`` for none.

    >>> placement_cycle(np.array([-1, 0, 1]))
    []
    >>> placement_cycle(np.array([-1, 2, 3, 1, 0]))
    [1, 2, 3]
    >>> placement_cycle(np.array([0]))
    [0]
    """
    n = len(parents)
    if n == 0:
        return []
    ancestor = np.append(np.where(parents < 0, n, parents), n)  # index n: the world, its own parent
    for _ in range(math.ceil(math.log2(n + 1))):
        ancestor = ancestor[ancestor]
    lost = np.flatnonzero(ancestor[:n] != n)
    if lost.size == 0:
        return []
    # walk from a placement that never reaches the world until a placement repeats: the cycle
    seen: dict[int, int] = {}
    node = int(lost[0])
    while node not in seen:
        seen[node] = len(seen)
        node = int(parents[node])
    return list(seen)[seen[node] :]


def _name(value: object) -> str:
    if isinstance(value, ifcopenshell.entity_instance):
        return f"#{value.id()} ({value.is_a()})"
    return type(value).__name__
