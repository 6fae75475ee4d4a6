"""A*: optimal under its cost model, refuses blocked ends, and its smoothed path stays clear."""

from __future__ import annotations

import itertools
import math
from dataclasses import astuple
from typing import Any

import numpy as np
import numpy.typing as npt
import pytest
from scipy import ndimage
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from birs_core.navigation.astar import (  # the compiled search's private helpers too
    AStarConfig,
    _compact_queue,
    _pad,
    _search,
    _step_factors,
    _trace,
    astar_cells,
    path_cost,
    plan_world,
    smooth_cells,
)
from birs_core.navigation.errors import GoalOccupied, NavigationError, NoPathFound, StartOccupied
from tests.navigation import astar_reference as reference


def random_costmap(rng: np.random.Generator, h: int, w: int) -> npt.NDArray[np.uint8]:
    """Inflation-like costs with a sprinkle of lethal and unknown cells."""
    cost = rng.integers(0, 253, (h, w)).astype(np.uint8)
    cost[rng.random((h, w)) < 0.5] = 0
    cost[rng.random((h, w)) < 0.2] = 254
    cost[rng.random((h, w)) < 0.03] = 255
    return cost


def dijkstra_cost(
    cost: npt.NDArray[np.uint8], start: tuple[int, int], goal: tuple[int, int], config: AStarConfig
) -> float:
    """The least path cost by scipy's Dijkstra over the same graph (8-connected, no corner cutting)."""
    h, w = cost.shape
    blocked = (cost >= config.lethal_threshold) | (cost == 255)
    factor = 1.0 + config.cost_weight * cost.astype(np.float64) / 252.0
    rows, cols, vals = [], [], []
    iy, ix = np.mgrid[0:h, 0:w]
    moves = [(1, 0), (-1, 0), (0, 1), (0, -1)]
    if config.allow_diagonal:
        moves += [(1, 1), (1, -1), (-1, 1), (-1, -1)]
    for dx, dy in moves:
        nx, ny = ix + dx, iy + dy
        ok = (nx >= 0) & (nx < w) & (ny >= 0) & (ny < h)
        ok &= ~blocked
        ok[ok] &= ~blocked[ny[ok], nx[ok]]
        if dx and dy:
            ok[ok] &= ~blocked[iy[ok], nx[ok]] & ~blocked[ny[ok], ix[ok]]
        rows.append((iy * w + ix)[ok])
        cols.append((ny * w + nx)[ok])
        vals.append(math.hypot(dx, dy) * factor[ny[ok], nx[ok]])
    graph = coo_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(h * w, h * w)
    )
    dist = dijkstra(graph.tocsr(), indices=start[1] * w + start[0])
    return float(dist[goal[1] * w + goal[0]])


def assert_valid_path(cost: npt.NDArray[np.uint8], path: npt.NDArray[np.int64], config: AStarConfig) -> None:
    steps = np.abs(np.diff(path, axis=0))
    assert steps.max(initial=0) <= 1
    assert (steps.sum(axis=1) >= 1).all()
    if not config.allow_diagonal:
        assert (steps.sum(axis=1) == 1).all()
    values = cost[path[:, 1], path[:, 0]]
    assert (values < config.lethal_threshold).all() and (values != 255).all()
    diagonal = steps.sum(axis=1) == 2
    a, b = path[:-1][diagonal], path[1:][diagonal]
    assert (cost[a[:, 1], b[:, 0]] < config.lethal_threshold).all()  # no corner cutting
    assert (cost[b[:, 1], a[:, 0]] < config.lethal_threshold).all()


@pytest.mark.parametrize("seed", range(12))
@pytest.mark.parametrize(
    "config",
    [AStarConfig(), AStarConfig(cost_weight=0.0), AStarConfig(cost_weight=5.0, allow_diagonal=False)],
)
def test_path_cost_equals_dijkstra_on_random_costmaps(seed: int, config: AStarConfig) -> None:
    rng = np.random.default_rng(seed)
    cost = random_costmap(rng, 17, 23)
    free = np.argwhere(cost < 253)
    i, j = rng.choice(len(free), 2, replace=False)
    start, goal = (int(free[i][1]), int(free[i][0])), (int(free[j][1]), int(free[j][0]))
    best = dijkstra_cost(cost, start, goal, config)
    if math.isinf(best):
        with pytest.raises(NoPathFound):
            astar_cells(cost, start, goal, config)
        return
    path = astar_cells(cost, start, goal, config)
    assert tuple(path[0]) == start and tuple(path[-1]) == goal
    assert_valid_path(cost, path, config)
    assert path_cost(cost, path, config) == pytest.approx(best, rel=2e-6)


def test_octile_heuristic_is_admissible_against_exact_costs() -> None:
    """The octile distance never exceeds the least cost from any cell to the goal (cost >= length)."""
    rng = np.random.default_rng(7)
    cost = random_costmap(rng, 15, 15)
    cost[7, 7] = 0
    config = AStarConfig()
    for iy, ix in np.argwhere(cost < 253)[::5]:
        exact = dijkstra_cost(cost, (int(ix), int(iy)), (7, 7), config)
        dx, dy = abs(int(ix) - 7), abs(int(iy) - 7)
        octile = max(dx, dy) + (math.sqrt(2) - 1) * min(dx, dy)
        assert octile <= exact + 1e-9


def test_free_grid_path_is_the_octile_distance() -> None:
    cost = np.zeros((40, 60), np.uint8)
    path = astar_cells(cost, (2, 3), (55, 30))
    assert path_cost(cost, path) == pytest.approx(27 * math.sqrt(2) + 26, rel=2e-6)


def test_inflation_cost_pushes_the_path_away_from_a_wall() -> None:
    """Hugging a costly band is avoided when a free detour exists, and taken when cost_weight is 0."""
    cost = np.zeros((30, 40), np.uint8)
    cost[10:20, 5:35] = 200  # an expensive band across the straight line
    cost[14:16, 5:35] = 254
    straight = astar_cells(cost, (20, 2), (20, 27), AStarConfig(cost_weight=0.0))
    careful = astar_cells(cost, (20, 2), (20, 27), AStarConfig(cost_weight=10.0))
    in_band = [int(np.sum(cost[p[:, 1], p[:, 0]] == 200)) for p in (careful, straight)]
    assert in_band[0] < in_band[1]


@pytest.mark.parametrize("value", [253, 254, 255])
def test_refuses_a_start_in_a_blocked_cell(value: int) -> None:
    cost = np.zeros((10, 10), np.uint8)
    cost[2, 3] = value
    with pytest.raises(StartOccupied, match=r"cell \(3, 2\)"):
        astar_cells(cost, (3, 2), (8, 8))


def test_refuses_a_goal_in_a_lethal_cell_naming_metres_and_cells() -> None:
    cost = np.zeros((10, 10), np.uint8)
    cost[8, 8] = 254
    with pytest.raises(GoalOccupied, match=r"\(2\.10, 2\.10\) m \[cell \(8, 8\)\].*lethal"):
        plan_world(cost, 0.25, (0.0, 0.0), (0.1, 0.1), (2.1, 2.1))


def test_refuses_an_end_outside_the_costmap() -> None:
    cost = np.zeros((10, 10), np.uint8)
    with pytest.raises(GoalOccupied, match="outside"):
        plan_world(cost, 0.1, (0.0, 0.0), (0.5, 0.5), (5.0, 0.5))
    with pytest.raises(StartOccupied, match="outside"):
        astar_cells(cost, (-1, 0), (5, 5))


def test_unknown_cells_block_even_with_a_permissive_threshold() -> None:
    cost = np.zeros((5, 9), np.uint8)
    cost[:, 4] = 255
    with pytest.raises(NoPathFound, match=r"cell \(0, 0\) to cell \(8, 0\)"):
        astar_cells(cost, (0, 0), (8, 0), AStarConfig(lethal_threshold=255))
    cost[2, 4] = 254  # passable only when lethal_threshold is 255
    assert len(astar_cells(cost, (0, 0), (8, 0), AStarConfig(lethal_threshold=255))) > 0
    with pytest.raises(NoPathFound):
        astar_cells(cost, (0, 0), (8, 0))


def test_errors_are_navigation_errors() -> None:
    assert issubclass(StartOccupied, NavigationError) and issubclass(NoPathFound, NavigationError)


def test_start_equal_to_goal_is_a_one_cell_path() -> None:
    assert astar_cells(np.zeros((3, 3), np.uint8), (1, 1), (1, 1)).tolist() == [[1, 1]]


def test_rejects_a_non_uint8_costmap() -> None:
    with pytest.raises(ValueError, match="uint8"):
        astar_cells(np.zeros((3, 3)), (0, 0), (2, 2))


@pytest.mark.parametrize("field", [{"cost_weight": -1.0}, {"lethal_threshold": 0}, {"lethal_threshold": 256}])
def test_config_rejects_invalid_values(field: dict[str, float]) -> None:
    with pytest.raises(ValueError):
        AStarConfig(**field)  # type: ignore[arg-type]


def cells_touched(
    a: npt.NDArray[np.float64], b: npt.NDArray[np.float64], resolution: float
) -> set[tuple[int, int]]:
    """Cells a segment between two world points passes through, by dense sampling."""
    t = np.linspace(0.0, 1.0, 4000)[:, None]
    p = a + t * (b - a)
    return {(int(x), int(y)) for x, y in np.floor(p / resolution)}


@pytest.mark.parametrize("seed", range(6))
def test_smoothed_path_never_crosses_a_lethal_cell(seed: int) -> None:
    rng = np.random.default_rng(100 + seed)
    lethal = rng.random((60, 60)) < 0.08
    cost = np.where(lethal, 254, 0).astype(np.uint8)
    cost[:3, :3] = 0
    cost[-3:, -3:] = 0
    res = 0.1
    try:
        path = plan_world(cost, res, (0.0, 0.0), (0.05, 0.05), (5.95, 5.95))
    except NoPathFound:
        pytest.skip("this seed walls the corners off")
    raw = astar_cells(cost, (0, 0), (59, 59))
    assert len(path) < len(raw)
    assert np.allclose(path[0], [0.05, 0.05]) and np.allclose(path[-1], [5.95, 5.95])
    for a, b in itertools.pairwise(path):
        for ix, iy in cells_touched(a, b, res):
            assert cost[iy, ix] < 253, f"segment {a} -> {b} crosses lethal cell {(ix, iy)}"


def test_smoothing_keeps_out_of_costlier_bands_than_the_raw_path() -> None:
    cost = np.zeros((20, 20), np.uint8)
    cost[5:15, 5:15] = 180  # an expensive square the raw path goes round
    raw = astar_cells(cost, (2, 2), (17, 17), AStarConfig(cost_weight=20.0))
    assert (cost[raw[:, 1], raw[:, 0]] == 0).all()
    kept = smooth_cells(cost, raw)
    for a, b in itertools.pairwise(kept):
        for ix, iy in cells_touched(a + 0.5, b + 0.5, 1.0):
            assert cost[iy, ix] == 0


def test_smoothing_a_straight_corridor_keeps_only_the_ends() -> None:
    cost = np.full((5, 30), 254, np.uint8)
    cost[2, :] = 0
    path = plan_world(cost, 0.05, (1.0, 2.0), (1.01, 2.11), (2.49, 2.11))
    np.testing.assert_allclose(path, [[1.025, 2.125], [2.475, 2.125]])


def test_unsmoothed_world_path_is_every_cell_centre() -> None:
    cost = np.zeros((4, 4), np.uint8)
    path = plan_world(cost, 0.5, (-1.0, -1.0), (-0.9, -0.9), (0.9, 0.9), AStarConfig(smooth=False))
    assert path.tolist() == [[-0.75, -0.75], [-0.25, -0.25], [0.25, 0.25], [0.75, 0.75]]


def test_queue_compaction_keeps_the_lowest_entry_of_each_open_cell() -> None:
    """When the pool fills up, stale entries go and one entry per open cell stays, in its bucket."""
    word = np.zeros(8, np.int64)
    word[[0, 2, 4, 5, 7]] = 1 << 5  # open (reached, not closed)
    word[[1, 6]] = (1 << 5) | 8  # closed
    head = np.full(4, -1, np.int32)
    cells = np.zeros(12, np.int32)
    links = np.full(12, -1, np.int32)
    # bucket (absolute) -> cells of its list, head first; the current bucket is 5 (slot 1)
    lists = {5: [7, 0, 6], 6: [2, 0, 4], 7: [4, 5], 8: [7, 1]}
    node = 0
    for bucket, members in lists.items():
        for c in reversed(members):
            cells[node], links[node], head[bucket & 3] = c, head[bucket & 3], node
            node += 1
    kept = _compact_queue(head, cells, links, word, 5)

    def bucket_list(bucket: int) -> list[int]:
        out, n = [], head[bucket & 3]
        while n >= 0:
            out.append(int(cells[n]))
            n = links[n]
        return out

    assert kept == 5
    assert [bucket_list(b) for b in (5, 6, 7, 8)] == [[7, 0], [2, 4], [5], []]
    assert sorted(cells[:kept].tolist()) == [0, 2, 4, 5, 7]
    assert word.tolist() == [32, 40, 32, 0, 32, 32, 40, 32]  # the marks are undone


@pytest.mark.parametrize("word_type", [np.int32, np.int64])  # the default word, and past cost_weight 8.9
@pytest.mark.parametrize("seed", [1, 2])
@pytest.mark.parametrize(
    ("config", "capacity"), [(AStarConfig(), 96), (AStarConfig(cost_weight=5.0, allow_diagonal=False), 64)]
)
def test_a_queue_compacted_when_full_still_finds_the_least_cost_path(
    seed: int, config: AStarConfig, capacity: int, word_type: type[np.signedinteger[Any]]
) -> None:
    """A capacity a little above the open cells forces compactions; one below them is refused."""
    rng = np.random.default_rng(seed)
    cost = rng.integers(0, 200, (30, 40)).astype(np.uint8)
    cost[rng.random((30, 40)) < 0.15] = 254
    cost[0, 0] = cost[-1, -1] = 0
    padded, shift = _pad(cost)
    start, goal = 1 << shift, (30 << shift) | 39  # cells (0, 0) and (39, 29)
    factor = _step_factors(config)

    def search(capacity: int) -> npt.NDArray[np.int64]:
        word = np.zeros(padded.size, word_type)
        assert _search(padded, shift, start, goal, factor, config.allow_diagonal, word, capacity) > 0
        path: npt.NDArray[np.int64] = _trace(word, shift, start, goal)
        return path

    best = dijkstra_cost(cost, (0, 0), (39, 29), config)
    assert path_cost(cost, search(capacity), config) == pytest.approx(best, rel=2e-6)
    with pytest.raises(MemoryError):
        search(16)


def floor_of_rooms(rng: np.random.Generator, size: int) -> npt.NDArray[np.uint8]:
    """Rooms 24 cells wide with 4-cell doors, clutter and an inflation-like cost band by the walls."""
    lethal = np.zeros((size, size), bool)
    for k in range(24, size, 24):
        lethal[k, :] = lethal[:, k] = True
        for s in range(0, size, 24):
            lethal[k, s + int(rng.integers(2, 18)) :][:4] = False
            lethal[s + int(rng.integers(2, 18)) :, k][:4] = False
    for _ in range(size * size // 400):
        x, y = rng.integers(0, size - 3, 2)
        lethal[y : y + 3, x : x + 3] = True
    distance = ndimage.distance_transform_edt(~lethal)
    cost = np.where(distance <= 1.0, 253, np.clip(252 * np.exp(-(distance - 1.0)), 0, 252)).astype(np.uint8)
    cost[lethal] = 254
    return cost


@pytest.mark.parametrize("seed", range(8))
@pytest.mark.parametrize(
    "config",
    [AStarConfig(), AStarConfig(cost_weight=0.0), AStarConfig(cost_weight=20.0, allow_diagonal=False)],
)
def test_path_cost_equals_the_previous_search_on_random_floors(seed: int, config: AStarConfig) -> None:
    """The integer bucket search finds paths as cheap as the floating-point heap search it replaced
    (``astar_reference``, issue 24), on floors of rooms and on noise, between random free cells."""
    rng = np.random.default_rng(seed)
    cost = floor_of_rooms(rng, 120) if seed % 2 else random_costmap(rng, 90, 110)
    free = np.argwhere(cost < 253)
    for _ in range(3):
        i, j = rng.choice(len(free), 2, replace=False)
        start, goal = (int(free[i][1]), int(free[i][0])), (int(free[j][1]), int(free[j][0]))
        try:
            before = reference.astar_cells(cost, start, goal, reference.AStarConfig(*astuple(config)))
        except reference.NoPathFound:
            with pytest.raises(NoPathFound):
                astar_cells(cost, start, goal, config)
            continue
        path = astar_cells(cost, start, goal, config)
        assert tuple(path[0]) == start and tuple(path[-1]) == goal
        assert_valid_path(cost, path, config)
        assert path_cost(cost, path, config) == pytest.approx(path_cost(cost, before, config), rel=2e-6)
