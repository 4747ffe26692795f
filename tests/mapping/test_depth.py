"""Depth decoding and the per-view geometry (obstacle points, visibility polygon)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from tests.mapping.synthetic import CAMERA_HEIGHT, HABITAT, render_depth

from sernav.errors import EpisodeError
from sernav.geometry import Pose2D
from sernav.mapping import DepthConfig, DepthProjector, ObstacleConfig, denormalize_depth


def projector(stride: int = 4) -> DepthProjector:
    return DepthProjector(
        HABITAT, CAMERA_HEIGHT, DepthConfig(pixel_stride=stride), ObstacleConfig()
    )


def test_denormalize_depth_values_and_no_hit() -> None:
    obs = np.array([[[0.0], [1.0]], [[0.5], [0.1]]], dtype=np.float32)
    d = denormalize_depth(obs)
    assert d.shape == (2, 2)
    assert d.dtype == np.float32
    np.testing.assert_allclose(d, [[0.0, 5.0], [2.75, 0.95]], atol=1e-6)


@given(st.floats(0.5, 5.0))
def test_denormalize_inverts_env_normalisation(metres: float) -> None:
    obs = np.array([[(min(max(metres, 0.5), 5.0) - 0.5) / 4.5]], dtype=np.float32)
    got = float(denormalize_depth(obs)[0, 0])
    if obs[0, 0] > 0:
        assert got == pytest.approx(metres, abs=1e-5)
    else:
        assert got == 0.0


@given(
    arrays(
        np.float32,
        st.tuples(st.integers(1, 40), st.integers(1, 40)),
        elements=st.floats(-1.0, 1.0, width=32),
    ),
    st.floats(0.0, 1.0),
    st.floats(1.5, 10.0),
)
def test_denormalize_matches_the_formula(obs: np.ndarray, lo: float, hi: float) -> None:
    got = denormalize_depth(obs, lo, hi)
    want = np.where(obs > 0.0, lo + obs.astype(np.float64) * (hi - lo), 0.0)
    assert got.dtype == np.float32 and got.shape == obs.shape
    np.testing.assert_allclose(got, want, rtol=1e-6, atol=1e-5)


def test_denormalize_rejects_nan_and_bad_shape() -> None:
    with pytest.raises(EpisodeError, match="non-finite"):
        denormalize_depth(np.array([[np.nan, 0.2]]))
    with pytest.raises(EpisodeError, match="2 non-finite"):
        denormalize_depth(np.array([[np.inf, 0.2], [0.1, -np.inf]], dtype=np.float32))
    with pytest.raises(EpisodeError, match="shape"):
        denormalize_depth(np.zeros((2, 2, 3)))


def test_view_rejects_wrong_image_size() -> None:
    with pytest.raises(EpisodeError, match="expected 480x640"):
        projector().view(np.zeros((10, 10), dtype=np.float32), Pose2D(0, 0, 0))


@given(st.floats(0.6, 4.8), st.floats(-math.pi, math.pi))
def test_constant_depth_wall_points_on_the_wall_plane(d: float, yaw: float) -> None:
    """A wall filling the view at z-distance d: every obstacle point is d ahead."""
    pose = Pose2D(1.0, -2.0, yaw)
    depth = np.full((480, 640), d, dtype=np.float32)
    view = projector().view(depth, pose)
    assert view.obstacle_xy.shape[0] > 0
    rel = view.obstacle_xy - pose.xy
    forward = rel @ np.array([math.cos(yaw), math.sin(yaw)])
    np.testing.assert_allclose(forward, d, atol=1e-9)
    # Lateral extent is the FOV at that distance.
    lateral = rel @ np.array([-math.sin(yaw), math.cos(yaw)])
    half = d * math.tan(math.radians(39.5))
    assert float(np.abs(lateral).max()) <= half
    assert float(np.abs(lateral).max()) > 0.97 * half
    # Every column's free ray ends on the wall.
    ends = view.polygon_xy[1:] - pose.xy
    np.testing.assert_allclose(ends @ np.array([math.cos(yaw), math.sin(yaw)]), d, atol=1e-9)


def test_height_band_selects_obstacle_rows() -> None:
    """Only pixels whose height is in [0.2, 1.0] m become obstacle points."""
    d = 2.0
    depth = np.full((480, 640), d, dtype=np.float32)
    proj = projector(stride=1)
    view = proj.view(depth, Pose2D(0, 0, 0))
    v = np.arange(480) + 0.5
    heights = CAMERA_HEIGHT - (v - 240.0) / HABITAT.fy * d
    rows_in_band = int(((heights >= 0.2) & (heights <= 1.0)).sum())
    assert view.obstacle_xy.shape[0] == rows_in_band * 640


def test_max_range_pixels_are_free_but_not_obstacles() -> None:
    depth = np.full((480, 640), 5.0, dtype=np.float32)
    view = projector().view(depth, Pose2D(0, 0, 0))
    assert view.obstacle_xy.shape[0] == 0
    np.testing.assert_allclose(view.polygon_xy[1:, 0], 5.0, atol=1e-9)


def test_no_hit_columns_have_no_free_range() -> None:
    depth = np.zeros((480, 640), dtype=np.float32)
    view = projector().view(depth, Pose2D(0.5, 0.5, 0))
    assert view.obstacle_xy.shape[0] == 0
    np.testing.assert_allclose(view.polygon_xy, 0.5)


def test_floor_only_view_is_free_to_max_range() -> None:
    pose = Pose2D(0, 0, 0)
    depth = render_depth(pose, [])
    view = projector().view(depth, pose)
    assert view.obstacle_xy.shape[0] == 0
    # Floor pixels reach max depth near the horizon, so every ray is free to z = 5 m.
    np.testing.assert_allclose(view.polygon_xy[1:, 0], 5.0, atol=1e-6)
    # Polygon runs counter-clockwise: from the agent's right (y < 0) to its left.
    assert view.polygon_xy[1, 1] < 0 < view.polygon_xy[-1, 1]


def test_low_box_stops_the_ray_at_its_face() -> None:
    pose = Pose2D(0, 0, 0)
    box = (2.0, -0.3, 0.0, 2.5, 0.3, 0.5)
    view = projector().view(render_depth(pose, [box]), pose)
    assert view.obstacle_xy.shape[0] > 0
    assert float(view.obstacle_xy[:, 0].min()) == pytest.approx(2.0, abs=1e-6)
    centre = view.polygon_xy[1:][np.abs(view.polygon_xy[1:, 1]) < 0.1]
    np.testing.assert_allclose(centre[:, 0], 2.0, atol=0.01)
