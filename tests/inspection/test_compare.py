"""The as-built comparison on the sample building: missions driven in a world that differs from the model.

One mission drives CORRIDOR OUEST → CORRIDOR CENTRAL → LABORATOIRE 102 past a box in the central
corridor, in a world where the partition x = 20 (between LABORATOIRE 102 and SALLE 103) was never
built; the same mission in a world equal to the model must report nothing. Cheaper cases cast
scans from a few poses without driving.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from birs_core.inspection.compare import CompareConfig, Comparison, compare_scans
from birs_core.inspection.errors import InspectionError, ModelMismatch
from birs_core.mapping.rasterize import rasterize_storey
from birs_core.navigation.world import Obstacle, make_world
from tests.conftest import sample_building
from tests.inspection.worlds import BOX, REMOVED, VITRE, cast_log, mission, wall_named, without_walls


def room_named(comparison: Comparison, name: str):  # type: ignore[no-untyped-def]
    return next(r for r in comparison.rooms if r.name == name)


def test_the_box_in_the_corridor_is_unexpected_in_that_corridor_with_its_centre_and_area() -> None:
    _, comparison = mission(as_built=True)
    found = [u for r in comparison.rooms for u in r.unexpected]
    assert len(found) == 1
    corridor = room_named(comparison, "CORRIDOR CENTRAL")
    assert corridor.unexpected == tuple(found)
    box = found[0]
    assert math.dist(box.center, BOX.center) < 0.2
    assert 0.12 <= box.area_m2 <= 0.45  # 0.24 m² planned; the lidar sees the faces it faces


def test_the_wall_never_built_is_missing_with_its_global_id_in_the_room_it_was_faced_from() -> None:
    building = sample_building()
    _, comparison = mission(as_built=True)
    found = [m for r in comparison.rooms for m in r.missing]
    assert [m.wall for m in found] == [wall_named(building, REMOVED).global_id]
    assert found[0] in room_named(comparison, "LABORATOIRE 102").missing
    assert 1.0 < found[0].length_m <= 7.9  # the partition is 7.85 m long


def test_a_world_equal_to_the_model_shows_no_deviation() -> None:
    _, comparison = mission(as_built=False)
    assert comparison.rooms
    assert [(r.name, r.unexpected, r.missing) for r in comparison.rooms if r.unexpected or r.missing] == []


def test_coverage_is_a_share_and_higher_in_the_rooms_driven_through() -> None:
    log, comparison = mission(as_built=False)
    coverage = {r.name: r.coverage for r in comparison.rooms}
    assert all(c is None or 0.0 <= c <= 1.0 for c in coverage.values())
    driven = {"CORRIDOR CENTRAL", "LABORATOIRE 102"}
    glimpsed = [c for name, c in coverage.items() if name not in driven and name != "CORRIDOR OUEST" and c]
    assert min(coverage[n] or 0.0 for n in driven) > 0.7
    assert glimpsed and max(glimpsed) < min(coverage[n] or 0.0 for n in driven)
    assert comparison.scans_used + comparison.scans_skipped == len(log)


def test_glass_is_never_reported_although_every_beam_passes_through_it() -> None:
    building = sample_building()
    grid = rasterize_storey(building, building.storeys[0].global_id)
    log = cast_log(building, make_world(grid), VITRE)
    comparison = compare_scans(building, log)
    assert all(not r.missing and not r.unexpected for r in comparison.rooms)
    vitre = room_named(comparison, "CORRIDOR VITRE")
    # the curtain wall, which no beam can see, is not counted: the opaque rest was all faced
    assert vitre.coverage is not None and vitre.coverage > 0.9


def test_a_glass_wall_removed_from_the_world_is_not_missing_either() -> None:
    building = sample_building()
    glass = next(w for w in building.walls if w.is_glass)
    grid = rasterize_storey(building, building.storeys[0].global_id)
    world = without_walls(building, [glass.global_id])(grid, ())
    comparison = compare_scans(building, cast_log(building, world, VITRE))
    assert [m.wall for r in comparison.rooms for m in r.missing] == []


def test_uncertain_scans_are_skipped_and_widen_nothing_into_a_deviation() -> None:
    building = sample_building()
    grid = rasterize_storey(building, building.storeys[0].global_id)
    world = without_walls(building, [wall_named(building, REMOVED).global_id])(grid, ())
    poses = [(x, 17.0, yaw) for x in (12.0, 14.0, 16.0) for yaw in (0.0, 1.0, -1.0)]
    sure = compare_scans(building, cast_log(building, world, poses))
    assert [m.wall_name for r in sure.rooms for m in r.missing] == [REMOVED]
    lost = compare_scans(building, cast_log(building, world, poses, std=0.5))
    assert lost.scans_used == 0 and lost.scans_skipped == len(poses) and lost.rooms == ()


def test_a_tolerance_larger_than_the_box_hides_it_and_a_bad_tolerance_is_refused() -> None:
    building = sample_building()
    grid = rasterize_storey(building, building.storeys[0].global_id)
    world = make_world(grid, [Obstacle("box", (15.0, 11.5), (0.6, 0.4))])
    poses = [(x, 11.5, 0.0) for x in (11.0, 12.0, 13.0)] + [(x, 11.5, math.pi) for x in (17.0, 18.0)]
    log = cast_log(building, world, poses)
    seen = compare_scans(building, log)
    assert [room_named(seen, "CORRIDOR CENTRAL").name] == [r.name for r in seen.rooms if r.unexpected]
    assert all(not r.unexpected for r in compare_scans(building, log, CompareConfig(tolerance=2.0)).rooms)
    with pytest.raises(InspectionError, match="tolerance"):
        CompareConfig(tolerance=math.nan)


def test_scans_of_another_model_are_refused() -> None:
    building = sample_building()
    log = dataclasses.replace(
        cast_log(building, make_world(rasterize_storey(building, building.storeys[0].global_id)), VITRE[:2]),
        model="0123456789abcdef",
    )
    with pytest.raises(ModelMismatch, match="another model"):
        compare_scans(building, log)


def test_an_open_door_leaf_is_not_an_unexpected_object_but_a_box_by_the_door_is() -> None:
    """D-103 at (24, 13) opens into CORRIDOR CENTRAL: its leaf, open at right angles, stands there."""
    building = sample_building()
    grid = rasterize_storey(building, building.storeys[0].global_id)
    leaf = Obstacle("box", (23.55, 12.5), (0.9, 0.06), math.pi / 2)
    poses = [(x, 11.3, yaw) for x in (21.0, 22.0, 25.0, 26.0) for yaw in (0.0, math.pi)]
    log = cast_log(building, make_world(grid, [leaf]), poses)
    assert all(not r.unexpected for r in compare_scans(building, log).rooms)
    kept = compare_scans(building, log, CompareConfig(ignore_door_leaves=False))
    assert [r.name for r in kept.rooms if r.unexpected] == ["CORRIDOR CENTRAL"]
    box = Obstacle("box", (23.5, 12.3), (0.6, 0.4))
    boxed = compare_scans(building, cast_log(building, make_world(grid, [box]), poses))
    assert [r.name for r in boxed.rooms if r.unexpected] == ["CORRIDOR CENTRAL"]


def test_a_log_without_scans_or_with_wide_scans_compares_to_what_it_holds() -> None:
    building = sample_building()
    grid = rasterize_storey(building, building.storeys[0].global_id)
    empty = cast_log(building, make_world(grid), [])
    assert compare_scans(building, empty).rooms == ()
    log = cast_log(building, make_world(grid), VITRE[:6])
    narrow = compare_scans(building, log, CompareConfig(chunk_beams=1))  # one scan a chunk
    assert narrow == compare_scans(building, log)


def test_a_pose_error_the_covariance_admits_widens_the_tolerance_and_one_it_hides_does_not() -> None:
    """Scans cast from the corridor's centre line but recorded 0.15 m north of it."""
    building = sample_building()
    grid = rasterize_storey(building, building.storeys[0].global_id)
    truth = [(x, 11.5, yaw) for x in np.arange(5.0, 26.0, 1.0) for yaw in (0.0, math.pi / 2, -math.pi / 2)]
    shifted = np.asarray(truth) + np.array([0.0, 0.15, 0.0])

    def recorded(std: float) -> Comparison:
        log = cast_log(building, make_world(grid), truth, std=std)
        return compare_scans(building, dataclasses.replace(log, pose=shifted))

    overconfident = recorded(0.01)
    assert any(r.unexpected or r.missing for r in overconfident.rooms)
    honest = recorded(0.1)
    assert all(not r.unexpected and not r.missing for r in honest.rooms)
