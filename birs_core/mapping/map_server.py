"""ROS ``map_server`` files: write an occupancy grid as ``<stem>.yaml`` + ``<stem>.pgm`` and read them back.

The only module of :mod:`birs_core.mapping` that touches files; each is replaced atomically. The format is nav2's
(``nav2_map_server/src/map_io.cpp``): an 8-bit image stored north row first, and a YAML with
``image``, ``mode``, ``resolution``, ``origin: [x, y, yaw]`` (the world position [m] of the
image's lower-left pixel corner), ``negate``, ``occupied_thresh`` and ``free_thresh``. A pixel's
occupancy is ``occ = 1 - value / 255`` (``value / 255`` with ``negate``). Trinary maps are written
as map_saver does: 0 occupied, 254 free, 205 unknown, with ``free_thresh: 0.196`` so that 205
(occ 0.19608) reads back as unknown; nav2's map_saver writes ``free_thresh: 0.25``, which would
turn its own 205 into free space.

The glass layer is a second map, ``<stem>_glass.yaml`` + ``<stem>_glass.pgm`` (glass black,
everything else white), loadable by map_server as a Nav2 costmap-filter mask. The main YAML
names it under the extra key ``birs_glass`` and keeps the storey under ``birs_storey`` and
``birs_storey_name``; map_server ignores keys it does not know.
"""

from __future__ import annotations

import io
import json
import math
from pathlib import Path
from typing import Any, TypedDict

import numpy as np
import numpy.typing as npt
import yaml
from PIL import Image, UnidentifiedImageError

from birs_core.atomic import write_atomically
from birs_core.mapping.errors import MapFileError
from birs_core.mapping.grid import FREE, OCCUPIED, UNKNOWN, OccupancyGrid

__all__ = ["MapYaml", "read_map", "write_map", "write_preview"]

PIXEL_OCCUPIED = 0
PIXEL_FREE = 254
PIXEL_UNKNOWN = 205
OCCUPIED_THRESH = 0.65
FREE_THRESH = 0.196
MODES = ("trinary", "scale", "raw")


class MapYaml(TypedDict):
    """The keys of a map_server YAML that BIRS reads and writes (``read_map`` checks each)."""

    image: str
    mode: str
    resolution: float
    origin: list[float]  # [x [m], y [m], yaw [rad]]
    negate: int
    occupied_thresh: float
    free_thresh: float


def write_map(grid: OccupancyGrid, directory: Path | str, stem: str) -> Path:
    """Write ``grid`` as ``directory/<stem>.yaml``, ``.pgm`` and the glass layer; returns the YAML's path."""
    if not stem or Path(stem).name != stem or stem in {".", ".."}:
        raise MapFileError(f"map stem {stem!r} must be a plain file name")
    directory = Path(directory)
    pixels = np.full(grid.shape, PIXEL_UNKNOWN, dtype=np.uint8)
    pixels[grid.cells == FREE] = PIXEL_FREE
    pixels[grid.cells == OCCUPIED] = PIXEL_OCCUPIED
    glass = np.where(grid.glass, PIXEL_OCCUPIED, PIXEL_FREE).astype(np.uint8)
    extra = {
        "birs_storey": grid.storey,
        "birs_storey_name": grid.storey_name,
        "birs_glass": f"{stem}_glass.pgm",
    }
    try:
        directory.mkdir(parents=True, exist_ok=True)
        _write_image(directory / f"{stem}_glass.pgm", glass)
        _write_yaml(directory / f"{stem}_glass.yaml", _header(grid, f"{stem}_glass.pgm"), {})
        _write_image(directory / f"{stem}.pgm", pixels)
        path = directory / f"{stem}.yaml"
        _write_yaml(path, _header(grid, f"{stem}.pgm"), extra)
    except OSError as exc:
        raise MapFileError(f"cannot write map {stem!r} to {directory}: {exc}") from exc
    return path


def write_preview(png: bytes, directory: Path | str, stem: str) -> Path:
    """Write a preview's PNG bytes as ``directory/<stem>.png``; returns its path."""
    if not stem or Path(stem).name != stem or stem in {".", ".."}:
        raise MapFileError(f"preview stem {stem!r} must be a plain file name")
    path = Path(directory) / f"{stem}.png"
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        write_atomically(path, png)
    except OSError as exc:
        raise MapFileError(f"cannot write preview {path}: {exc}") from exc
    return path


def read_map(yaml_path: Path | str) -> OccupancyGrid:
    """The occupancy grid of a map_server YAML, by nav2's rules for every ``mode``.

    Values a ``scale`` or ``raw`` map holds between free and occupied are kept as they are (1..99).
    Without a ``birs_glass`` layer the glass layer is all False; without ``birs_storey`` the
    storey is the file's stem.
    """
    path = Path(yaml_path)
    try:
        doc = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        raise MapFileError(f"cannot read map YAML {path}: {exc}") from exc
    meta = _checked(doc, path)
    image_path = path.parent / meta["image"]
    cells = _occupancy(_read_image(image_path), meta)
    glass = np.zeros(cells.shape, dtype=np.bool_)
    glass_name = doc.get("birs_glass")
    if glass_name is not None:
        if not isinstance(glass_name, str):
            raise MapFileError(f"{path}: birs_glass must be an image file name")
        glass = _occupancy(_read_image(path.parent / glass_name), {**meta, "mode": "trinary"}) == OCCUPIED
        if glass.shape != cells.shape:
            raise MapFileError(
                f"{path}: glass layer is {glass.shape[::-1]} pixels, the map {cells.shape[::-1]}"
            )
    return OccupancyGrid(
        storey=str(doc.get("birs_storey", path.stem)),
        storey_name=str(doc.get("birs_storey_name", path.stem)),
        resolution=meta["resolution"],
        origin=(meta["origin"][0], meta["origin"][1]),
        cells=cells,
        glass=glass,
    )


def _header(grid: OccupancyGrid, image: str) -> MapYaml:
    return MapYaml(
        image=image,
        mode="trinary",
        resolution=grid.resolution,
        origin=[grid.origin[0], grid.origin[1], 0.0],
        negate=0,
        occupied_thresh=OCCUPIED_THRESH,
        free_thresh=FREE_THRESH,
    )


def _write_yaml(path: Path, header: MapYaml, extra: dict[str, str]) -> None:
    """One ``key: value`` line each, values as JSON (a subset of YAML that yaml-cpp reads too)."""
    lines = [f"{key}: {json.dumps(value, ensure_ascii=False)}" for key, value in {**header, **extra}.items()]
    write_atomically(path, ("\n".join(lines) + "\n").encode("utf-8"))


def _write_image(path: Path, pixels: npt.NDArray[np.uint8]) -> None:
    """Binary PGM (P5), north row first."""
    buffer = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(pixels[::-1]), mode="L").save(buffer, format="PPM")
    write_atomically(path, buffer.getvalue())


def _read_image(path: Path) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.bool_]]:
    """Shade ``(H, W)`` in 0..1 (channel mean, rows south first) and opacity ``(H, W) bool``."""
    try:
        with Image.open(path) as opened:
            image: Image.Image = opened
            if image.mode not in {"1", "L", "LA", "RGB", "RGBA"}:
                alpha = "A" in image.getbands() or "transparency" in image.info
                image = image.convert("RGBA" if alpha else "RGB")
            bands = image.getbands()
            data = np.asarray(image, dtype=np.float64)
    except (OSError, UnidentifiedImageError) as exc:
        raise MapFileError(f"cannot read map image {path}: {exc}") from exc
    if data.ndim == 2:
        data = data[:, :, None]
    scale = 1.0 if bands == ("1",) else 255.0
    color = data[:, :, [i for i, b in enumerate(bands) if b != "A"]]
    opaque = data[:, :, bands.index("A")] >= 255 if "A" in bands else np.ones(data.shape[:2], dtype=np.bool_)
    return color.mean(axis=2)[::-1] / scale, opaque[::-1]


def _occupancy(
    image: tuple[npt.NDArray[np.float64], npt.NDArray[np.bool_]], meta: MapYaml
) -> npt.NDArray[np.int8]:
    """nav2's ``loadMapFromFile`` per-pixel rules, vectorised; ``(H, W) int8``."""
    shade, opaque = image
    occ = shade if meta["negate"] else 1.0 - shade
    occupied = meta["occupied_thresh"] < occ
    free = occ < meta["free_thresh"]
    if meta["mode"] == "raw":
        value = np.rint(shade * 255)
        return np.where(value <= OCCUPIED, value, UNKNOWN).astype(np.int8)
    if meta["mode"] == "scale":
        span = meta["occupied_thresh"] - meta["free_thresh"]
        middle = np.rint((occ - meta["free_thresh"]) / span * 100.0)
        cells = np.where(occupied, OCCUPIED, np.where(free, FREE, middle))
        return np.where(opaque, cells, UNKNOWN).astype(np.int8)
    return np.where(occupied, OCCUPIED, np.where(free, FREE, UNKNOWN)).astype(np.int8)


def _checked(doc: Any, path: Path) -> MapYaml:
    """The YAML's map_server keys, checked for presence, type and range."""
    if not isinstance(doc, dict):
        raise MapFileError(f"{path}: not a map_server YAML (expected a mapping of keys)")
    missing = [k for k in ("image", "resolution", "origin", "occupied_thresh", "free_thresh") if k not in doc]
    if missing:
        raise MapFileError(f"{path}: missing {', '.join(missing)}")
    image, origin, mode, negate = (
        doc["image"],
        doc["origin"],
        doc.get("mode", "trinary"),
        doc.get("negate", 0),
    )
    numbers = {k: doc[k] for k in ("resolution", "occupied_thresh", "free_thresh")}
    if not isinstance(image, str) or not image:
        raise MapFileError(f"{path}: image must be a file name")
    if mode not in MODES:
        raise MapFileError(f"{path}: mode must be one of {', '.join(MODES)}, got {mode!r}")
    if not isinstance(negate, int):  # bool is an int
        raise MapFileError(f"{path}: negate must be 0 or 1, got {negate!r}")
    if not all(_is_number(v) for v in numbers.values()):
        raise MapFileError(f"{path}: resolution and thresholds must be numbers")
    if not (isinstance(origin, list) and len(origin) == 3 and all(_is_number(v) for v in origin)):
        raise MapFileError(f"{path}: origin must be [x, y, yaw], got {origin!r}")
    if numbers["resolution"] <= 0 or not 0 <= numbers["free_thresh"] < numbers["occupied_thresh"] <= 1:
        raise MapFileError(f"{path}: needs resolution > 0 and 0 <= free_thresh < occupied_thresh <= 1")
    if abs(float(origin[2])) > 1e-9:
        raise MapFileError(f"{path}: a rotated map (origin yaw {origin[2]}) is not supported")
    return MapYaml(
        image=image,
        mode=mode,
        resolution=float(numbers["resolution"]),
        origin=[float(v) for v in origin],
        negate=int(negate),
        occupied_thresh=float(numbers["occupied_thresh"]),
        free_thresh=float(numbers["free_thresh"]),
    )


def _is_number(value: object) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)
