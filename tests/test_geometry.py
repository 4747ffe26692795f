"""Frames and sign conventions of sernav.geometry: property tests and one hand-computed case."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from sernav.geometry import (
    CameraIntrinsics,
    GridSpec,
    Pose2D,
    camera_to_episode,
    camera_to_world_rotation,
    depth_to_camera_points,
    episode_to_camera,
    episode_to_plan,
    heading_vector,
    plan_to_start_frame,
    pose_from_gps_compass,
    project_to_pixels,
    quaternion_to_yaw,
    relative_yaw,
    world_to_camera,
    wrap_angle,
    wrap_angles,
    yaw_forward_plan,
    yaw_to_quaternion,
)

HABITAT_CAMERA = CameraIntrinsics(width=640, height=480, hfov_deg=79.0)

finite = st.floats(min_value=-1e4, max_value=1e4, allow_nan=False, allow_infinity=False)
coords = st.floats(min_value=-50.0, max_value=50.0, allow_nan=False, allow_infinity=False)
yaws = st.floats(min_value=-10.0, max_value=10.0, allow_nan=False, allow_infinity=False)
poses = st.builds(Pose2D, x=coords, y=coords, yaw=yaws)


def angle_diff(a: float, b: float) -> float:
    return abs(wrap_angle(a - b))


# ------------------------------------------------------------------------------ angles


@given(finite)
def test_wrap_angle_range_and_equivalence(angle: float) -> None:
    w = wrap_angle(angle)
    assert -math.pi <= w < math.pi
    turns = (angle - w) / (2.0 * math.pi)
    assert abs(turns - round(turns)) < 1e-6


@given(arrays(np.float64, st.integers(1, 20), elements=finite))
def test_wrap_angles_matches_scalar(angles: np.ndarray) -> None:
    got = wrap_angles(angles)
    want = np.array([wrap_angle(float(a)) for a in angles])
    np.testing.assert_allclose(got, want, atol=1e-9)
    assert bool(np.all((got >= -math.pi) & (got < math.pi)))


@given(yaws)
def test_quaternion_yaw_round_trip(yaw: float) -> None:
    q = yaw_to_quaternion(yaw)
    assert abs(np.linalg.norm(q) - 1.0) < 1e-12
    assert angle_diff(quaternion_to_yaw(q), yaw) < 1e-9
    # q and -q are the same rotation.
    assert angle_diff(quaternion_to_yaw(tuple(-c for c in q)), yaw) < 1e-9  # type: ignore[arg-type]


def test_quaternion_left_turn_faces_minus_x() -> None:
    # Habitat: yaw +90 deg (left) turns the -z forward vector to -x.
    fx, fz = yaw_forward_plan(math.pi / 2)
    assert fx == pytest.approx(-1.0)
    assert fz == pytest.approx(0.0, abs=1e-12)
    assert quaternion_to_yaw(yaw_to_quaternion(math.pi / 2)) == pytest.approx(math.pi / 2)


# ------------------------------------------------------------------------------ frames


@given(poses, arrays(np.float64, (5, 3), elements=coords), st.floats(0.1, 2.0))
def test_camera_episode_round_trip(pose: Pose2D, pts: np.ndarray, height: float) -> None:
    ep = camera_to_episode(pts, pose, height)
    back = episode_to_camera(ep, pose, height)
    np.testing.assert_allclose(back, pts, atol=1e-7)
    # Rigid motion: distances between points are kept.
    d_cam = np.linalg.norm(pts[0] - pts[1:], axis=1)
    d_ep = np.linalg.norm(ep[0] - ep[1:], axis=1)
    np.testing.assert_allclose(d_ep, d_cam, atol=1e-7)


@given(poses, st.floats(0.1, 10.0))
def test_camera_axes_in_episode_frame(pose: Pose2D, d: float) -> None:
    h = 0.88
    ahead = camera_to_episode(np.array([[0.0, 0.0, -d]]), pose, h)[0]
    np.testing.assert_allclose(ahead[:2], pose.xy + d * heading_vector(pose.yaw), atol=1e-9)
    assert ahead[2] == pytest.approx(h)
    # Camera +x (image right) is the agent's right: the heading turned by -90 degrees.
    right = camera_to_episode(np.array([[d, 0.0, 0.0]]), pose, h)[0]
    np.testing.assert_allclose(
        right[:2], pose.xy + d * heading_vector(pose.yaw - math.pi / 2), atol=1e-9
    )
    up = camera_to_episode(np.array([[0.0, d, 0.0]]), pose, h)[0]
    assert up[2] == pytest.approx(h + d)


@settings(max_examples=30)
@given(
    arrays(np.float64, (6, 8), elements=st.floats(0.05, 20.0)),
    st.floats(30.0, 120.0),
)
def test_project_inverts_depth_to_camera_points(depth: np.ndarray, hfov: float) -> None:
    intr = CameraIntrinsics(width=8, height=6, hfov_deg=hfov)
    pts = depth_to_camera_points(depth, intr)
    assert pts.shape == (48, 3)
    np.testing.assert_allclose(-pts[:, 2], depth.ravel(), rtol=1e-12)
    uv = project_to_pixels(pts, intr)
    vs, us = np.nonzero(np.ones_like(depth, dtype=bool))
    np.testing.assert_allclose(uv[:, 0], us + 0.5, atol=1e-9)
    np.testing.assert_allclose(uv[:, 1], vs + 0.5, atol=1e-9)


def test_depth_to_camera_points_drops_no_hit_and_masked() -> None:
    intr = CameraIntrinsics(width=4, height=2, hfov_deg=90.0)
    depth = np.array([[1.0, 0.0, 2.0, 3.0], [0.0, 1.0, 1.0, 1.0]])
    mask = np.ones((2, 4), dtype=bool)
    mask[0, 3] = False
    pts = depth_to_camera_points(depth, intr, mask)
    assert pts.shape == (5, 3)
    np.testing.assert_allclose(sorted(-pts[:, 2]), [1.0, 1.0, 1.0, 1.0, 2.0])


def test_intrinsics_habitat_values() -> None:
    fx = 320.0 / math.tan(math.radians(39.5))
    assert HABITAT_CAMERA.fx == pytest.approx(fx)
    assert HABITAT_CAMERA.fy == HABITAT_CAMERA.fx
    assert math.degrees(HABITAT_CAMERA.vfov_rad) == pytest.approx(63.5, abs=0.1)


@given(st.integers(2, 1280), st.integers(2, 960), st.floats(20.0, 150.0))
def test_intrinsics_from_hfov(width: int, height: int, hfov: float) -> None:
    intr = CameraIntrinsics(width=width, height=height, hfov_deg=hfov)
    half = math.radians(hfov) / 2.0
    # The left and right image edges are the HFOV's edges; pixels are square.
    assert (0.0 - intr.cx) / intr.fx == pytest.approx(-math.tan(half))
    assert (width - intr.cx) / intr.fx == pytest.approx(math.tan(half))
    assert intr.fy == intr.fx
    assert math.tan(intr.vfov_rad / 2.0) == pytest.approx(height / width * math.tan(half))
    # The OpenGL projection maps the image corners' rays to NDC +-1.
    corner = np.array([math.tan(half), math.tan(intr.vfov_rad / 2.0), -1.0, 1.0]) * 2.0
    clip = intr.projection_matrix(0.1, 100.0).astype(np.float64) @ corner
    np.testing.assert_allclose(clip[:2] / clip[3], [1.0, 1.0], rtol=1e-5)


@settings(max_examples=60)
@given(
    st.tuples(coords, coords),
    yaws,
    st.tuples(coords, coords),
    yaws,
    st.integers(0, 639),
    st.integers(0, 479),
    st.floats(0.1, 5.0),
)
def test_depth_pixel_to_world_through_gps_compass(
    start: tuple[float, float],
    start_yaw: float,
    agent: tuple[float, float],
    yaw: float,
    u: int,
    v: int,
    d: float,
) -> None:
    """A depth pixel lifted by the agent (camera -> episode frame from gps/compass -> plan)
    lands where the simulator's camera (world frame) says it is."""
    h = 0.88
    depth = np.zeros((480, 640))
    depth[v, u] = d
    cam = depth_to_camera_points(depth, HABITAT_CAMERA)
    assert cam.shape == (1, 3)
    eye = np.array([agent[0], h, agent[1]])
    world = eye + camera_to_world_rotation(yaw) @ cam[0]
    np.testing.assert_allclose(world_to_camera(world, tuple(eye), yaw)[0], cam[0], atol=1e-7)
    gps = np.array(plan_to_start_frame(agent, start, start_yaw))
    compass = np.array([relative_yaw(yaw, start_yaw)])
    ep = camera_to_episode(cam, pose_from_gps_compass(gps, compass), h)[0]
    plan = episode_to_plan((float(ep[0]), float(ep[1])), start, start_yaw)
    np.testing.assert_allclose(plan, (world[0], world[2]), atol=1e-6)
    assert ep[2] == pytest.approx(world[1])
    # ... and projects back onto the same pixel.
    uv = project_to_pixels(world_to_camera(world, tuple(eye), yaw), HABITAT_CAMERA)[0]
    np.testing.assert_allclose(uv, (u + 0.5, v + 0.5), atol=1e-6)


# ------------------------------------------------------------------------------- grids


grid_specs = st.builds(
    GridSpec,
    origin=st.tuples(coords, coords),
    resolution=st.sampled_from([0.05, 0.1, 0.25, 1.0]),
    shape=st.tuples(st.integers(1, 500), st.integers(1, 500)),
)


@given(grid_specs, arrays(np.int64, (10, 2), elements=st.integers(-1000, 1000)))
def test_grid_cell_point_round_trip(spec: GridSpec, cells: np.ndarray) -> None:
    np.testing.assert_array_equal(spec.to_cell(spec.to_point(cells)), cells)


@given(grid_specs, arrays(np.float64, (10, 2), elements=coords))
def test_grid_point_lies_in_its_cell(spec: GridSpec, pts: np.ndarray) -> None:
    centres = spec.to_point(spec.to_cell(pts))
    assert bool(np.all(np.abs(centres - pts) <= spec.resolution / 2 + 1e-9))


@given(grid_specs, arrays(np.float64, (10, 2), elements=coords))
def test_grid_metres_to_cell_to_metres_is_stable(spec: GridSpec, pts: np.ndarray) -> None:
    """Snapping to cell centres is idempotent, and contains() agrees with the extent."""
    cells = spec.to_cell(pts)
    centres = spec.to_point(cells)
    np.testing.assert_array_equal(spec.to_cell(centres), cells)
    lo = np.asarray(spec.origin)
    hi = lo + np.asarray(spec.shape) * spec.resolution
    inside = np.all((centres > lo) & (centres < hi), axis=1)
    np.testing.assert_array_equal(spec.contains(cells), inside)


def test_grid_first_coordinate_is_row() -> None:
    spec = GridSpec(origin=(-1.0, -2.0), resolution=0.5, shape=(4, 8))
    np.testing.assert_array_equal(spec.to_cell(np.array([[0.2, -1.9]])), [[2, 0]])
    assert spec.contains(np.array([[3, 7], [4, 0], [0, -1]])).tolist() == [True, False, False]


# --------------------------------------------------------------- gps / compass / start


@given(
    st.tuples(coords, coords),
    yaws,
    st.tuples(coords, coords),
    yaws,
    st.floats(0.0, 5.0),
)
def test_start_frame_consistent_with_episode_pose(
    start: tuple[float, float],
    start_yaw: float,
    point: tuple[float, float],
    yaw: float,
    step: float,
) -> None:
    """Walking forward in the world moves the episode-frame pose along its heading."""

    def pose_at(p: tuple[float, float], agent_yaw: float) -> Pose2D:
        gps = np.array(plan_to_start_frame(p, start, start_yaw), dtype=np.float32)
        compass = np.array([relative_yaw(agent_yaw, start_yaw)], dtype=np.float32)
        return pose_from_gps_compass(gps, compass)

    fx, fz = yaw_forward_plan(yaw)
    moved = (point[0] + step * fx, point[1] + step * fz)
    p0, p1 = pose_at(point, yaw), pose_at(moved, yaw)
    want = p0.xy + step * heading_vector(p0.yaw)
    np.testing.assert_allclose(p1.xy, want, atol=1e-3)  # float32 sensors
    # Distances are kept between the plan and the episode frame.
    d_plan = math.hypot(point[0] - start[0], point[1] - start[1])
    assert math.hypot(p0.x, p0.y) == pytest.approx(d_plan, abs=1e-3)
    assert angle_diff(p0.yaw, yaw - start_yaw) < 1e-6
    # At the start the pose is the origin with yaw 0.
    p_start = pose_at(start, start_yaw)
    assert p_start.x == pytest.approx(0.0, abs=1e-9)
    assert p_start.y == pytest.approx(0.0, abs=1e-9)
    assert p_start.yaw == pytest.approx(0.0, abs=1e-9)


def test_hand_computed_left_turn_then_forward() -> None:
    """Start at the origin, yaw 0; turn 30 deg left, move 0.25 m forward."""
    start, start_yaw = (0.0, 0.0), 0.0
    yaw = math.radians(30.0)
    fx, fz = yaw_forward_plan(yaw)
    pos = (0.25 * fx, 0.25 * fz)
    assert pos == pytest.approx((-0.125, -0.2165), abs=1e-4)
    gps = plan_to_start_frame(pos, start, start_yaw)
    compass = relative_yaw(yaw, start_yaw)
    assert gps == pytest.approx((0.2165, -0.125), abs=1e-4)
    assert compass == pytest.approx(0.5236, abs=1e-4)
    pose = pose_from_gps_compass(np.array(gps), np.array([compass]))
    assert (pose.x, pose.y, pose.yaw) == pytest.approx((0.2165, 0.125, 0.5236), abs=1e-4)
    np.testing.assert_allclose(pose.xy, 0.25 * heading_vector(pose.yaw), atol=1e-12)
