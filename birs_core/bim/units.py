"""The project's length unit in metres, read once per parsed file.

``ifcopenshell.util.unit.calculate_unit_scale`` walks the unit assignment on every call (~0.2 ms);
a read asks for it once per meshing pass and again for the model, so it is kept per file object
(weakly: a file no longer used takes its entry with it). The files BIRS reads never change units.
"""

from __future__ import annotations

import weakref

import ifcopenshell
import ifcopenshell.util.unit as ifc_unit

__all__ = ["length_scale"]

_SCALES: weakref.WeakKeyDictionary[ifcopenshell.file, float] = weakref.WeakKeyDictionary()


def length_scale(ifc: ifcopenshell.file) -> float:
    """Project length unit → m (``calculate_unit_scale``), computed once per file object."""
    scale = _SCALES.get(ifc)
    if scale is None:
        scale = _SCALES[ifc] = float(ifc_unit.calculate_unit_scale(ifc))
    return scale
