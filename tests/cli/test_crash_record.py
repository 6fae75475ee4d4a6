"""Issue 22 item 9: a crash in compiled code leaves a record, and the next command says so in one line."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

SEGFAULT = (  # a process armed as birs arms itself, then a read at address 0
    "import ctypes; from birs_core.cli import crash_record; crash_record.arm(); ctypes.string_at(0)"
)


def run(code: list[str], cache: Path) -> subprocess.CompletedProcess[str]:
    env = {k: v for k, v in os.environ.items() if k != "PYTHONFAULTHANDLER"}
    env["BIRS_CACHE_DIR"] = str(cache)
    return subprocess.run(
        [sys.executable, *code], env=env, capture_output=True, text=True, timeout=120, check=False
    )


def test_a_segfault_is_recorded_off_screen_and_the_next_command_names_the_record_once(tmp_path: Path) -> None:
    crashed = run(["-c", SEGFAULT], tmp_path)
    assert crashed.returncode == -11  # SIGSEGV: nothing can catch it
    assert crashed.stderr == ""  # no traceback on the screen
    record = (tmp_path / "crash.log").read_text(encoding="utf-8")
    assert "Segmentation fault" in record and "line 1" in record  # every thread's Python stack

    after = run(["-m", "birs_core", "--version"], tmp_path)
    assert after.returncode == 0
    (kept,) = tmp_path.glob("crash-*.log")
    assert after.stderr.splitlines() == [
        f"birs: note: an earlier birs command crashed in compiled code at {after.stderr.split(' at ')[1][:19]}; "
        f"what it was doing is in {kept} (please attach it to a bug report)"
    ]
    assert "Segmentation fault" in kept.read_text(encoding="utf-8")
    assert (tmp_path / "crash.log").stat().st_size == 0  # armed again, empty

    again = run(["-m", "birs_core", "--version"], tmp_path)
    assert again.returncode == 0 and again.stderr == ""


def test_an_unwritable_cache_folder_leaves_crashes_unrecorded_and_the_command_runs(tmp_path: Path) -> None:
    blocked = tmp_path / "file"
    blocked.write_text("not a folder", encoding="utf-8")
    done = run(["-m", "birs_core", "--version"], blocked / "cache")
    assert done.returncode == 0 and done.stderr == ""


def test_a_faulthandler_asked_for_keeps_the_stacks_on_the_screen(tmp_path: Path) -> None:
    env = {**os.environ, "BIRS_CACHE_DIR": str(tmp_path), "PYTHONFAULTHANDLER": "1"}
    crashed = subprocess.run(
        [sys.executable, "-c", SEGFAULT], env=env, capture_output=True, text=True, timeout=120, check=False
    )
    assert crashed.returncode == -11 and "Segmentation fault" in crashed.stderr
    assert not (tmp_path / "crash.log").exists()
