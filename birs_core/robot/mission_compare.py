"""Each mission's scans compared with the model once its bag is closed (issue 23 item 5), off the loop.

The recorder hands every record it keeps to :meth:`Comparer.submit` (on the bag's writer thread,
once the bag is closed and the record appended); one worker thread of its own reads the bag
(``robot/bag_scans.py``), compares its scans with the model (``inspection/compare.py``), writes
``report.json`` and ``deviations.bcf`` into the mission's bag folder and publishes a ``compared``
event saying in plain words what differs. The control loop never waits for it, nor does the
next mission's record. A mission without scans (no bag, an empty one, or bags off with
``--bag-max-mb 0``) gets no comparison; one that fails is one error event.

:meth:`Comparer.reply` answers ``birs/<id>/deviations``: the report of the last mission compared,
or of the one named (kept in memory for the last few, else read back from its bag folder), with
its BCF file in base64 when asked, up to :data:`MAX_BCF` bytes.
"""

from __future__ import annotations

import base64
import json
import queue
import threading
from collections import OrderedDict
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from birs_core.bim.model import Building
from birs_core.errors import BirsError
from birs_core.inspection.compare import CompareConfig, StoreyModel, compare_scans
from birs_core.inspection.errors import NoScans
from birs_core.protocol import messages as msg
from birs_core.robot.errors import CommandError, excerpt
from birs_core.robot.mission_record import MissionRecord, MissionRecordError, read_missions
from birs_core.robot.publications import Announce

__all__ = ["MAX_BCF", "Comparer", "deviations_words"]

MAX_BCF = 8 * 1024 * 1024  # bytes of a BCF file a reply carries at most (base64: a third more)
KEEP = 8  # missions whose report and BCF file stay in memory
REPORT = "report.json"
BCF = "deviations.bcf"


def _plural(n: int, word: str) -> str:
    return f"{n} {word}" if n == 1 else f"{n} {word}s"


def deviations_words(document: dict[str, Any]) -> str:
    """What differs, in plain words, from a ``report.json`` document.

    >>> deviations_words({"rooms": [{"room": "SALLE 103", "unexpected": [{}], "missing": []},
    ...     {"room": "BUREAU 101", "unexpected": [], "missing": [{"wall_name": "Cloison", "length_m": 3.42}]}]})
    'SALLE 103: 1 unexpected object; BUREAU 101: wall Cloison missing over 3.4 m'
    >>> deviations_words({"rooms": [{"room": "A", "unexpected": [], "missing": []}]})
    'nothing differs from the model in the room scanned'
    """
    rooms: list[dict[str, Any]] = document["rooms"]
    parts = []
    for room in rooms:
        said = [_plural(len(room["unexpected"]), "unexpected object")] if room["unexpected"] else []
        said += [
            f"wall {m['wall_name'] or m.get('wall', '')} missing over {m['length_m']:.1f} m"
            for m in room["missing"]
        ]
        if said:
            parts.append(f"{room['room']}: {', '.join(said)}")
    if parts:
        return "; ".join(parts)
    scanned = "the room scanned" if len(rooms) == 1 else f"the {len(rooms)} rooms scanned"
    return f"nothing differs from the model in {scanned}"


def _reply_of(document: dict[str, Any]) -> msg.DeviationsReply:
    """The reply's part of a ``report.json`` document (``inspection/report.py``), checked against its schema."""
    reply = {
        "v": msg.VERSION,
        "mission": document["mission"],
        "tolerance_m": document["tolerance_m"],
        "rooms": [
            {
                "room": r["room"],
                "global_id": r["global_id"],
                "storey": r["storey"],
                "coverage": r["coverage"],
                "unexpected": [
                    {"center": u["center"], "area_m2": u["area_m2"], "size_m": u["size_m"]}
                    for u in r["unexpected"]
                ],
                "missing": [
                    {
                        "wall": m["wall"],
                        "wall_name": m["wall_name"],
                        "length_m": m["length_m"],
                        "center": m["center"],
                    }
                    for m in r["missing"]
                ],
            }
            for r in document["rooms"]
        ],
    }
    return msg.check(reply, msg.DeviationsReply)


@dataclass(frozen=True, slots=True)
class _Report:
    reply: msg.DeviationsReply  # without the BCF file
    bcf: Path  # deviations.bcf


class Comparer:
    """The comparisons of one robot's missions: a worker thread and the reports it made.

    ``missions`` is the missions file (bag folders are relative to its folder); ``announce``
    publishes the ``compared`` event or the error of a comparison that failed.
    """

    def __init__(
        self, building: Building, missions: Path, announce: Announce, config: CompareConfig | None = None
    ) -> None:
        self._building = building
        self._missions = missions
        self._announce = announce
        self._config = config or CompareConfig()
        self._queue: queue.SimpleQueue[MissionRecord | None] = queue.SimpleQueue()
        self._lock = threading.Lock()
        self._reports: OrderedDict[str, _Report] = OrderedDict()  # the newest last
        self._thread: threading.Thread | None = None

    def submit(self, record: MissionRecord) -> None:
        """Compare ``record``'s scans on the worker thread (started on first use); any thread, microseconds."""
        bag = record.bag
        if bag is None or bag.messages == 0 or not bag.rooms or bag.closed == "not written":
            return  # nothing sensed in a room: nothing to compare
        with self._lock:
            if self._thread is None:
                self._thread = threading.Thread(target=self._work, name="birs-compare", daemon=True)
                self._thread.start()
        self._queue.put(record)

    def close(self, timeout: float = 10.0) -> None:
        """Let the comparisons submitted finish (at most ``timeout`` [s]), then end the worker."""
        thread = self._thread
        if thread is not None:
            self._queue.put(None)
            thread.join(timeout)

    # -- the worker thread ------------------------------------------------------------------------

    def _work(self) -> None:
        while (record := self._queue.get()) is not None:
            try:
                self._compare(record)
            except NoScans:
                continue  # stopped before its first scan: nothing sensed to compare, and nothing wrong
            except BirsError as exc:
                self._fail(record, str(exc))
            except Exception as exc:  # a bug must not end the worker, nor print a traceback
                self._fail(record, f"{type(exc).__name__}: {exc}")

    def _fail(self, record: MissionRecord, why: str) -> None:
        self._announce(
            "error", f"mission {record.mission_id} could not be compared with the model: {why}",
            command_id=record.command_id,
        )  # fmt: skip

    def _compare(self, record: MissionRecord) -> None:
        from birs_core.inspection.bcf_export import deviations_bcf
        from birs_core.inspection.report import Picture, report_document, storey_picture
        from birs_core.inspection.scans import model_fingerprint
        from birs_core.robot.bag_scans import scans_from_bag

        assert record.bag is not None
        building = self._building
        log = scans_from_bag(record, self._missions, model_fingerprint(building))
        models: dict[str, StoreyModel] = {}
        comparison = compare_scans(building, log, self._config, models)
        pictures: dict[str, Picture] = {
            storey: storey_picture(m.grid, building, comparison) for storey, m in models.items()
        }
        document = report_document(comparison, building)
        document["mission"] = record.mission_id
        folder = self._missions.parent / record.bag.path
        try:
            (folder / REPORT).write_text(
                json.dumps(document, ensure_ascii=False, indent=1) + "\n", encoding="utf-8"
            )
            (folder / BCF).write_bytes(deviations_bcf(comparison, building, pictures))
        except OSError as exc:
            raise CommandError(f"{folder}: the report cannot be written: {exc.strerror or exc}") from None
        report = _Report(_reply_of(document), folder / BCF)
        with self._lock:
            self._reports[record.mission_id] = report
            self._reports.move_to_end(record.mission_id)
            while len(self._reports) > KEEP:
                self._reports.popitem(last=False)
        self._announce(
            "compared",
            f"mission {record.mission_id}: {deviations_words(document)}",
            command_id=record.command_id,
        )

    # -- birs/<id>/deviations (Zenoh's threads) ---------------------------------------------------

    def reply(self, request: msg.DeviationsQuery | None) -> msg.DeviationsReply:
        """The report of ``request``'s mission (default: the last compared), or :class:`CommandError` saying why not."""
        mission = None if request is None else request.get("mission")
        report = self._report(mission)
        reply: msg.DeviationsReply = {**report.reply}
        if request is not None and request.get("bcf", False):
            try:
                size = report.bcf.stat().st_size
                if size > MAX_BCF:
                    reply["bcf_omitted"] = (
                        f"the BCF file is {size} bytes, more than a reply carries ({MAX_BCF})"
                    )
                else:
                    reply["bcf"] = base64.b64encode(report.bcf.read_bytes()).decode("ascii")
            except OSError as exc:
                reply["bcf_omitted"] = f"the BCF file cannot be read: {exc.strerror or exc}"
        return reply

    def _report(self, mission: str | None) -> _Report:
        with self._lock:
            if mission is None and self._reports:
                return next(reversed(self._reports.values()))
            if mission is not None and mission in self._reports:
                return self._reports[mission]
        try:
            records = read_missions(self._missions).records
        except MissionRecordError as exc:
            raise CommandError(str(exc)) from None
        if mission is None:  # after a restart: the newest mission with a report in its folder
            for record in reversed(records):
                if record.bag is not None and (self._missions.parent / record.bag.path / REPORT).is_file():
                    return self._read(record)
            raise CommandError("no mission has been compared with the model yet", "mission")
        found = next((r for r in reversed(records) if r.mission_id == mission), None)
        if found is None:
            raise CommandError(f"unknown mission {excerpt(mission)}", "mission")
        bag = found.bag
        if bag is None or bag.messages == 0 or not bag.rooms or bag.closed == "not written":
            raise CommandError(f"mission {mission} recorded no scans: nothing was compared", "mission")
        if not (self._missions.parent / bag.path / REPORT).is_file():
            raise CommandError(f"mission {mission} is not compared with the model yet", "mission")
        return self._read(found)

    def _read(self, record: MissionRecord) -> _Report:
        """The report kept in ``record``'s bag folder; a damaged one is a :class:`CommandError`."""
        assert record.bag is not None
        folder = self._missions.parent / record.bag.path
        try:
            text = (folder / REPORT).read_bytes()
            if len(text) > msg.LIMITS["deviations_reply"].payload_bytes or msg.nested_too_deep(text):
                raise ValueError("too large")
            reply = _reply_of(json.loads(text))
        except (OSError, ValueError, KeyError, TypeError, BirsError) as exc:
            raise CommandError(
                f"the report of mission {record.mission_id} cannot be read: {excerpt(str(exc))}"
            ) from None
        return _Report(reply, folder / BCF)
