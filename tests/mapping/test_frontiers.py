"""Frontiers: at the boundary of explored space, clustered, gone when unknown space is gone."""

from __future__ import annotations

import math

import cv2
import numpy as np
from tests.mapping.synthetic import HABITAT, render_depth, room_boxes

from sernav.geometry import GridSpec, Pose2D
from sernav.mapping import (
    FrontierConfig,
    FrontierMap,
    MappingConfig,
    NavigationMap,
    ObstacleConfig,
    ObstacleMap,
    Window,
)
from sernav.mapping.frontiers import split_cluster

CROSS = np.array([[0, 1, 0], [1, 1, 1], [0, 1, 0]], dtype=np.uint8)


def spin(nav: NavigationMap, pose_xy: tuple[float, float], boxes: list) -> None:  # type: ignore[type-arg]
    for k in range(12):
        pose = Pose2D(pose_xy[0], pose_xy[1], k * math.pi / 6)
        nav.update(render_depth(pose, boxes), pose)


def reference_frontier_cells(nav: NavigationMap) -> np.ndarray:
    """Frontier cells computed on the whole map at once."""
    om = nav.obstacles
    unknown = (om.explored == 0).astype(np.uint8)
    near_unknown = cv2.dilate(unknown, CROSS) > 0
    return np.asarray(om.free() & (om.inflated == 0) & near_unknown)


def test_single_view_frontiers_lie_on_the_explored_boundary() -> None:
    nav = NavigationMap(HABITAT)
    pose = Pose2D(0.0, 0.0, 0.0)
    nav.update(render_depth(pose, []), pose)
    frontiers = nav.frontiers()
    assert frontiers
    om = nav.obstacles
    unknown = cv2.dilate((om.explored == 0).astype(np.uint8), CROSS) > 0
    for f in frontiers:
        cells = nav.spec.to_cell(f.points)
        assert f.size == cells.shape[0] >= nav.config.frontiers.min_cells
        assert bool(om.free()[cells[:, 0], cells[:, 1]].all())
        assert bool(unknown[cells[:, 0], cells[:, 1]].all())
        assert nav.is_navigable(f.waypoint)
        # The waypoint is one of the cluster's cells, the nearest to its centroid.
        d = np.linalg.norm(f.points - f.centroid, axis=1)
        np.testing.assert_allclose(np.linalg.norm(f.waypoint - f.centroid), d.min())
    # The far edge at x = 5 m is a frontier.
    assert any(float(np.abs(f.points[:, 0] - 5.0).max()) < 0.1 for f in frontiers)
    # Long edges are split so no part reaches farther than 1.5 m from its centroid.
    for f in frontiers:
        assert float(np.linalg.norm(f.points - f.centroid, axis=1).max()) <= 1.5 + 1e-9


def test_incremental_frontier_layer_matches_full_recompute() -> None:
    nav = NavigationMap(HABITAT)
    boxes = [*room_boxes(-2.0, -3.0, 7.0, 3.0), (2.0, -0.5, 0.0, 2.6, 0.5, 0.75)]
    for k in range(6):
        pose = Pose2D(0.25 * k, 0.0, k * math.pi / 3)
        nav.update(render_depth(pose, boxes), pose)
        np.testing.assert_array_equal(nav.frontier_map.cells > 0, reference_frontier_cells(nav))


def test_frontiers_vanish_in_a_fully_seen_room() -> None:
    nav = NavigationMap(HABITAT)
    boxes = room_boxes(-2.0, -2.0, 2.0, 2.0)
    spin(nav, (0.0, 0.0), boxes)
    assert nav.frontiers() == []


def test_frontier_at_an_open_doorway() -> None:
    """A closed room with a 1 m gap in the far wall: one frontier, in the gap."""
    nav = NavigationMap(HABITAT)
    h = 2.5
    boxes = [
        (-2.1, -2.1, 0.0, -2.0, 2.1, h),
        (-2.1, -2.1, 0.0, 2.1, -2.0, h),
        (-2.1, 2.0, 0.0, 2.1, 2.1, h),
        # Far wall at x = 2 with a door between y = -0.5 and y = 0.5, a corridor behind.
        (2.0, -2.1, 0.0, 2.1, -0.5, h),
        (2.0, 0.5, 0.0, 2.1, 2.1, h),
        (2.0, -0.6, 0.0, 9.0, -0.5, h),
        (2.0, 0.5, 0.0, 9.0, 0.6, h),
    ]
    spin(nav, (0.0, 0.0), boxes)
    frontiers = nav.frontiers()
    assert len(frontiers) == 1
    f = frontiers[0]
    assert float(f.points[:, 0].min()) > 2.0
    assert float(np.abs(f.points[:, 1]).max()) < 0.5
    assert f.waypoint[0] > 5.0  # the corridor is seen up to the 5 m range


def test_small_clusters_are_dropped() -> None:
    nav = NavigationMap(HABITAT, MappingConfig(frontiers=FrontierConfig(min_cells=10_000)))
    pose = Pose2D(0.0, 0.0, 0.0)
    nav.update(render_depth(pose, []), pose)
    assert nav.frontiers() == []


def test_split_cluster_halves_a_long_line() -> None:
    spec = GridSpec(origin=(0.0, 0.0), resolution=0.05, shape=(100, 100))
    line = np.stack([np.full(80, 5), np.arange(80)], axis=1).astype(np.int64)  # 4 m long
    parts = split_cluster(line, spec, 1.5)
    assert sum(p.shape[0] for p in parts) == 80
    # 4 m: halves reach 1 m from their centroids, within 1.5 m.
    assert len(parts) == 2
    for p in parts:
        centred = spec.to_point(p) - spec.to_point(p).mean(axis=0)
        assert float(np.linalg.norm(centred, axis=1).max()) <= 1.5
    assert split_cluster(line, spec, None)[0] is line
    assert split_cluster(np.zeros((0, 2), dtype=np.int64), spec, 1.5) == []


def hand_made_frontiers(min_cells: int) -> list:  # type: ignore[type-arg]
    """All known and free except a one-cell hole and a 1 x 10 unknown strip."""
    spec = GridSpec(origin=(0.0, 0.0), resolution=0.05, shape=(60, 60))
    om = ObstacleMap(spec, ObstacleConfig())
    om.explored[:] = 1
    om.explored[10, 10] = 0
    om.explored[40, 20:30] = 0
    om.known = Window(0, 60, 0, 60)
    fm = FrontierMap(om, FrontierConfig(min_cells=min_cells, split_radius_m=None))
    fm.refresh(om.known)
    return fm.frontiers()


def test_clusters_are_8_connected_small_ones_dropped_one_waypoint_each() -> None:
    # The hole's four neighbours touch diagonally: one cluster of 4 (< 5 cells: dropped);
    # the strip's ring is one cluster of 10 + 10 + 2 cells.
    kept = hand_made_frontiers(min_cells=5)
    assert [f.size for f in kept] == [22]
    both = hand_made_frontiers(min_cells=4)
    assert sorted(f.size for f in both) == [4, 22]
    spec = GridSpec(origin=(0.0, 0.0), resolution=0.05, shape=(60, 60))
    for f in both:
        assert f.waypoint.shape == (2,)
        # The waypoint is a cell of its own cluster (so it is free and navigable).
        assert bool((np.abs(f.points - f.waypoint).sum(axis=1) < 1e-9).any())
    ring = next(f for f in both if f.size == 22)
    np.testing.assert_allclose(ring.centroid, spec.to_point(np.array([[40, 24.5]]))[0])
