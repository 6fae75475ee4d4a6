"""Benchmark: scan rounds of 8, 12, 20 (and 60) rooms (``topology.tours``), exact and heuristic.

Issue 13's goal: a round of 12 rooms ordered exactly in under 1 s. Rounds are drawn at random
(a start and k other rooms, ``--sets`` draws per size) on two buildings: the largest connected
storey of the shared KIT institute (``AC20-Institute-Var-2.ifc``, 22 rooms: its stairs are not
passable, so each storey is its own part) and a synthetic grid of 400 rooms (``bench/plan.py``'s
generator: doors with random swing sides, passages, random areas, glass, scan dates, hazards).

Baselines, measured in the same run on the same leg costs:

- 8 rooms: brute force, every one of the 8! orders weighed at once with numpy; Held–Karp must
  find the same weight;
- 12 rooms: the whole ``plan_tour`` (k + 1 SBT runs, Held–Karp, k leg plans) against the 1 s goal,
  and the heuristic's weight against Held–Karp's (the gap);
- 20 rooms: the heuristic against Held–Karp run past its default limit (2^20 · 20 labels);
- 60 rooms (grid only): the heuristic against its own local search without kicks.

Times are medians over the draws after one warm-up (which also loads the compiled kernels).

    python bench/tour.py [--sets 10] [--seed 7] [--model PATH]   (BIRS_SHARED_IFC: the shared models)
"""

from __future__ import annotations

import argparse
import datetime as dt
import itertools
import os
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from plan import synthetic_building

from birs_core.bim.load import load_building
from birs_core.kernel_tier import compile_from_now
from birs_core.topology.build import build_hypergraph
from birs_core.topology.hypergraph import Hypergraph
from birs_core.topology.sbt import shortest_sum_b_tree
from birs_core.topology.tours import (
    TourConfig,
    held_karp,
    heuristic_order,
    leg_costs,
    plan_tour,
    with_end,
)
from birs_core.topology.weights import Weights, WeightsConfig, compute_weights

NOW = dt.date(2026, 12, 13)
SHARED_IFC = Path(os.environ.get("BIRS_SHARED_IFC", Path(__file__).resolve().parents[2] / "shared" / "ifc"))
INSTITUTE = SHARED_IFC / "AC20-Institute-Var-2.ifc"


def speed(time_ms: float, baseline_ms: float) -> str:
    """The ratio to the baseline in words."""
    if time_ms <= baseline_ms:
        return f"{baseline_ms / time_ms:.1f}x faster"
    return f"{time_ms / baseline_ms:.1f}x slower"


def timed(call: Callable[[], object]) -> tuple[float, object]:
    """(wall time [ms], result) of one call."""
    t0 = time.perf_counter()
    result = call()
    return 1e3 * (time.perf_counter() - t0), result


def brute_force(cost: np.ndarray) -> float:
    """The least weight over every order of rooms 1..k, all orders weighed at once (k! rows)."""
    k = cost.shape[0] - 2
    orders = np.array(list(itertools.permutations(range(1, k + 1))), dtype=np.int64)
    total = cost[0, orders[:, 0]] + cost[orders[:, -1], k + 1]
    for i in range(k - 1):
        total = total + cost[orders[:, i], orders[:, i + 1]]
    return float(total.min())


def heuristic(cost: np.ndarray) -> float:
    """The heuristic order's weight, as ``plan_tour`` finds it beyond its exact limit."""
    return heuristic_order(cost, TourConfig().kicks, np.random.default_rng(0))[1]


def largest_part(graph: Hypergraph, weights: Weights) -> list[str]:
    """GlobalIds of the largest set of spaces one space reaches."""
    best: list[str] = []
    for i in range(graph.n_nodes):
        reached = np.flatnonzero(np.isfinite(shortest_sum_b_tree(graph, weights.node, weights.edge, i).label))
        if reached.size > len(best):
            best = [graph.nodes[int(j)].global_id for j in reached]
    return best


def draws(part: list[str], k: int, sets: int, rng: np.random.Generator) -> list[list[str]]:
    """``sets`` random rounds: a start followed by k rooms, all distinct."""
    return [list(rng.choice(part, size=k + 1, replace=False)) for _ in range(sets)]


def bench_building(
    name: str, graph: Hypergraph, weights: Weights, sets: int, rng: np.random.Generator
) -> None:
    """Print the rows of one building."""
    part = largest_part(graph, weights)
    index = graph.index
    rows: list[tuple[str, ...]] = []
    for k in (8, 12, 20):
        if k + 1 > len(part):
            rows.append((name, str(k), "-", "-", "-", "-", f"only {len(part)} rooms connected"))
            continue
        rounds = draws(part, k, sets, rng)
        costs = [with_end(leg_costs(graph, weights, [index[g] for g in r]), False) for r in rounds]
        held_karp(costs[0])  # warm-up: compiled kernels
        heuristic(costs[0])
        t_exact, w_exact = zip(*(timed(lambda c=c: held_karp(c)[1]) for c in costs), strict=True)
        t_heur, w_heur = zip(*(timed(lambda c=c: heuristic(c)) for c in costs), strict=True)
        gaps = [h / e - 1.0 for h, e in zip(w_heur, w_exact, strict=True)]  # type: ignore[operator]
        gap = f"gap mean {100 * statistics.mean(gaps):.2f} %, worst {100 * max(gaps):.2f} %"
        if k == 8:
            t_brute, w_brute = zip(*(timed(lambda c=c: brute_force(c)) for c in costs), strict=True)
            if any(abs(b - e) > 1e-9 for b, e in zip(w_brute, w_exact, strict=True)):  # type: ignore[operator]
                raise SystemExit(f"{name}: Held–Karp and brute force disagree on a round of 8")
            tb, te = statistics.median(t_brute), statistics.median(t_exact)
            rows.append((name, "8", "Held–Karp", f"{te:.3f}", "brute force (numpy, 8! orders)", f"{tb:.1f}",
                         f"{speed(te, tb)}, same weight in {sets}/{sets}"))  # fmt: skip
        if k == 12:
            config = TourConfig()
            plan_tour(graph, weights, rounds[0][0], rounds[0][1:], config)
            t_tour = [
                timed(lambda r=r, c=config: plan_tour(graph, weights, r[0], r[1:], c))[0] for r in rounds
            ]
            tt = statistics.median(t_tour)
            rows.append((name, "12", "plan_tour (exact, with legs)", f"{tt:.1f}", "goal 1 s", "1000",
                         f"{1000 / tt:.0f}x under the goal; worst {max(t_tour):.1f} ms"))  # fmt: skip
        th, te = statistics.median(t_heur), statistics.median(t_exact)
        rows.append((name, str(k), "heuristic (NN + ILS 2-opt/Or-opt)", f"{th:.3f}", "Held–Karp", f"{te:.3f}",
                     f"{speed(th, te)}; {gap}"))  # fmt: skip
    k = 60
    if k + 1 <= len(part):
        rounds = draws(part, k, sets, rng)
        costs = [with_end(leg_costs(graph, weights, [index[g] for g in r]), False) for r in rounds]
        plain = [heuristic_order(c, 0, np.random.default_rng(0)) for c in costs]
        t_heur, w_heur = zip(*(timed(lambda c=c: heuristic(c)) for c in costs), strict=True)
        t_plain, _ = zip(
            *(timed(lambda c=c: heuristic_order(c, 0, np.random.default_rng(0))) for c in costs), strict=True
        )
        gains = [1.0 - h / p[1] for h, p in zip(w_heur, plain, strict=True)]  # type: ignore[operator]
        th, tp = statistics.median(t_heur), statistics.median(t_plain)
        rows.append((name, str(k), "heuristic (NN + ILS 2-opt/Or-opt)", f"{th:.1f}", "NN + 2-opt/Or-opt, no kicks",
                     f"{tp:.1f}", f"{speed(th, tp)}; {100 * statistics.mean(gains):.1f} % lighter on average"))  # fmt: skip
    for row in rows:
        print(" | ".join(row))


def main(sets: int, seed: int, model: Path) -> None:
    """Build the two maps and print the table."""
    compile_from_now()  # the compiled SBT, as the robot runs it (never the interpreted first calls)
    rng = np.random.default_rng(seed)
    print(f"scan rounds, {sets} random draws per size; medians [ms]; baselines in the same run")
    print("building | rooms | method | time [ms] | baseline | baseline [ms] | ratio")
    print("---|---|---|---|---|---|---")
    institute = load_building(model)
    graph = build_hypergraph(institute)
    bench_building("KIT institute", graph, compute_weights(graph, WeightsConfig(), NOW), sets, rng)
    grid = build_hypergraph(synthetic_building(400, rng))
    bench_building("grid 400", grid, compute_weights(grid, WeightsConfig(), NOW), sets, rng)


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sets", type=int, default=10)
    parser.add_argument("--seed", type=int, default=7)
    parser.add_argument("--model", type=Path, default=INSTITUTE)
    args = parser.parse_args()
    main(args.sets, args.seed, args.model)
