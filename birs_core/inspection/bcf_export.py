"""The deviations as a BCF 2.1 file (BIM Collaboration Format), for the BIM coordinator's tool.

One topic per deviation, written with ``bcf-client`` (IfcOpenShell's BCF-XML library,
``bcf.v2``): its title in plain words (:func:`~birs_core.inspection.report.deviation_title`),
the IfcSpace's and the IfcWall's GlobalIds as the viewpoint's selected components and as
labels, a viewpoint whose orthogonal camera looks straight down on the deviation in the
building's coordinates (the model's world frame, metres, from above the storey's floor), and a
snapshot cropped from the storey's picture. ``bcf-client`` writes only to a named file, so the
file is built in a temporary folder and returned as bytes: the caller writes it.
"""

from __future__ import annotations

import tempfile
import uuid
from collections.abc import Mapping
from pathlib import Path

import bcf.v2.model as mdl
from bcf.v2.bcfxml import BcfXml
from bcf.v2.visinfo import VisualizationInfoHandler

from birs_core import __version__
from birs_core.bim.model import Building
from birs_core.inspection.compare import Comparison, Missing, Unexpected
from birs_core.inspection.errors import InspectionError
from birs_core.inspection.report import Picture, crop_png, deviation_title

__all__ = ["CAMERA_HEIGHT", "deviations_bcf"]

CAMERA_HEIGHT = 10.0  # the viewpoint's camera above the storey's floor [m]
_AUTHOR = f"BIRS {__version__}"
_MIN_VIEW = 4.0  # the smallest square a viewpoint and a snapshot show [m]


def _viewpoint(
    center: tuple[float, float], elevation: float, view: float, guids: list[str], snapshot: bytes
) -> VisualizationInfoHandler:
    camera = mdl.OrthogonalCamera(
        camera_view_point=mdl.Point(x=center[0], y=center[1], z=elevation + CAMERA_HEIGHT),
        camera_direction=mdl.Direction(x=0.0, y=0.0, z=-1.0),
        camera_up_vector=mdl.Direction(x=0.0, y=1.0, z=0.0),
        view_to_world_scale=view,
    )
    components = mdl.Components(
        selection=mdl.ComponentSelection(
            component=[mdl.Component(ifc_guid=g, originating_system="BIRS") for g in guids]
        ),
        visibility=mdl.ComponentVisibility(default_visibility=True),
    )
    info = mdl.VisualizationInfo(guid=str(uuid.uuid4()), components=components, orthogonal_camera=camera)
    return VisualizationInfoHandler(info, snapshot=snapshot)


def deviations_bcf(comparison: Comparison, building: Building, pictures: Mapping[str, Picture]) -> bytes:
    """The ``.bcf`` file of ``comparison``: one topic per deviation; ``pictures`` by storey GlobalId."""
    elevation = {s.global_id: s.elevation for s in building.storeys}
    project = f"{building.name}: as built against the model (mission {comparison.mission})"
    document = BcfXml.create_new(project)
    for room in comparison.rooms:
        deviations: list[Unexpected | Missing] = [*room.unexpected, *room.missing]
        for deviation in deviations:
            title = deviation_title(deviation, room.name)
            if isinstance(deviation, Unexpected):
                guids = [room.global_id]
                view = max(_MIN_VIEW, 3.0 * max(deviation.size))
                kind = "unexpected"
                text = (
                    f"The robot's lidar saw an object of {deviation.size[0]:.2f} x {deviation.size[1]:.2f} m "
                    f"at ({deviation.center[0]:.2f}, {deviation.center[1]:.2f}) m where the model has free "
                    f"floor (mission {comparison.mission}, tolerance {comparison.tolerance:g} m)."
                )
            else:
                guids = [deviation.wall, room.global_id]
                x0, y0, x1, y1 = deviation.extent
                view = max(_MIN_VIEW, 1.5 * max(x1 - x0, y1 - y0))
                kind = "missing"
                text = (
                    f"The robot's lidar saw through wall {deviation.wall_name} ({deviation.wall}) over "
                    f"{deviation.length_m:.1f} m around ({deviation.center[0]:.2f}, {deviation.center[1]:.2f}) m: "
                    f"not built yet, or an opening the model lacks (mission {comparison.mission})."
                )
            topic = document.add_topic(title, text, _AUTHOR, topic_type="Issue", topic_status="Open")
            topic.topic.labels = ["BIRS as-built", kind, *(f"IfcGuid {g}" for g in guids)]
            topic.topic.reference_link = [f"ifc:{g}" for g in guids]
            picture = pictures.get(room.storey)
            snapshot = b"" if picture is None else crop_png(picture, deviation.center, view / 2.0)
            handler = _viewpoint(deviation.center, elevation.get(room.storey, 0.0), view, guids, snapshot)
            views = topic.viewpoints  # read before the markup names one: a new topic has none on disk
            markup = topic.markup
            assert markup is not None  # add_topic always makes one
            markup.viewpoints.append(
                mdl.ViewPoint(
                    viewpoint="viewpoint.bcfv",
                    snapshot="snapshot.png" if snapshot else None,
                    guid=handler.guid,
                )
            )
            views["viewpoint.bcfv"] = handler
    with tempfile.TemporaryDirectory(prefix="birs-bcf-") as folder:
        path = Path(folder) / "deviations.bcf"
        try:
            document.save(path)
            return path.read_bytes()
        except (OSError, ValueError) as exc:
            raise InspectionError(f"cannot build the BCF file: {exc}") from None
        finally:
            document.close()
