"""Voila's kernel manager for the dashboard: a kernel no page is connected to is shut down.

Each page load gets its own kernel (~300 MB: the Zenoh session, the building, the widgets).
Jupyter's own culler stops only *idle* kernels, but a dashboard kernel is never idle: it keeps
sending pose and scan updates to widgets nobody sees. So this manager culls on connections
instead: a kernel with no websocket for ``cull_idle_timeout`` seconds is shut down, checked every
``cull_interval`` seconds (``birs dashboard`` sets both). Voila's pool of pre-heated kernels is
left alone (``VoilaKernelManager`` skips them before calling this). This module runs in the Voila
server, never in a kernel.
"""

from __future__ import annotations

import time
from typing import Any

from jupyter_server.services.kernels.kernelmanager import AsyncMappingKernelManager

__all__ = ["DisconnectedKernelCuller"]


class DisconnectedKernelCuller(AsyncMappingKernelManager):
    """Shuts down a kernel once no page has been connected to it for ``cull_idle_timeout`` [s]."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)  # type: ignore[no-untyped-call]
        self._alone_since: dict[str, float] = {}  # kernel id -> monotonic time it was last seen alone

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
