"""Hostile site files and interrupted site writes: one-line errors, no orphan temporary files."""

from __future__ import annotations

import datetime as dt
import json
import os
import signal
import time
from pathlib import Path

import pytest

from birs_core.atomic import atomic_output, remove_stale_temporaries, temporary_name
from birs_core.bim.errors import SiteStatusError
from birs_core.bim.model import SpaceStatus
from birs_core.bim.site_file import load_site_status, save_site_status
from birs_core.bim.site_status import parse_scan_date
from birs_core.cli import main

TODAY = dt.date(2026, 12, 13)
KILLS = 20  # kill -9 during a write, as often as the fault injection


def _statuses(n: int, day: int) -> dict[str, SpaceStatus]:
    return {f"GID{i:05d}": SpaceStatus(dt.date(2026, 12, day), i % 2 == 0, "Ponçage" * 20) for i in range(n)}


@pytest.mark.parametrize("depth", [10_000, 100_000])
def test_a_site_file_nested_deeply_is_one_error(tmp_path: Path, depth: int) -> None:
    path = tmp_path / "deep.site.json"
    path.write_text("[" * depth + "]" * depth, encoding="utf-8")
    with pytest.raises(SiteStatusError, match="nested too deeply"):
        load_site_status(path)


def test_a_site_file_with_a_huge_integer_is_one_error(tmp_path: Path) -> None:
    path = tmp_path / "big.site.json"
    path.write_text('{"v": ' + "9" * 5000 + "}", encoding="utf-8")
    with pytest.raises(SiteStatusError, match="not valid JSON"):
        load_site_status(path)


def test_site_file_errors_quote_only_an_excerpt_of_a_huge_value(tmp_path: Path) -> None:
    path = tmp_path / "long.site.json"
    huge = "x" * 1_000_000
    path.write_text(json.dumps({"v": 1, "spaces": {huge: {"last_scan_date": huge}}}), encoding="utf-8")
    with pytest.raises(SiteStatusError) as caught:
        load_site_status(path)
    assert "1000000 characters" in str(caught.value)
    assert len(str(caught.value)) < 400


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("2026-12-14", "2026-12-14 is in the future (today is 2026-12-13)"),
        ("2026-13-01", "'2026-13-01' is not a date YYYY-MM-DD"),
        ("20261201", "'20261201' is not a date YYYY-MM-DD"),
    ],
)
def test_a_scan_date_is_refused_when_malformed_or_in_the_future(text: str, message: str) -> None:
    with pytest.raises(SiteStatusError) as caught:
        parse_scan_date(text, TODAY)
    assert str(caught.value) == message


def test_today_is_a_valid_scan_date() -> None:
    assert parse_scan_date("2026-12-13", TODAY) == TODAY


def test_the_cli_refuses_a_future_scan_date_with_the_shared_message(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    tomorrow = (dt.date.today() + dt.timedelta(days=1)).isoformat()
    with pytest.raises(SystemExit) as caught:
        main(["site", "set", str(tmp_path / "m.xml"), "K1", "--scanned", tomorrow])
    assert caught.value.code == 2
    assert f"{tomorrow} is in the future (today is {dt.date.today().isoformat()})" in capsys.readouterr().err


def _orphan(target: Path) -> Path:
    """A temporary file of ``target`` left by a writer killed by SIGKILL inside ``atomic_output``."""
    read, write = os.pipe()
    pid = os.fork()
    if pid == 0:  # the writer: create the temporary file, say where, and wait to be killed
        try:
            os.close(read)
            with atomic_output(target) as tmp:
                tmp.write_bytes(b'{"v": 1, "spa')
                os.write(write, str(tmp).encode() + b"\n")
                time.sleep(600)
        finally:
            os._exit(1)  # never return into pytest
    os.close(write)
    with os.fdopen(read) as pipe:
        tmp = Path(pipe.readline().strip())
    os.kill(pid, signal.SIGKILL)
    os.waitpid(pid, 0)
    assert tmp.exists()
    return tmp


def test_loading_the_site_file_removes_the_temporary_file_of_a_killed_writer(tmp_path: Path) -> None:
    site = tmp_path / "tour.site.json"
    save_site_status(site, _statuses(3, 1))
    orphan = _orphan(site)
    assert load_site_status(site) == _statuses(3, 1)
    assert not orphan.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["tour.site.json"]


def test_a_temporary_file_being_written_is_left_alone(tmp_path: Path) -> None:
    site = tmp_path / "tour.site.json"
    save_site_status(site, _statuses(3, 1))
    with atomic_output(site) as tmp:
        tmp.write_bytes(b"{}")
        load_site_status(site)  # another process starting while this one writes
        assert tmp.exists()
    assert site.read_bytes() == b"{}"


def test_only_birs_temporary_files_of_that_site_file_are_removed(tmp_path: Path) -> None:
    site = tmp_path / "tour.site.json"
    other = tmp_path / "other.site.json"
    token = "0123456789abcdef"
    keep = [
        tmp_path / temporary_name(other, token),  # another target's
        tmp_path / f".tour.site.json.{token}.tmp.xml",  # another suffix
        tmp_path / ".tour.site.json.0123.tmp.json",  # not a 16-digit token
        tmp_path / f".tour.site.json.{token.upper()}.tmp.json",  # not ours: we write lowercase hex
        tmp_path / "tour.site.json.tmp.json",
        tmp_path / "notes.json",
    ]
    for path in keep:
        path.write_text("{}", encoding="utf-8")
    (tmp_path / "dir").mkdir()
    link = tmp_path / temporary_name(site, "fedcba9876543210")
    link.symlink_to(tmp_path / "notes.json")
    orphan = tmp_path / temporary_name(site, token)
    orphan.write_text("{", encoding="utf-8")
    assert remove_stale_temporaries(site) == [orphan]
    assert all(p.exists() for p in keep) and link.is_symlink() and (tmp_path / "dir").is_dir()


def test_kill_9_during_site_writes_leaves_a_valid_file_and_no_temporary_file(tmp_path: Path) -> None:
    site = tmp_path / "tour.site.json"
    versions = [_statuses(500, day) for day in (1, 2)]
    save_site_status(site, versions[0])
    left = 0
    for kill in range(KILLS):
        pid = os.fork()
        if pid == 0:  # a writer saving both versions in turn until it is killed
            try:
                while True:
                    for version in versions:
                        save_site_status(site, version)
            finally:
                os._exit(1)  # never return into pytest
        time.sleep(0.005 + 0.002 * kill)
        os.kill(pid, signal.SIGKILL)
        os.waitpid(pid, 0)
        left += sum(1 for p in tmp_path.iterdir() if p.name != site.name)
        assert load_site_status(site) in versions
        assert [p.name for p in tmp_path.iterdir()] == [site.name]
    print(f"{left} temporary files left by {KILLS} kills were removed")


def test_a_site_file_larger_than_the_cap_is_refused_without_reading_it_whole(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from birs_core.bim import site_file

    monkeypatch.setattr(site_file, "MAX_SITE_FILE_BYTES", 1000)
    path = tmp_path / "big.site.json"
    path.write_text(json.dumps({"v": 1, "spaces": {}, "pad": "x" * 2000}), encoding="utf-8")
    with pytest.raises(SiteStatusError, match="larger than 1000 bytes"):
        load_site_status(path)
