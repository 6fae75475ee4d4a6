"""What the latency benches share (``ros2_loop.py``, ``zenoh_latency.py``): child processes stopped by
pid, a Zenoh client on loopback, and the table of percentiles against the run's own baseline.

Imported by the scripts beside it (``bench/`` is on ``sys.path`` when one runs); never by ``birs_core``.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
from collections.abc import Iterator, Sequence
from contextlib import contextmanager

import numpy as np
import numpy.typing as npt
import zenoh

__all__ = ["Row", "latency_table", "percentile", "process", "zenoh_client"]

Row = tuple[str, npt.ArrayLike, bool]  # name, samples [ms], compared with the baseline


@contextmanager
def process(args: list[str], env: dict[str, str] | None = None) -> Iterator[subprocess.Popen[bytes]]:
    """A child process (output discarded), SIGTERMed (then SIGKILLed) by pid on exit."""
    proc = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
    try:
        yield proc
    finally:
        if proc.poll() is None:
            os.kill(proc.pid, signal.SIGTERM)
            try:
                proc.wait(15)
            except subprocess.TimeoutExpired:
                os.kill(proc.pid, signal.SIGKILL)
                proc.wait(5)


def zenoh_client(*ports: int) -> zenoh.Config:
    """A peer that connects to ``ports`` on loopback TCP and listens nowhere, scouting off."""
    conf = zenoh.Config()
    conf.insert_json5("mode", '"peer"')
    conf.insert_json5("listen/endpoints", "[]")
    conf.insert_json5("connect/endpoints", json.dumps([f"tcp/127.0.0.1:{p}" for p in ports]))
    conf.insert_json5("scouting/multicast/enabled", "false")
    conf.insert_json5("scouting/gossip/enabled", "false")
    return conf


def percentile(samples: npt.ArrayLike, q: float) -> float:
    """The ``q``-th percentile of ``samples``; NaN when there are none.

    >>> percentile([1.0, 2.0, 3.0], 50), percentile([], 95)
    (2.0, nan)
    """
    a = np.asarray(samples, dtype=np.float64)
    return float(np.percentile(a, q)) if a.size else float("nan")


def latency_table(rows: Sequence[Row], baseline: float) -> str:
    """A markdown table: per row its sample count, p50, p95 and max [ms], and p50 / ``baseline`` where compared.

    >>> print(latency_table([("echo (baseline)", [1.0, 2.0], True), ("period", [], False)], 1.5))
    | measurement     | trials |   p50 ms |   p95 ms |   max ms | p50/base |
    |-----------------|--------|----------|----------|----------|----------|
    | echo (baseline) |      2 |     1.50 |     1.95 |     2.00 |      1.0 |
    | period          |      0 |      nan |      nan |      nan |          |
    """
    width = max(len("measurement"), *(len(name) for name, _, _ in rows))
    lines = [
        f"| {'measurement':<{width}} | trials | {'p50 ms':>8} | {'p95 ms':>8} | {'max ms':>8} | p50/base |",
        f"|{'-' * (width + 2)}|--------|----------|----------|----------|----------|",
    ]
    for name, samples, compared in rows:
        a = np.asarray(samples, dtype=np.float64)
        p50 = percentile(a, 50)
        ratio = f"{p50 / baseline:>8.1f}" if compared else " " * 8
        lines.append(
            f"| {name:<{width}} | {a.size:>6} | {p50:>8.2f} | {percentile(a, 95):>8.2f} | {percentile(a, 100):>8.2f} | {ratio} |"
        )
    return "\n".join(lines)
