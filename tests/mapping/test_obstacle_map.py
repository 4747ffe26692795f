"""Obstacle, explored and inflated layers from analytic depth images."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.mapping.synthetic import HABITAT, render_depth, room_boxes

from sernav.geometry import Pose2D
from sernav.mapping import MappingConfig, NavigationMap, Window
from sernav.mapping.obstacle_map import disc_kernel


def fresh() -> NavigationMap:
    return NavigationMap(HABITAT, MappingConfig())


def cell_centres(nav: NavigationMap, mask: np.ndarray) -> np.ndarray:
    return nav.spec.to_point(np.argwhere(mask))


def test_map_is_centred_on_the_start_and_covers_30_m() -> None:
    nav = fresh()
    assert nav.spec.shape == (1200, 1200)
    np.testing.assert_array_equal(nav.spec.to_cell(np.array([[0.0, 0.0]])), [[600, 600]])


@settings(max_examples=20, deadline=None)
@given(st.floats(1.0, 4.5), st.sampled_from([0.0, 0.5 * math.pi, math.pi, -0.5 * math.pi]))
def test_wall_ahead_gives_obstacles_at_its_distance(d: float, yaw: float) -> None:
    nav = fresh()
    pose = Pose2D(0.0, 0.0, yaw)
    # A wall perpendicular to the heading at distance d, expressed in the episode frame.
    if yaw == 0.0:
        wall = (d, -10.0, 0.0, d + 0.1, 10.0, 2.5)
    elif yaw == math.pi:
        wall = (-d - 0.1, -10.0, 0.0, -d, 10.0, 2.5)
    elif yaw > 0:
        wall = (-10.0, d, 0.0, 10.0, d + 0.1, 2.5)
    else:
        wall = (-10.0, -d - 0.1, 0.0, 10.0, -d, 2.5)
    nav.update(render_depth(pose, [wall]), pose)
    heading = np.array([math.cos(yaw), math.sin(yaw)])
    obstacle = cell_centres(nav, nav.obstacles.obstacle > 0)
    along = obstacle @ heading
    # Every obstacle cell holds the wall face (within a cell).
    assert float(along.min()) >= d - nav.spec.resolution
    assert float(along.max()) <= d + nav.spec.resolution
    # The wall spans the FOV: +-d tan(39.5 deg).
    across = obstacle @ np.array([-heading[1], heading[0]])
    half = d * math.tan(math.radians(39.5))
    assert float(across.max()) == pytest.approx(half, abs=0.1)
    assert float(across.min()) == pytest.approx(-half, abs=0.1)
    # In front of the wall (outside its inflation) the view is explored free space.
    free = cell_centres(nav, nav.obstacles.free() & (nav.obstacles.inflated == 0))
    assert float((free @ heading).max()) <= d - 0.18
    # Behind the wall nothing is known.
    explored = cell_centres(nav, nav.obstacles.explored > 0)
    assert float((explored @ heading).max()) <= d + nav.spec.resolution


def test_box_footprint_front_face_and_inflation() -> None:
    nav = fresh()
    pose = Pose2D(0.0, 0.0, 0.0)
    box = (2.0, -0.4, 0.0, 2.6, 0.4, 0.8)
    nav.update(render_depth(pose, [box]), pose)
    obstacle = cell_centres(nav, nav.obstacles.obstacle > 0)
    assert obstacle.shape[0] > 0
    # Seen from the front: the face at x = 2 across y in [-0.4, 0.4], and its top.
    assert float(obstacle[:, 0].min()) == pytest.approx(2.0, abs=0.05)
    assert float(obstacle[:, 1].min()) == pytest.approx(-0.4, abs=0.05)
    assert float(obstacle[:, 1].max()) == pytest.approx(0.4, abs=0.05)
    assert float(obstacle[:, 0].max()) <= 2.6 + 0.05
    # Inflation by the agent radius: 0.15 m in front of the face is blocked, 0.25 m is not.
    assert not nav.is_navigable(np.array([1.85, 0.0]))
    assert nav.is_navigable(np.array([1.72, 0.0]))
    assert not nav.is_navigable(np.array([2.2, -0.55]))
    assert nav.is_navigable(np.array([2.2, -0.65]))


def test_inflation_matches_a_full_map_dilation() -> None:
    """The windowed inflation equals dilating the whole obstacle layer at once."""
    import cv2

    nav = fresh()
    boxes = [*room_boxes(-2.0, -2.5, 4.0, 2.5), (1.5, -0.5, 0.0, 2.0, 0.0, 0.6)]
    for k in range(12):
        pose = Pose2D(0.3 * (k % 3), 0.0, k * math.pi / 6)
        nav.update(render_depth(pose, boxes), pose)
    kernel = disc_kernel(nav.obstacles.inflation_cells)
    full = cv2.dilate(nav.obstacles.obstacle, kernel)
    np.testing.assert_array_equal(nav.obstacles.inflated, full)


def test_explored_area_is_a_wedge_of_the_fov() -> None:
    nav = fresh()
    pose = Pose2D(0.0, 0.0, 0.0)
    nav.update(render_depth(pose, []), pose)
    ex = nav.obstacles.explored > 0
    pts = cell_centres(nav, np.ones_like(ex))
    flags = ex.ravel()
    half = math.radians(39.5)
    # Signed distance of each cell centre from the wedge's edges (positive inside) and
    # from its far side x = 5 m; cells clearly on one side must be explored / unknown
    # (rasterising allows one cell either way).
    to_edges = np.minimum(
        pts[:, 0] * math.sin(half) - pts[:, 1] * math.cos(half),
        pts[:, 0] * math.sin(half) + pts[:, 1] * math.cos(half),
    )
    to_far = 5.0 - pts[:, 0]
    res = nav.spec.resolution
    agent = np.linalg.norm(pts, axis=1) < 0.3
    inside = (to_edges > res) & (to_far > res)
    outside = ((to_edges < -res) | (to_far < -res)) & ~agent
    assert bool(flags[inside].all())
    assert not bool(flags[outside].any())
    # Area of the triangle: 5 m deep, 2 * 5 tan(39.5) wide (plus the agent's own disc).
    area = nav.obstacles.explored_area_m2()
    assert area == pytest.approx(25.0 * math.tan(math.radians(39.5)), rel=0.03)


def test_update_touches_only_the_view_window() -> None:
    nav = fresh()
    boxes = room_boxes(-3.0, -3.0, 3.0, 3.0)
    pose = Pose2D(0.0, 0.0, 0.0)
    nav.update(render_depth(pose, boxes), pose)
    before = (nav.obstacles.explored.copy(), nav.obstacles.obstacle.copy())
    pose2 = Pose2D(0.0, 0.0, math.pi)
    footprint = nav.update(render_depth(pose2, boxes), pose2)
    changed = (nav.obstacles.explored != before[0]) | (nav.obstacles.obstacle != before[1])
    rows, cols = np.nonzero(changed)
    win = footprint.window
    assert rows.size > 0
    assert bool(((rows >= win.r0) & (rows < win.r1) & (cols >= win.c0) & (cols < win.c1)).all())
    # The window is the view's reach (~5 m), not the 60 m map.
    assert max(win.shape) * nav.spec.resolution < 12.0


def test_agent_disc_is_cleared_and_collision_marks_block() -> None:
    nav = fresh()
    pose = Pose2D(0.0, 0.0, 0.0)
    nav.mark_obstacle(np.array([0.0, 0.0]), 0.1)
    assert not nav.is_navigable(np.array([0.0, 0.0]))
    nav.update(np.zeros((480, 640), dtype=np.float32), pose)
    assert nav.obstacles.obstacle[600, 600] == 0
    assert nav.is_navigable(np.array([0.0, 0.0]))
    nav.mark_obstacle(np.array([0.28, 0.0]), 0.1)
    nav.update(np.zeros((480, 640), dtype=np.float32), pose)
    assert nav.obstacles.obstacle[nav.spec.to_cell(np.array([[0.3, 0.0]]))[0].tolist()[0], 600]


def test_window_helpers() -> None:
    w = Window(2, 5, 3, 9)
    assert w.shape == (3, 6)
    assert w.grow(2, (6, 10)) == Window(0, 6, 1, 10)
    assert w.union(Window(0, 0, 0, 0)) == w
    assert Window(0, 1, 0, 1).union(w) == Window(0, 5, 0, 9)
    assert w.inner(Window(1, 6, 2, 10)) == (slice(1, 4), slice(1, 7))
    cells = np.array([[4, 4], [1, 8]])
    assert Window.around_cells(cells, (10, 10)) == Window(1, 5, 4, 9)


def test_inflation_kernel_radius() -> None:
    k = disc_kernel(0.18 / 0.05 + 0.5)
    assert k.shape == (9, 9)
    assert k[4, 0] == 1 and k[0, 4] == 1 and k[1, 1] == 0 and k[2, 1] == 1
    assert disc_kernel(0.5).tolist() == [[1]]
