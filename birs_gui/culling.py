"""Voila's kernel manager for the dashboard: a kernel no page is connected to is shut down.

Each page load gets its own kernel (~300 MB: the Zenoh session, the building, the widgets).
Jupyter's own culler stops only *idle* kernels, but a dashboard kernel is never idle: it keeps
sending pose and scan updates to widgets nobody sees. So this manager culls on connections
instead: a kernel with no websocket for ``cull_idle_timeout`` seconds is shut down, checked every
``cull_interval`` seconds (``birs dashboard`` sets both). Voila's pool of pre-heated kernels is
left alone (``VoilaKernelManager`` skips them before calling this). This module runs in the Voila
server, never in a kernel.

The kernels' own output goes to a file (``kernel_log``, ``birs dashboard`` sets it), not to the
terminal the supervisor started the dashboard from: a kernel stopped while it starts or answers
(Ctrl-C, a page closed) prints a traceback there, and nothing a kernel prints is for the
supervisor. The file keeps it for whoever looks into a problem.
"""

from __future__ import annotations

import asyncio
import time
from pathlib import Path
from typing import IO, Any

from jupyter_server.services.kernels.kernelmanager import AsyncMappingKernelManager
from traitlets import Unicode

__all__ = ["DisconnectedKernelCuller"]


class DisconnectedKernelCuller(AsyncMappingKernelManager):
    """Shuts down a kernel once no page has been connected to it for ``cull_idle_timeout`` [s]."""

    kernel_log = Unicode(
        "",
        config=True,
        help="File the kernels' output goes to, rather than the terminal (empty: the terminal).",
    )

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)  # type: ignore[no-untyped-call]
        self._alone_since: dict[str, float] = {}  # kernel id -> monotonic time it was last seen alone
        self._kernel_output: IO[str] | None = None

    async def start_kernel(self, *args: Any, **kwargs: Any) -> str:  # type: ignore[override]  # async here
        """A kernel whose output (stdout and stderr) goes to ``kernel_log`` when one is set."""
        output = self._output()
        if output is not None:
            kwargs.setdefault("stdout", output)
            kwargs.setdefault("stderr", output)
        kernel_id: str = await super().start_kernel(*args, **kwargs)
        return kernel_id

    async def shutdown_all(self, now: bool = False) -> None:  # type: ignore[override]  # async here
        """Every kernel that has started shut down; one still starting is left to stop by itself.

        jupyter_client counts the kernels still starting among those to shut down, and
        jupyter_server refuses each of those ("Kernel does not exist", HTTP 404): the server
        stopped with a traceback when Ctrl-C came right after a page load, while Voila started the
        next pre-heated kernel. Its start cannot be waited for either (the server's loop has
        stopped by then); such a kernel exits once the server has gone (ipykernel watches its
        parent process), and Voila shuts down its pool's kernels after this.
        """
        started = list(self.list_kernel_ids())
        await asyncio.gather(*(self.shutdown_kernel(kernel_id, now=now) for kernel_id in started))  # type: ignore[no-untyped-call]

    def _output(self) -> IO[str] | None:
        """``kernel_log`` opened once per server (this run's kernels only), None when not set."""
        if not self.kernel_log:
            return None
        if self._kernel_output is None:
            path = Path(self.kernel_log)
            path.parent.mkdir(parents=True, exist_ok=True)
            self._kernel_output = path.open("w", encoding="utf-8")
        return self._kernel_output

    async def cull_kernel_if_idle(self, kernel_id: str) -> None:
        """Called by the culler every ``cull_interval`` [s] for every kernel."""
        if self._kernel_connections.get(kernel_id, 0) > 0:
            self._alone_since.pop(kernel_id, None)
            return
        now = time.monotonic()
        since = self._alone_since.setdefault(kernel_id, now)
        if now - since < self.cull_idle_timeout:
            return
        self._alone_since.pop(kernel_id, None)
        self.log.info("birs: shutting down kernel %s, no page connected for %.0f s", kernel_id, now - since)
        await self.shutdown_kernel(kernel_id)  # type: ignore[no-untyped-call]
