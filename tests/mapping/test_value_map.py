"""Value map: cone confidence and VLFM fusion on hand-computed cells."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from sernav.geometry import GridSpec, Pose2D
from sernav.mapping import ValueMap, ValueMapConfig, ViewFootprint, Window, cone_confidence
from sernav.mapping.value_map import fuse

HFOV = math.radians(79.0)
SPEC = GridSpec(origin=(-5.0, -5.0), resolution=0.05, shape=(200, 200))


def cell_at(xy: tuple[float, float]) -> tuple[int, int]:
    rc = SPEC.to_cell(np.array([xy]))[0]
    return int(rc[0]), int(rc[1])


def footprint_of(*xys: tuple[float, float]) -> ViewFootprint:
    """A footprint that saw exactly the cells holding ``xys``."""
    win = Window(0, 200, 0, 200)
    visible = np.zeros((200, 200), dtype=bool)
    for xy in xys:
        visible[cell_at(xy)] = True
    return ViewFootprint(win, visible)


def test_cone_confidence_values() -> None:
    c = cone_confidence(np.array([0.0, HFOV / 4, -HFOV / 4, HFOV / 2, HFOV]), HFOV, 0.25)
    # cos^2(0) = 1; cos^2(pi/4) = 0.5 -> 0.25 + 0.75 * 0.5; cos^2(pi/2) = 0 -> floor.
    np.testing.assert_allclose(c, [1.0, 0.625, 0.625, 0.25, 0.25], atol=1e-12)


@given(st.floats(-math.pi, math.pi), st.floats(0.0, 0.9))
def test_cone_confidence_bounded_and_symmetric(angle: float, floor: float) -> None:
    c = float(cone_confidence(np.array([angle]), HFOV, floor)[0])
    assert floor - 1e-12 <= c <= 1.0 + 1e-12
    assert c == pytest.approx(float(cone_confidence(np.array([-angle]), HFOV, floor)[0]))


@given(st.floats(0.0, 1.0), st.floats(0.0, 1.0), st.floats(0.0, 1.0), st.floats(0.01, 1.0))
def test_fusion_formula(v_old: float, c_old: float, v_new: float, c_new: float) -> None:
    v, c = fuse(np.array([v_old]), np.array([c_old]), np.array([v_new]), np.array([c_new]))
    assert float(v[0]) == pytest.approx((c_old * v_old + c_new * v_new) / (c_old + c_new))
    assert float(c[0]) == pytest.approx((c_old**2 + c_new**2) / (c_old + c_new))
    assert min(v_old, v_new) - 1e-12 <= float(v[0]) <= max(v_old, v_new) + 1e-12


def test_hand_computed_fusion_sequence() -> None:
    vm = ValueMap(SPEC, HFOV, ValueMapConfig())
    cell_xy = (2.0, 0.0)
    rc = cell_at(cell_xy)
    centre = SPEC.to_point(np.array([rc]))[0]
    # 1) Seen on the optical axis with score 0.8: c = 1, v = 0.8.
    pose = Pose2D(0.0, float(centre[1]), 0.0)
    vm.update(0.8, pose, footprint_of(cell_xy))
    assert vm.value[rc] == pytest.approx(0.8)
    assert vm.confidence[rc] == pytest.approx(1.0)
    # 2) Seen at a bearing of HFOV/4 with score 0.2: c = 0.625.
    yaw = math.atan2(float(centre[1]) - pose.y, float(centre[0]) - pose.x) - HFOV / 4
    vm.update(0.2, Pose2D(pose.x, pose.y, yaw), footprint_of(cell_xy))
    v2 = (1.0 * 0.8 + 0.625 * 0.2) / 1.625
    c2 = (1.0 + 0.625**2) / 1.625
    assert vm.value[rc] == pytest.approx(v2, abs=1e-6)
    assert vm.confidence[rc] == pytest.approx(c2, abs=1e-6)
    # 3) Seen near the FOV edge (c = 0.25 + 0.75 cos^2(0.45 pi) ~ 0.268 < 0.35 and < c2):
    #    skipped, the cell keeps its state.
    yaw = math.atan2(float(centre[1]) - pose.y, float(centre[0]) - pose.x) - 0.45 * HFOV
    vm.update(0.0, Pose2D(pose.x, pose.y, yaw), footprint_of(cell_xy))
    assert vm.value[rc] == pytest.approx(v2, abs=1e-6)
    assert vm.confidence[rc] == pytest.approx(c2, abs=1e-6)
    # ... but the same low confidence on a fresh cell is taken.
    fresh_xy = (-2.0, 1.0)
    fc = cell_at(fresh_xy)
    fcentre = SPEC.to_point(np.array([fc]))[0]
    yaw = math.atan2(float(fcentre[1]) - pose.y, float(fcentre[0]) - pose.x) - 0.45 * HFOV
    vm.update(0.4, Pose2D(pose.x, pose.y, yaw), footprint_of(fresh_xy))
    c_edge = 0.25 + 0.75 * math.cos(0.45 * math.pi) ** 2
    assert vm.value[fc] == pytest.approx(0.4, abs=1e-6)
    assert vm.confidence[fc] == pytest.approx(c_edge, abs=1e-6)


def test_only_footprint_cells_change() -> None:
    vm = ValueMap(SPEC, HFOV, ValueMapConfig())
    vm.update(0.5, Pose2D(0.0, 0.0, 0.0), footprint_of((1.0, 0.0), (1.0, 0.3)))
    assert int(np.count_nonzero(vm.confidence)) == 2


def test_frontier_value_is_max_within_radius() -> None:
    vm = ValueMap(SPEC, HFOV, ValueMapConfig())
    vm.value[cell_at((1.0, 0.4))] = 0.9  # 0.4 m away: counts
    vm.value[cell_at((1.0, -0.6))] = 1.0  # 0.6 m away: does not
    vm.value[cell_at((1.0, 0.0))] = 0.3
    assert vm.max_within(np.array([1.025, 0.025]), 0.5) == pytest.approx(0.9)
    np.testing.assert_allclose(vm.values_at(np.array([[1.025, 0.025], [4.0, 4.0]])), [0.9, 0.0])
