"""A network namespace of a test's own: only loopback, so that no packet can leave the machine.

Tests of scouting, of listeners beyond loopback and of the site network run their processes in
it: a holder process made by ``unshare -n`` (loopback up, multicast on so that scouting has a
network to try) keeps the namespace alive, and every process joins it with ``nsenter`` by the
holder's pid. Each is started and stopped by its own pid. We run as root in CI; where
namespaces are not available the tests are skipped with the reason.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import subprocess
import sys
from collections.abc import Sequence
from pathlib import Path

TOOLS = ("unshare", "nsenter", "ip", "ss")
_SETUP = "ip link set lo up && ip link set lo multicast on && echo ready && exec sleep 86400"


def unavailable() -> str | None:
    """Why this machine cannot give a test a network namespace, or None if it can."""
    missing = [tool for tool in TOOLS if shutil.which(tool) is None]
    if missing:
        return f"network namespaces unavailable: {', '.join(missing)} not installed"
    try:
        done = subprocess.run(
            ["unshare", "-n", "--", "sh", "-c", "ip link set lo up"],
            check=False,
            capture_output=True,
            timeout=30,
        )
    except (OSError, subprocess.TimeoutExpired) as exc:
        return f"network namespaces unavailable: unshare -n failed ({exc})"
    if done.returncode != 0:
        why = done.stderr.decode(errors="replace").strip().splitlines()
        return f"network namespaces unavailable: unshare -n: {why[-1] if why else done.returncode}"
    return None


class NetworkNamespace:
    """A namespace with loopback only; use as a context manager."""

    def __init__(self) -> None:
        self.holder = subprocess.Popen(
            ["unshare", "-n", "--", "sh", "-c", _SETUP],
            stdout=subprocess.PIPE,
            stdin=subprocess.DEVNULL,
            start_new_session=True,
        )
        assert self.holder.stdout is not None
        line = self.holder.stdout.readline()
        if line.strip() != b"ready":
            self.close()
            raise RuntimeError(f"the network namespace did not come up (holder said {line!r})")
        self.processes: list[subprocess.Popen[bytes]] = []

    def __enter__(self) -> NetworkNamespace:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def argv(self, argv: Sequence[str]) -> list[str]:
        """``argv`` run inside the namespace (nsenter execs it: its pid is the process's own)."""
        return ["nsenter", "-t", str(self.holder.pid), "-n", "--", *argv]

    def run(self, argv: Sequence[str], timeout: float = 120.0) -> subprocess.CompletedProcess[str]:
        """Run ``argv`` inside the namespace to its end; its output as text."""
        env = {**os.environ, "PYTHONUNBUFFERED": "1"}
        return subprocess.run(
            self.argv(argv), check=False, capture_output=True, text=True, timeout=timeout, env=env
        )

    def python(self, *args: str, timeout: float = 120.0) -> subprocess.CompletedProcess[str]:
        """This interpreter with ``args``, inside the namespace."""
        return self.run([sys.executable, *args], timeout=timeout)

    def start(self, argv: Sequence[str], log: Path) -> subprocess.Popen[bytes]:
        """Start ``argv`` inside the namespace in its own process group, stdout and stderr to ``log``."""
        env = {**os.environ, "PYTHONUNBUFFERED": "1"}
        with log.open("ab") as out:
            process = subprocess.Popen(
                self.argv(argv), stdout=out, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                env=env, start_new_session=True,
            )  # fmt: skip
        self.processes.append(process)
        return process

    def listeners(self, protocol: str = "tcp") -> list[str]:
        """Local addresses (``ADDRESS:PORT``) of every ``tcp`` or ``udp`` socket bound in the namespace."""
        flag = "-tlnH" if protocol == "tcp" else "-ulnH"
        out = self.run(["ss", flag], timeout=30).stdout
        return [line.split()[3] for line in out.splitlines() if line.strip()]

    def close(self) -> None:
        """Stop every process started here (SIGTERM, then SIGKILL), then the holder; by pid."""
        for process in [*reversed(getattr(self, "processes", [])), self.holder]:
            if process.poll() is None:
                with contextlib.suppress(ProcessLookupError):
                    os.killpg(process.pid, signal.SIGTERM)
                try:
                    process.wait(15.0)
                except subprocess.TimeoutExpired:
                    with contextlib.suppress(ProcessLookupError):
                        os.killpg(process.pid, signal.SIGKILL)
                    process.wait()
        if self.holder.stdout is not None:
            self.holder.stdout.close()
