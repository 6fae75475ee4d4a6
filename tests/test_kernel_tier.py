"""A one-shot process interprets its small kernels and never loads numba; anything bigger compiles.

Each check runs in a fresh interpreter: the tier is a property of the process (what it has
imported, what it has spent interpreting), and earlier tests in this one have compiled already.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from birs_core.kernel_tier import TierPolicy

REPO = Path(__file__).resolve().parents[1]
# what a second birs plan, its model in the cache, has no use for (tqdm: 50 ms for a bar it never draws)
UNNEEDED = ("numba", "scipy", "ifcopenshell", "tqdm", "zenoh", "networkx")
# a kernel in numba's nopython subset whose interpreted time grows with its argument
KERNEL = """
import json, sys
from birs_core.kernel_tier import TieredKernel, TierPolicy, compile_from_now, interpreted_seconds

def total(count):
    s = 0
    for i in range(count):
        s += i
    return s

def state(kernel):
    d = kernel.dispatcher
    return {"numba": "numba" in sys.modules, "signatures": 0 if d is None else len(d.signatures),
            "interpreted_s": interpreted_seconds()}
"""


def python(program: str, env: dict[str, str] | None = None) -> dict[str, object]:
    """Run ``program`` in a fresh interpreter; the JSON object its last line prints."""
    done = subprocess.run(
        [sys.executable, "-c", program],
        capture_output=True,
        text=True,
        cwd=REPO,
        timeout=300,
        check=False,
        env={**os.environ, **(env or {})},
    )
    assert done.returncode == 0, done.stderr[-2000:]
    result: dict[str, object] = json.loads(done.stdout.strip().splitlines()[-1])
    return result


def test_a_small_call_runs_interpreted_and_numba_is_never_imported() -> None:
    state = python(
        KERNEL
        + "kernel = TieredKernel(total, cache=False, nogil=False, policy=TierPolicy(interpret_budget_s=60))\n"
        "assert kernel.run(10, 10) == 45\n"
        "print(json.dumps(state(kernel)))"
    )
    assert state["numba"] is False
    assert state["signatures"] == 0
    assert isinstance(state["interpreted_s"], float) and state["interpreted_s"] > 0


def test_once_the_budget_is_spent_the_kernel_compiles_and_stays_compiled() -> None:
    state = python(
        KERNEL
        + "kernel = TieredKernel(total, cache=False, nogil=False, policy=TierPolicy(interpret_budget_s=0.05))\n"
        "calls = 0\n"
        "while kernel.dispatcher is None:\n"
        "    assert kernel.run(1, 100_000) == 4_999_950_000\n"
        "    calls += 1\n"
        "assert calls >= 2 and interpreted_seconds() >= 0.05\n"
        "spent = interpreted_seconds()\n"
        "assert kernel.run(1, 10) == 45 and interpreted_seconds() == spent\n"
        "print(json.dumps(state(kernel)))"
    )
    assert state["numba"] is True
    assert state["signatures"] == 1


def test_a_call_too_big_to_interpret_compiles_at_once() -> None:
    state = python(
        KERNEL + "kernel = TieredKernel(total, cache=False, nogil=False, "
        "policy=TierPolicy(interpret_budget_s=60, max_interpreted_work=1000))\n"
        "assert kernel.run(1001, 10) == 45\n"
        "print(json.dumps(state(kernel)))"
    )
    assert state == {"numba": True, "signatures": 1, "interpreted_s": 0.0}


def test_a_long_running_process_compiles_from_the_first_call() -> None:
    state = python(
        KERNEL
        + "kernel = TieredKernel(total, cache=False, nogil=False, policy=TierPolicy(interpret_budget_s=60))\n"
        "compile_from_now()\n"
        "assert kernel.run(1, 10) == 45\n"
        "print(json.dumps(state(kernel)))"
    )
    assert state == {"numba": True, "signatures": 1, "interpreted_s": 0.0}


def test_a_second_birs_plan_on_the_sample_loads_neither_numba_nor_the_reader_and_plans_as_a_compiled_one(
    tmp_path: Path,
) -> None:
    """The model comes from the cache the first run wrote; the plan is the compiled robot's plan."""
    plan = ["plan", "--from", "BUREAU 101", "--to", "ATELIER 107", "--now", "2026-12-13", "--json"]
    program = (
        "import io, json, sys, contextlib\n"
        "from birs_core.cli import main\n"
        "from birs_core.kernel_tier import compile_from_now\n"
        "{setup}\n"
        "out = io.StringIO()\n"
        "with contextlib.redirect_stdout(out):\n"
        f"    code = main({plan!r})\n"
        "print(json.dumps({{'code': code, 'plan': out.getvalue(), 'numba': 'numba' in sys.modules,"
        f" 'loaded': [m for m in {UNNEEDED!r} if m in sys.modules]}}}}))"
    )
    env = {"BIRS_CACHE_DIR": str(tmp_path / "cache")}
    first = python(program.format(setup=""), env)  # reads the IFC and fills the cache
    second = python(program.format(setup=""), env)
    compiled = python(program.format(setup="compile_from_now()"), env)
    assert first["code"] == second["code"] == compiled["code"] == 0
    assert second["numba"] is False, "a second birs plan loaded numba"
    assert second["loaded"] == [], "a second birs plan imported what it does not use"
    assert compiled["numba"] is True
    assert second["plan"] == compiled["plan"] == first["plan"]
    assert "ATELIER 107" in str(second["plan"])


@pytest.mark.parametrize(
    ("field", "value"),
    [("interpret_budget_s", -1.0), ("interpret_budget_s", float("nan")), ("max_interpreted_work", -1)],
)
def test_a_policy_out_of_range_is_refused(field: str, value: float) -> None:
    with pytest.raises(ValueError, match=field):
        TierPolicy(**{field: value})
