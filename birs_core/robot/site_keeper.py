"""The site status and the weights in force, and the files that keep them across a restart.

:class:`SiteKeeper` holds one :class:`~birs_core.topology.site_plan.SiteWeights` (the site
overrides, the weights and the topological map weighed with them) and replaces it whole under
one lock, so a query reads the current one without waiting for the loop. Every change is saved
before it is planned with or acknowledged (what the robot acts on is never ahead of what
survives a crash): a ``cmd/site`` edit, or a burst of them saved once (:meth:`SiteKeeper.set_site_many`),
to the site file; a ``cmd/weights``, or the last of a burst, to the weights file. The rooms a
mission scanned are dated today (:meth:`SiteKeeper.record_scans`); a site file that cannot be
written then is one error event: the dates wait in memory and the write is retried with backoff
(:data:`SAVE_RETRY`, :meth:`SiteKeeper.retry_save`), and once more when the robot closes.
"""

from __future__ import annotations

import dataclasses
import datetime as dt
import math
import os
import sys
import tempfile
import threading
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path

from birs_core.atomic import remove_stale_temporaries, write_atomically
from birs_core.bim.errors import SiteStatusError
from birs_core.bim.model import Building, Space, SpaceStatus
from birs_core.bim.site_file import load_site_status, save_site_status, weights_path_beside
from birs_core.bim.site_status import parse_scan_date, with_scan
from birs_core.errors import BirsError
from birs_core.protocol import messages as msg
from birs_core.robot.commands import MAX_NAME, Resolve
from birs_core.robot.errors import CommandError, RobotConfigError
from birs_core.robot.publications import Announce
from birs_core.topology.site_plan import SiteWeights, weigh_site
from birs_core.topology.weights import WeightsConfig
from birs_core.topology.weights_file import dump_weights, load_weights

__all__ = ["SAVE_RETRY", "SiteKeeper", "check_writable", "saved_weights", "weights_path_beside"]

SAVE_RETRY = (1.0, 60.0)  # first and longest wait between two attempts to write the site file [s]


class SiteKeeper:
    """One robot's site status and weights (any thread); see the module docstring.

    Loads the site file (``site_path``, when it exists) and the weights (:func:`saved_weights`).
    ``today`` dates the scans, ``clock`` (wall clock [s]) times the retries, ``record_scans``
    says whether missions date rooms at all; ``announce`` publishes the acknowledgements and
    errors, and ``resolve`` finds the room an edit names.
    """

    def __init__(
        self,
        building: Building,
        site_path: Path,
        weights_path: Path,
        *,
        weights_given: bool,
        today: Callable[[], dt.date],
        clock: Callable[[], float],
        record_scans: bool,
        announce: Announce,
        resolve: Resolve,
    ) -> None:
        self._building = building
        self.site_path = site_path
        self.weights_path = weights_path
        self._today = today
        self._clock = clock
        self._record = record_scans
        self._announce = announce
        self._resolve = resolve
        overrides = load_site_status(site_path) if site_path.is_file() else {}
        weights_config = saved_weights(weights_path, given=weights_given)
        self._lock = threading.Lock()
        self._site = self._weigh(overrides, weights_config)
        self._unsaved: dict[str, SpaceStatus] | None = None  # site overrides the site file lacks
        self._unsaved_rooms: set[str] = set()  # GlobalIds dated but not saved yet
        self._save_delay = SAVE_RETRY[0]
        self._save_at = math.inf  # wall-clock time of the next attempt [s]

    @property
    def site(self) -> SiteWeights:
        """The site status and weights in force (a snapshot: replaced whole, never changed)."""
        return self._site

    # -- weights (the transports' threads) ----------------------------------------------------------

    def set_weights(self, command: msg.WeightsCommand) -> None:
        """Replace the weights; acknowledged once in force."""
        self._commit_weights(msg.weights_config(command["weights"]), command.get("id"))

    def set_weights_many(self, commands: Sequence[msg.WeightsCommand]) -> None:
        """Weights commands taken together (a burst): the last valid one is saved and put in force,
        the earlier valid ones acknowledged as replaced by it, each invalid one an error event."""
        valid: list[tuple[WeightsConfig, msg.CommandId | None]] = []
        for command in commands:
            try:
                valid.append((msg.weights_config(command["weights"]), command.get("id")))
            except BirsError as exc:
                self._announce("error", str(exc), command_id=command.get("id"), command="weights",
                               field=getattr(exc, "field", ""))  # fmt: skip
        for _, command_id in valid[:-1]:
            self._announce("ack", "weights replaced by a later weights command before they were saved",
                           command_id=command_id, command="weights")  # fmt: skip
        if valid:
            try:
                self._commit_weights(*valid[-1])
            except BirsError as exc:
                self._announce("error", str(exc), command_id=valid[-1][1], command="weights", field="weights")

    def _commit_weights(self, config: WeightsConfig, command_id: msg.CommandId | None) -> None:
        with self._lock:
            try:  # saved before the acknowledgement: a restart restores them
                write_atomically(self.weights_path, dump_weights(config).encode("utf-8"))
            except OSError as exc:
                raise CommandError(
                    f"{self.weights_path}: cannot write the weights file: {exc.strerror or exc}; "
                    "the weights in force are unchanged",
                    "weights",
                ) from exc
            self._site = self._weigh(self._site.overrides, config)
        self._announce(
            "ack", f"weights replaced (saved to {self.weights_path.name})", command_id=command_id, command="weights"
        )

    # -- site edits (the transports' threads) -------------------------------------------------------

    def set_site(self, command: msg.SiteCommand) -> None:
        """Edit one room's site status: saved to the site file, then planned with, then acknowledged."""
        with self._lock:
            base = self._site_base()
            space, new = self._site_edit(command, base)
            self._commit_site({**base, space.global_id: new})  # before the acknowledgement
        self._site_ack(command, space, new)

    def set_site_many(self, commands: Sequence[msg.SiteCommand]) -> None:
        """Site edits taken together (a burst), in order: saved once and planned with once, then each
        acknowledged; an edit that cannot be made is an error event naming it and leaves the others.

        One save and one re-weighing for the lot is what lets the robot take a flood of edits at
        the rate they come, so that a stop behind them never waits (docs/protocol.md, "Floods").
        """
        done: list[tuple[msg.SiteCommand, Space, SpaceStatus]] = []
        with self._lock:
            base = self._site_base()
            for command in commands:
                try:
                    space, new = self._site_edit(command, base)
                except CommandError as exc:
                    self._announce("error", str(exc), command_id=command.get("id"), command="site", field=exc.field)
                    continue
                base[space.global_id] = new
                done.append((command, space, new))
            if not done:
                return
            try:
                self._commit_site(base)
            except BirsError as exc:
                for command, _, _ in done:
                    self._announce("error", str(exc), command_id=command.get("id"), command="site")
                return
        for command, space, new in done:
            self._site_ack(command, space, new)

    def _site_base(self) -> dict[str, SpaceStatus]:
        """The site overrides edits start from (those not saved yet, if a write failed); the caller holds ``_lock``."""
        return dict(self._site.overrides if self._unsaved is None else self._unsaved)

    def _site_edit(self, command: msg.SiteCommand, base: Mapping[str, SpaceStatus]) -> tuple[Space, SpaceStatus]:
        """The room ``command`` edits and its new status on top of ``base``; CommandError naming the field."""
        space = self._resolve(command["room"], "room")
        description = command.get("hazard_description", "")
        if len(description) > MAX_NAME:
            raise CommandError(
                f"hazard_description: {len(description)} characters, at most {MAX_NAME}", "hazard_description"
            )
        new = base.get(space.global_id, self._site.status[space.global_id])
        if "hazard" in command:
            description = command.get("hazard_description", new.hazard_description) if command["hazard"] else ""
            new = dataclasses.replace(new, hazard=command["hazard"], hazard_description=description)
        elif "hazard_description" in command:
            new = dataclasses.replace(new, hazard_description=command["hazard_description"])
        if "last_scan_date" in command:
            day = command["last_scan_date"]
            try:  # the one check birs site set makes too
                parsed = None if day is None else parse_scan_date(day, self._today())
            except SiteStatusError as exc:
                raise CommandError(f"last_scan_date: {exc}", "last_scan_date") from None
            new = dataclasses.replace(new, last_scan_date=parsed)
        return space, new

    def _site_ack(self, command: msg.SiteCommand, space: Space, new: SpaceStatus) -> None:
        self._announce(
            "ack",
            f"{space.display_name}: hazard {'on' if new.hazard else 'off'}, last scan "
            f"{new.last_scan_date.isoformat() if new.last_scan_date else 'never'} (saved to {self.site_path.name})",
            command_id=command.get("id"),
            command="site",
            room=space.display_name,
        )

    # -- scan dates (the loop thread) ---------------------------------------------------------------

    def record_scans(self, goal_id: msg.CommandId | None, scanned: Sequence[str], room: str | None) -> None:
        """Date the rooms ``scanned`` (GlobalIds) as scanned today: saved first, then announced (in ``room``).

        The paper's missions collect data on the way, and stale rooms weigh less so that later
        missions pass through them (w_s); the dates are what keeps that loop going. Every room
        scanned is named, also one already dated today (a round's rooms are each seen scanned).
        """
        if not self._record or not scanned:
            return
        with self._lock:
            site = self._site
            base = site.overrides if self._unsaved is None else self._unsaved
            before = {**site.status, **base}
            dated = dict(before)
            for space_id in scanned:
                dated = with_scan(dated, space_id, self._today())
            changed = {gid: s for gid, s in dated.items() if s != before.get(gid)}
            if not changed:
                self._announce(
                    "scanned",
                    f"scanned {self._today().isoformat()}: {', '.join(self._names_of(set(scanned)))} "
                    "(already dated today)",
                    command_id=goal_id,
                    room=room,
                )
                return
            try:
                self._commit_site({**base, **changed})
            except SiteStatusError as exc:
                first = self._unsaved is None
                self._defer_save({**base, **changed}, changed)
                if not first:
                    return  # already announced; the retries go on
                self._announce(
                    "error",
                    f"{exc}; the scan dates of {', '.join(self._names_of(changed))} are kept and the "
                    f"write retried (first in {SAVE_RETRY[0]:g} s, then at most every {SAVE_RETRY[1]:g} s)",
                    command_id=goal_id,
                    command=None if goal_id is None else "goal",
                )
                return
        self._announce(
            "scanned",
            f"scanned {self._today().isoformat()}: {', '.join(self._names_of(set(scanned)))} "
            f"(saved to {self.site_path.name})",
            command_id=goal_id,
            room=room,
        )

    def retry_save(self, room: str | None) -> None:
        """Write the site overrides a failed write left in memory, when their backoff is over (loop thread)."""
        if self._unsaved is None or self._clock() < self._save_at:
            return
        with self._lock:
            overrides, rooms = self._unsaved, self._unsaved_rooms
            if overrides is None:
                return
            try:
                self._commit_site(overrides)
            except SiteStatusError:
                self._save_delay = min(2.0 * self._save_delay, SAVE_RETRY[1])
                self._save_at = self._clock() + self._save_delay
                return
        self._announce(
            "scanned",
            f"scanned: {', '.join(self._names_of(rooms))} (saved to {self.site_path.name} on a retry)",
            room=room,
        )

    def flush(self) -> None:
        """Write what the site file lacks, if a write failed (the robot closes); a failure is printed."""
        with self._lock:
            if self._unsaved is not None:
                try:
                    save_site_status(self.site_path, self._unsaved, self._names())
                except SiteStatusError as exc:
                    print(f"birs robot: {exc}", file=sys.stderr)

    # -- the site file ------------------------------------------------------------------------------

    def _weigh(self, overrides: dict[str, SpaceStatus], weights_config: WeightsConfig) -> SiteWeights:
        return weigh_site(self._building, overrides, weights_config, self._today())

    def _commit_site(self, overrides: dict[str, SpaceStatus]) -> None:
        """Save ``overrides`` to the site file, then plan with them; the caller holds ``_lock``.

        Saved first: what the robot acts on is never ahead of what survives a crash.
        """
        save_site_status(self.site_path, overrides, self._names())
        self._site = self._weigh(overrides, self._site.weights_config)
        self._unsaved, self._unsaved_rooms = None, set()

    def _defer_save(self, overrides: dict[str, SpaceStatus], dated: Mapping[str, SpaceStatus]) -> None:
        """Keep ``overrides`` for a later write; the caller holds ``_lock``."""
        if self._unsaved is None:
            self._save_delay = SAVE_RETRY[0]
        self._unsaved = overrides
        self._unsaved_rooms |= set(dated)
        self._save_at = self._clock() + self._save_delay

    def _names(self) -> dict[str, str]:
        return {s.global_id: s.display_name for s in self._building.spaces}

    def _names_of(self, gids: Mapping[str, object] | set[str]) -> list[str]:
        return sorted(self._building.space(gid).display_name for gid in gids)


def saved_weights(path: Path, *, given: bool) -> WeightsConfig:
    """The weights a robot starts with: the file at ``path`` when ``given`` or saved by ``cmd/weights``, else the paper's.

    First removes the temporary files a ``cmd/weights`` killed mid-write left beside ``path``, as
    :func:`~birs_core.bim.site_file.load_site_status` does for the site file (both with
    :func:`~birs_core.atomic.remove_stale_temporaries`); also when that write was the first and
    left no file, which would otherwise keep its orphan for good.
    """
    remove_stale_temporaries(path)
    return load_weights(path) if given or path.is_file() else WeightsConfig()


def check_writable(path: Path, what: str) -> None:
    """Refuse at start a ``path`` the robot could not write later: a directory, a missing or read-only folder."""
    if path.is_dir():
        raise RobotConfigError(f"{path}: the {what} is a directory")
    folder = path.parent
    if not folder.is_dir():
        raise RobotConfigError(f"{path}: the {what}'s folder {folder} does not exist")
    try:
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as exc:
        raise RobotConfigError(f"{path}: cannot write the {what} in {folder}: {exc.strerror or exc}") from exc
    if path.exists() and not os.access(path, os.W_OK):
        raise RobotConfigError(f"{path}: the {what} is read-only")
