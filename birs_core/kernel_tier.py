"""Run a numba kernel interpreted while that costs less than loading its compiled form.

A compiled kernel costs a process about 0.5–0.8 s before its first answer, however small the
problem, on the 2-core test machine: importing numba (0.2 s, SciPy's BLAS check included),
initialising numba's CPU target (0.3–0.5 s) and linking the cached code. Interpreted, the SBT
answers a one-shot ``birs plan`` in milliseconds (a whole tree over 100 rooms: 2.3 ms), and numba
is never imported.

The rule is the ski-rental one: interpret while the seconds spent interpreting, summed over every
tiered kernel of the process, stay below :attr:`TierPolicy.interpret_budget_s` and the call's work
is at most :attr:`TierPolicy.max_interpreted_work`; then compile (or load from numba's cache) and
keep the compiled form. A process thus never pays more than the budget on top of what compiling at
once would cost, and a long-running process that calls :func:`compile_from_now` before it serves
(the robot's warm-up) never interprets at all. Both forms run the same code on the same arrays,
so they return the same values (``tests/topology/test_sbt.py``; the rule itself: ``tests/test_kernel_tier.py``).
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Generic, ParamSpec, TypeVar

__all__ = ["TierPolicy", "TieredKernel", "compile_from_now", "interpreted_seconds"]

P = ParamSpec("P")
R = TypeVar("R")


@dataclass(frozen=True, slots=True)
class TierPolicy:
    """When a process stops interpreting its kernels."""

    interpret_budget_s: float = 0.25  # interpreted seconds per process, about half a compiled load [s]
    max_interpreted_work: int = 20_000  # nodes + arc entries of one call (~3.3 µs each interpreted: 70 ms)

    def __post_init__(self) -> None:
        if not self.interpret_budget_s >= 0.0:
            raise ValueError(f"interpret_budget_s must be >= 0, got {self.interpret_budget_s}")
        if self.max_interpreted_work < 0:
            raise ValueError(f"max_interpreted_work must be >= 0, got {self.max_interpreted_work}")


class _Ledger:
    """The process's interpreted seconds and whether it has stopped interpreting."""

    def __init__(self) -> None:
        self.lock = threading.Lock()
        self.seconds = 0.0
        self.compiled_only = False


_LEDGER = _Ledger()
_INLINED: set[Callable[..., object]] = set()  # helpers numba already knows (register them once)


def compile_from_now() -> None:
    """Every tiered kernel of this process runs compiled from now on (a long-running process)."""
    with _LEDGER.lock:
        _LEDGER.compiled_only = True


def interpreted_seconds() -> float:
    """The seconds this process has spent in interpreted kernels."""
    return _LEDGER.seconds


class TieredKernel(Generic[P, R]):
    """``function`` run interpreted, or compiled by numba's ``njit`` with ``cache`` and ``nogil``.

    ``function`` must be in numba's nopython subset; numba is imported on the first compile only.
    The plain functions it calls are its ``helpers``: interpreted, it calls them; compiled, numba
    inlines them (``numba.extending.register_jitable``).
    """

    def __init__(
        self,
        function: Callable[P, R],
        *,
        cache: bool,
        nogil: bool,
        helpers: Sequence[Callable[..., object]] = (),
        policy: TierPolicy = TierPolicy(),
    ) -> None:
        self.function = function
        self.helpers = tuple(helpers)
        self.policy = policy
        self.cache = cache
        self.nogil = nogil
        self.dispatcher: Any = None  # numba's dispatcher once compiled (its ``signatures``), None before
        self._lock = threading.Lock()

    def compiled(self) -> Callable[P, R]:
        """The compiled form; numba compiles it on its first call, or loads it from its cache."""
        if self.dispatcher is None:
            with self._lock:
                if self.dispatcher is None:
                    import numba  # here: only a process that compiles pays for importing it
                    from numba.extending import register_jitable

                    with _LEDGER.lock:
                        for helper in self.helpers:
                            if helper not in _INLINED:
                                register_jitable(inline="always")(helper)
                                _INLINED.add(helper)
                    self.dispatcher = numba.njit(self.function, cache=self.cache, nogil=self.nogil)
        compiled: Callable[P, R] = self.dispatcher
        return compiled

    def interprets(self, work: int) -> bool:
        """Whether a call of ``work`` (nodes + arc entries) runs interpreted in this process now."""
        return (
            self.dispatcher is None
            and not _LEDGER.compiled_only
            and work <= self.policy.max_interpreted_work
            and _LEDGER.seconds < self.policy.interpret_budget_s
        )

    def run(self, work: int, *args: P.args, **kwargs: P.kwargs) -> R:
        """``function(*args, **kwargs)`` in the form that costs this process least."""
        if not self.interprets(work):
            return self.compiled()(*args, **kwargs)
        began = time.perf_counter()
        try:
            return self.function(*args, **kwargs)
        finally:
            elapsed = time.perf_counter() - began
            with _LEDGER.lock:
                _LEDGER.seconds += elapsed
