"""The site file: the supervisor's site status beside the model, ``<stem>.site.json``.

It holds only the spaces someone set with ``birs site set`` (or the dashboard); every other space
keeps what its IFC ``BIRS_SiteStatus`` says (see ``bim.site_status.effective_status``). The file
is JSON keyed by GlobalId, because room names change and GlobalIds do not; ``name`` is only
there for the person reading the file and is ignored on load::

    {"v": 1,
     "spaces": {"2O2Fr$t4X7Zf8NOew3FLOH": {"name": "SALLE DE REUNION 106",
                                           "last_scan_date": "2026-12-01",
                                           "hazard": false,
                                           "hazard_description": ""}}}

A missing field takes its default (never scanned, no hazard); an unknown field, a wrong type or
a bad date is an error naming it, because a typo (``"hazzard": true``) silently ignored would
send the robot into a hazard; errors quote at most a short excerpt of what the file holds. Writes
are atomic (:func:`birs_core.atomic.write_atomically`): a crash or a full disk leaves the old
file, never half a file, and the temporary files of a writer killed mid-write are removed by the
next :func:`load_site_status` (see :func:`birs_core.atomic.remove_stale_temporaries`).
"""

from __future__ import annotations

import contextlib
import datetime as dt
import hashlib
import json
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any, TypedDict

from birs_core.atomic import remove_stale_temporaries, write_atomically
from birs_core.bim.errors import SiteStatusError
from birs_core.bim.model import SpaceStatus
from birs_core.excerpt import excerpt, shorten

__all__ = [
    "SITE_FILE_VERSION",
    "SiteFile",
    "SiteFileEntry",
    "beside_site_file",
    "decode_site_status",
    "default_site_path",
    "encode_site_status",
    "load_site_status",
    "save_site_status",
    "weights_path_beside",
]

SITE_FILE_VERSION = 1
"""The ``v`` this module writes and the only one it reads."""

MAX_SITE_FILE_BYTES = 64 * 1024 * 1024
"""The largest site file read; 100 000 rooms take about 20 MB."""


class SiteFileEntry(TypedDict, total=False):
    """One space in the site file; every field is optional on load."""

    name: str  # display name, for people only
    last_scan_date: str | None  # ISO YYYY-MM-DD, or null when never scanned
    hazard: bool
    hazard_description: str


class SiteFile(TypedDict):
    """The whole site file."""

    v: int
    spaces: dict[str, SiteFileEntry]


_ENTRY_FIELDS = frozenset(SiteFileEntry.__annotations__)
_FILE_FIELDS = frozenset(SiteFile.__annotations__)


def default_site_path(model_path: Path) -> Path:
    """Where the site file of a model lives: beside it, ``<stem>.site.json``, when BIRS may write there.

    An IFC and the XML database exported from it share one site file when they share a stem. Two
    exceptions, so that a hazard set in one place never changes plans elsewhere:

    - the sample building cached in ``~/.cache/birs`` is shared by every checkout, so its site
      file is kept in the checkout's own ``.birs/`` folder (the per-user data folder when BIRS runs
      from an installed package);
    - a model in a folder BIRS cannot write keeps its site file in the per-user data folder
      (``$XDG_DATA_HOME/birs/site``, else ``~/.local/share/birs/site``), named after the model's
      stem and a hash of its full path, so two models with one name do not share it.

    Those two folders are created when missing (the site file is written atomically beside itself).

    >>> default_site_path(Path("/site/tour-b.ifc")).as_posix()
    '/site/tour-b.site.json'
    """
    name = f"{model_path.stem}.site.json"
    folder = model_path.resolve().parent
    if folder == Path.home().resolve() / ".cache" / "birs":  # the shared sample cache
        checkout = Path(__file__).resolve().parents[2]
        if (checkout / "pyproject.toml").is_file() and os.access(checkout, os.W_OK):
            return _made(checkout / ".birs") / name
        return _made(_user_site_folder()) / name
    if folder.is_dir() and not os.access(folder, os.W_OK | os.X_OK):
        digest = hashlib.sha1(str(model_path.resolve()).encode("utf-8"), usedforsecurity=False).hexdigest()[
            :10
        ]
        return _made(_user_site_folder()) / f"{model_path.stem}-{digest}.site.json"
    return model_path.with_name(name)


def beside_site_file(site_path: Path, suffix: str) -> Path:
    """A robot's other file beside its site file: ``x.site.json`` → ``x<suffix>`` (the weights, the missions).

    >>> beside_site_file(Path("/site/tour-b.site.json"), ".missions.jsonl").as_posix()
    '/site/tour-b.missions.jsonl'
    >>> beside_site_file(Path("/site/robot-2.json"), ".weights.toml").as_posix()
    '/site/robot-2.weights.toml'
    """
    name = site_path.name
    stem = name[: -len(".site.json")] if name.endswith(".site.json") else site_path.stem
    return site_path.with_name(f"{stem}{suffix}")


def weights_path_beside(site_path: Path) -> Path:
    """Where a robot's ``cmd/weights`` saves the weights when ``--weights`` is not given: beside the site file.

    >>> weights_path_beside(Path("/site/tour-b.site.json")).as_posix()
    '/site/tour-b.weights.toml'
    """
    return beside_site_file(site_path, ".weights.toml")


def _user_site_folder() -> Path:
    """The per-user data folder for site files: ``$XDG_DATA_HOME/birs/site`` or ``~/.local/share/birs/site``."""
    base = os.environ.get("XDG_DATA_HOME")
    return (Path(base) if base else Path.home() / ".local" / "share") / "birs" / "site"


def _made(folder: Path) -> Path:
    """``folder``, created if missing (an error is left to the first write, which names it)."""
    with contextlib.suppress(OSError):
        folder.mkdir(parents=True, exist_ok=True)
    return folder


def encode_site_status(status: Mapping[str, SpaceStatus], names: Mapping[str, str] | None = None) -> SiteFile:
    """The JSON document for ``status``; ``names`` maps GlobalIds to display names."""
    names = names or {}
    spaces: dict[str, SiteFileEntry] = {}
    for gid, st in status.items():
        spaces[gid] = {
            "name": names.get(gid, gid),
            "last_scan_date": None if st.last_scan_date is None else st.last_scan_date.isoformat(),
            "hazard": st.hazard,
            "hazard_description": st.hazard_description,
        }
    return {"v": SITE_FILE_VERSION, "spaces": spaces}


def decode_site_status(document: object, where: str = "site file") -> dict[str, SpaceStatus]:
    """Check a parsed site file field by field and return its statuses.

    ``where`` prefixes every error message (the file's path).

    >>> decode_site_status({"v": 1, "spaces": {"A": {"hazard": True}}})
    {'A': SpaceStatus(last_scan_date=None, hazard=True, hazard_description='')}
    """
    if not isinstance(document, dict):
        raise SiteStatusError(f"{where}: expected a JSON object at the top, found {_json_type(document)}")
    extra = sorted(set(document) - _FILE_FIELDS)
    if extra:
        raise SiteStatusError(f"{where}: unknown top-level field(s) {_names(extra)}")
    version = document.get("v")
    if version != SITE_FILE_VERSION or isinstance(version, bool):
        raise SiteStatusError(f"{where}: field 'v' must be {SITE_FILE_VERSION}, found {excerpt(version)}")
    spaces = document.get("spaces", {})
    if not isinstance(spaces, dict):
        raise SiteStatusError(f"{where}: field 'spaces' must be an object, found {_json_type(spaces)}")
    return {gid: _decode_entry(entry, f"{where}: spaces[{excerpt(gid)}]") for gid, entry in spaces.items()}


def _decode_entry(entry: object, where: str) -> SpaceStatus:
    if not isinstance(entry, dict):
        raise SiteStatusError(f"{where}: expected an object, found {_json_type(entry)}")
    extra = sorted(set(entry) - _ENTRY_FIELDS)
    if extra:
        raise SiteStatusError(
            f"{where}: unknown field(s) {_names(extra)}; expected {', '.join(sorted(_ENTRY_FIELDS))}"
        )
    name = entry.get("name", "")
    if not isinstance(name, str):
        raise SiteStatusError(f"{where}.name: expected a string, found {_json_type(name)}")
    raw_date = entry.get("last_scan_date")
    scan: dt.date | None = None
    if raw_date is not None:
        if not isinstance(raw_date, str):
            raise SiteStatusError(
                f'{where}.last_scan_date: expected "YYYY-MM-DD" or null, found {_json_type(raw_date)}'
            )
        try:
            if len(raw_date) != 10:
                raise ValueError(raw_date)
            scan = dt.date.fromisoformat(raw_date)
        except ValueError:
            raise SiteStatusError(
                f'{where}.last_scan_date: {excerpt(raw_date)} is not a date "YYYY-MM-DD"'
            ) from None
    hazard = entry.get("hazard", False)
    if not isinstance(hazard, bool):
        raise SiteStatusError(f"{where}.hazard: expected true or false, found {_json_type(hazard)}")
    description = entry.get("hazard_description", "")
    if not isinstance(description, str):
        raise SiteStatusError(
            f"{where}.hazard_description: expected a string, found {_json_type(description)}"
        )
    return SpaceStatus(last_scan_date=scan, hazard=hazard, hazard_description=description)


def _json_type(value: object) -> str:
    names: dict[type, str] = {dict: "an object", list: "an array", str: "a string", bool: "a boolean"}
    if value is None:
        return "null"
    if isinstance(value, bool):
        return f"a boolean ({json.dumps(value)})"
    if isinstance(value, int | float):
        return f"a number ({excerpt(value)})"
    return names.get(type(value), type(value).__name__)


def _names(names: list[str], shown: int = 5) -> str:
    """Field names for a message: a few excerpts, then how many more."""
    more = f" and {len(names) - shown} more" if len(names) > shown else ""
    return ", ".join(excerpt(n) for n in names[:shown]) + more


def load_site_status(path: Path) -> dict[str, SpaceStatus]:
    """The statuses in the site file at ``path``; ``{}`` when there is no file yet.

    First removes the temporary files a writer of ``path`` killed mid-write left beside it.
    """
    remove_stale_temporaries(path)
    try:
        with path.open("rb") as handle:
            raw = handle.read(MAX_SITE_FILE_BYTES + 1)
    except FileNotFoundError:
        return {}
    except OSError as exc:
        raise SiteStatusError(f"{path}: cannot read the site file: {exc.strerror or exc}") from exc
    if len(raw) > MAX_SITE_FILE_BYTES:
        raise SiteStatusError(
            f"{path}: the site file is larger than {MAX_SITE_FILE_BYTES} bytes: not a site file"
        )
    try:
        document: Any = json.loads(raw.decode("utf-8"))
    except UnicodeDecodeError as exc:
        raise SiteStatusError(f"{path}: the site file is not UTF-8 text (byte {exc.start})") from exc
    except json.JSONDecodeError as exc:
        raise SiteStatusError(
            f"{path}: the site file is not valid JSON: {exc.msg} at line {exc.lineno} column {exc.colno}"
        ) from exc
    except RecursionError:  # arrays nested thousands deep: no site file looks like that
        raise SiteStatusError(
            f"{path}: the site file is not a site file: its JSON is nested too deeply"
        ) from None
    except ValueError as exc:  # an integer of thousands of digits, beyond Python's conversion limit
        raise SiteStatusError(f"{path}: the site file is not valid JSON: {shorten(str(exc))}") from exc
    return decode_site_status(document, str(path))


def save_site_status(
    path: Path, status: Mapping[str, SpaceStatus], names: Mapping[str, str] | None = None
) -> None:
    """Write ``status`` to the site file at ``path`` atomically.

    ``names`` (GlobalId to display name) fills the human-readable ``name`` of each entry; the
    GlobalId stands in where it has none.
    """
    text = json.dumps(encode_site_status(status, names), indent=2, ensure_ascii=False) + "\n"
    try:
        write_atomically(path, text.encode("utf-8"))
    except OSError as exc:
        raise SiteStatusError(f"{path}: cannot write the site file: {exc.strerror or exc}") from exc
