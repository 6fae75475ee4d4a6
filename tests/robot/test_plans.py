"""The plan book: every path of a reply gets its own id, old replies expire, a stale plan says why."""

from __future__ import annotations

import datetime as dt

import pytest

from birs_core.bim.rooms import resolve_space
from birs_core.bim.site_status import effective_status
from birs_core.robot.plans import PlanBook, PlanStale
from birs_core.topology.build import build_hypergraph
from birs_core.topology.planner import Plan, PlannerConfig, plan
from birs_core.topology.weights import WeightsConfig, compute_weights
from tests.conftest import sample_building


def _plan(start: str, goal: str) -> tuple[Plan, str, str]:
    building = sample_building()
    graph = build_hypergraph(building, effective_status(building, {}))
    weights = compute_weights(graph, WeightsConfig(), dt.date(2026, 12, 13))
    a, b = resolve_space(building, start).global_id, resolve_space(building, goal).global_id
    return plan(graph, weights, a, b, PlannerConfig(alternatives=3)), a, b


def test_each_path_of_a_reply_gets_its_own_id_and_comes_back_first() -> None:
    result, a, b = _plan("CORRIDOR OUEST", "CORRIDOR EST")
    book = PlanBook()
    site = object()
    ids = book.offer(result, a, b, site)
    assert len(ids) == len(result.paths) >= 2 and len(set(ids)) == len(ids)
    for plan_id, path in zip(ids, result.paths, strict=True):
        offered = book.get(plan_id)
        assert offered is not None and offered.plan.best is path
        assert set(offered.plan.paths) == set(result.paths)
        book.check(offered, a, b, site, "CORRIDOR OUEST")  # still holds


def test_only_the_last_replies_are_kept_and_ids_differ_between_books() -> None:
    result, a, b = _plan("CORRIDOR OUEST", "CORRIDOR EST")
    book = PlanBook(keep=2)
    first = book.offer(result, a, b, None)
    book.offer(result, a, b, None)
    third = book.offer(result, a, b, None)
    assert all(book.get(i) is None for i in first)  # expired
    assert all(book.get(i) is not None for i in third)
    assert not set(third) & set(PlanBook().offer(result, a, b, None))  # a restarted robot's ids are new


def test_a_plan_from_another_room_to_another_goal_or_on_another_site_is_stale() -> None:
    result, a, b = _plan("CORRIDOR OUEST", "CORRIDOR EST")
    book = PlanBook()
    site = object()
    offered = book.get(book.offer(result, a, b, site)[0])
    assert offered is not None
    with pytest.raises(PlanStale, match="starts in CORRIDOR OUEST, the robot stands in SALLE 103 now"):
        book.check(offered, "elsewhere", b, site, "SALLE 103")
    with pytest.raises(PlanStale, match="leads to CORRIDOR EST, not to the goal sent"):
        book.check(offered, a, "elsewhere", site, "CORRIDOR OUEST")
    with pytest.raises(PlanStale, match="site status or the weights changed"):
        book.check(offered, a, b, object(), "CORRIDOR OUEST")
