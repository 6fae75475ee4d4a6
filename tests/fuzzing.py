"""What every fuzz test shares: the hypothesis profile with a fixed example budget, and running
one ``birs`` command in a forked child, so a crash in a C++ library is an outcome, not the end of
the test session.

The ``birs-fuzz-ci`` profile (the default) is derandomized: CI runs the same examples every time,
and a failure is reproduced by running the test again. ``BIRS_FUZZ_PROFILE=birs-fuzz-deep`` draws
new random examples, twenty times as many, for a long run on a workstation.
"""

from __future__ import annotations

import contextlib
import dataclasses
import os
import signal
import sys
import tempfile
import time
import traceback
import warnings
from collections.abc import Sequence

from hypothesis import HealthCheck, Phase, settings

from birs_core import cli

settings.register_profile(
    "birs-fuzz-ci",
    deadline=None,  # the machine is shared: never a timing assertion
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
settings.register_profile("birs-fuzz-deep", parent=settings.get_profile("birs-fuzz-ci"), derandomize=False)
PROFILE = os.environ.get("BIRS_FUZZ_PROFILE", "birs-fuzz-ci")
SCALE = 20 if PROFILE == "birs-fuzz-deep" else 1
CHILD_TIMEOUT = 180.0  # one command in a forked child [s]; beyond it the command hangs


def budget(examples: int, shrink: bool = True) -> settings:
    """The profile's settings with ``examples`` examples (twenty times as many in the deep profile).

    ``shrink=False`` reports a failing example as found: for examples that each cost a process and
    a second, where shrinking would take many minutes.
    """
    phases = tuple(settings.get_profile(PROFILE).phases)
    if not shrink:
        phases = tuple(p for p in phases if p is not Phase.shrink)
    return settings(settings.get_profile(PROFILE), max_examples=examples * SCALE, phases=phases)


@dataclasses.dataclass(frozen=True)
class Outcome:
    """How one ``birs`` command ended."""

    code: int | None  # exit code, None when a signal ended it
    signal: int | None  # the signal that ended it
    stdout: str
    stderr: str

    def assert_clean(self) -> None:
        """Exit 0, or exit 2 with one ``birs: error:`` line on stderr; never a signal or a traceback."""
        assert self.signal is None, f"killed by {signal.Signals(self.signal).name}: {self.stderr[-2000:]}"
        assert "Traceback" not in self.stderr, self.stderr[-4000:]
        if self.code == 0:
            return
        lines = self.stderr.splitlines()
        assert self.code == 2, f"exit {self.code}: {self.stderr[-2000:]}"
        assert len(lines) == 1, self.stderr[-2000:]
        assert lines[0].startswith("birs: error: "), lines[0]


def run_cli(argv: Sequence[str]) -> Outcome:
    """``birs argv`` in this process, stdout and stderr captured; for commands that cannot crash."""
    import io

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = cli.main(list(argv))
        except SystemExit as exc:  # argparse refusing an argument
            code = exc.code if isinstance(exc.code, int) else 2
        except BaseException:
            traceback.print_exc()
            code = 1
    return Outcome(code, None, out.getvalue(), err.getvalue())


def run_cli_forked(argv: Sequence[str]) -> Outcome:
    """``birs argv`` in a forked child: for commands that reach C++ code that may crash (IFC geometry).

    The child shares the parent's imports, so each run costs a fork, not a Python start.
    """
    cli.build_parser()  # import every subcommand here, once, rather than in every child
    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
        with warnings.catch_warnings():
            # Python 3.12+ warns when a process with threads (an earlier test's Zenoh runtime) forks;
            # the child only reads a file and exits, it takes none of their locks
            warnings.simplefilter("ignore", DeprecationWarning)
            pid = os.fork()
        if pid == 0:  # pragma: no cover - the child
            code = 1
            try:
                os.dup2(out.fileno(), 1)
                os.dup2(err.fileno(), 2)
                # as Python sets them up for a process: stderr never fails on what it prints
                sys.stdout = open(1, "w", encoding="utf-8", closefd=False)  # noqa: SIM115
                sys.stderr = open(2, "w", encoding="utf-8", errors="backslashreplace", closefd=False)  # noqa: SIM115
                try:
                    code = cli.main(list(argv))
                except SystemExit as exc:
                    code = exc.code if isinstance(exc.code, int) else 2
                except BaseException:
                    traceback.print_exc()
                    code = 1
                sys.stdout.flush()
                sys.stderr.flush()
            finally:
                os._exit(code)
        status = _wait(pid)
        out.seek(0)
        err.seek(0)
        stdout = out.read().decode("utf-8", "replace")
        stderr = err.read().decode("utf-8", "replace")
    if os.WIFSIGNALED(status):
        return Outcome(None, os.WTERMSIG(status), stdout, stderr)
    return Outcome(os.WEXITSTATUS(status), None, stdout, stderr)


def _wait(pid: int) -> int:
    """The child's wait status; SIGKILL and AssertionError when it outlives :data:`CHILD_TIMEOUT`."""
    deadline = time.monotonic() + CHILD_TIMEOUT
    while True:
        done, status = os.waitpid(pid, os.WNOHANG)
        if done:
            return status
        if time.monotonic() > deadline:
            os.kill(pid, signal.SIGKILL)
            os.waitpid(pid, 0)
            raise AssertionError(f"the command did not end within {CHILD_TIMEOUT} s")
        time.sleep(0.01)
