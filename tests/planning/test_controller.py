"""Path following with discrete actions, stuck detection, recovery and the initial spin."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.mapping.synthetic import render_depth, room_boxes

from sernav.geometry import CameraIntrinsics, Pose2D, heading_vector
from sernav.mapping import NavigationMap
from sernav.planning import (
    Controller,
    ControllerConfig,
    Path,
    StuckConfig,
    StuckDetector,
    collision_point,
    heading_error,
    recovery_actions,
    spin_actions,
)
from sernav.planning.controller import point_at_arc_length, project_on_polyline
from sernav.types import Action

#: A small camera keeps the mapped scenes below fast; the map layers do not depend on it.
SMALL = CameraIntrinsics(width=160, height=120, hfov_deg=79.0)
STEP = 0.25
TURN = math.radians(30.0)


def apply(pose: Pose2D, action: Action) -> Pose2D:
    """Ideal Habitat motion (no obstacles)."""
    if action == Action.MOVE_FORWARD:
        x, y = pose.xy + STEP * heading_vector(pose.yaw)
        return Pose2D(float(x), float(y), pose.yaw)
    if action == Action.TURN_LEFT:
        return Pose2D(pose.x, pose.y, pose.yaw + TURN)
    if action == Action.TURN_RIGHT:
        return Pose2D(pose.x, pose.y, pose.yaw - TURN)
    return pose


def line(*pts: tuple[float, float]) -> Path:
    return Path(points=np.array(pts, dtype=np.float64), cost=0.0)


def test_goal_on_the_left_turns_left_then_stops_turning() -> None:
    ctrl = Controller(ControllerConfig())
    pose = Pose2D(0.0, 0.0, 0.0)
    path = line((0.0, 0.0), (0.0, 3.0))  # straight to the agent's left
    actions = []
    for _ in range(4):
        a = ctrl.next_action(pose, path)
        actions.append(a)
        pose = apply(pose, a)
    assert actions == [Action.TURN_LEFT, Action.TURN_LEFT, Action.TURN_LEFT, Action.MOVE_FORWARD]
    assert ctrl.next_action(Pose2D(0.0, 0.0, 0.0), line((0, 0), (0.0, -3.0))) == Action.TURN_RIGHT


def test_aligned_agent_moves_forward_and_small_errors_do_not_turn() -> None:
    ctrl = Controller(ControllerConfig())
    path = line((0.0, 0.0), (3.0, 0.0))
    assert ctrl.next_action(Pose2D(0.0, 0.0, 0.0), path) == Action.MOVE_FORWARD
    assert ctrl.next_action(Pose2D(0.0, 0.0, math.radians(14.0)), path) == Action.MOVE_FORWARD
    assert ctrl.next_action(Pose2D(0.0, 0.0, math.radians(16.0)), path) == Action.TURN_RIGHT


def test_goal_reached_gives_stop() -> None:
    ctrl = Controller(ControllerConfig(goal_tolerance_m=0.25))
    path = line((0.0, 0.0), (1.0, 0.0))
    assert ctrl.goal_reached(Pose2D(0.8, 0.0, 0.0), path)
    assert ctrl.next_action(Pose2D(0.8, 0.0, 0.0), path) == Action.STOP
    assert not ctrl.goal_reached(Pose2D(0.7, 0.0, 0.0), path)


@settings(max_examples=40, deadline=None)
@given(
    st.floats(-math.pi, math.pi),
    st.lists(st.tuples(st.floats(-4.0, 4.0), st.floats(-4.0, 4.0)), min_size=1, max_size=4),
)
def test_following_reaches_the_end_of_any_polyline(yaw: float, waypoints: list) -> None:  # type: ignore[type-arg]
    ctrl = Controller(ControllerConfig())
    pts = np.array([(0.0, 0.0), *waypoints], dtype=np.float64)
    path = Path(points=pts, cost=0.0)
    pose = Pose2D(0.0, 0.0, yaw)
    budget = int(4 * path.length / STEP) + 12 * (len(pts) + 1) + 10
    for _ in range(budget):
        a = ctrl.next_action(pose, path)
        if a == Action.STOP:
            break
        pose = apply(pose, a)
    assert ctrl.goal_reached(pose, path)


def test_polyline_helpers() -> None:
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]])
    assert project_on_polyline(pts, np.array([0.5, 0.3])) == pytest.approx(0.5)
    assert project_on_polyline(pts, np.array([1.4, 0.6])) == pytest.approx(1.6)
    np.testing.assert_allclose(point_at_arc_length(pts, 1.5), [1.0, 0.5])
    np.testing.assert_allclose(point_at_arc_length(pts, 9.0), [1.0, 1.0])
    np.testing.assert_allclose(point_at_arc_length(pts, -1.0), [0.0, 0.0])
    assert heading_error(Pose2D(0, 0, 0), np.array([0.0, 1.0])) == pytest.approx(math.pi / 2)
    assert Controller(ControllerConfig()).face(Pose2D(0, 0, 0), np.array([1.0, 0.1])) is None


def test_collisions_make_the_agent_stuck() -> None:
    det = StuckDetector(StuckConfig(max_consecutive_collisions=2))
    pose = Pose2D(0.0, 0.0, 0.0)
    det.observe(pose, None)
    det.observe(pose, Action.MOVE_FORWARD)
    assert det.collided and not det.stuck
    det.observe(pose, Action.MOVE_FORWARD)
    assert det.consecutive_collisions == 2 and det.stuck
    det.reset()
    assert not det.stuck
    det.observe(pose, None)
    det.observe(Pose2D(0.25, 0.0, 0.0), Action.MOVE_FORWARD)
    assert not det.collided and det.consecutive_collisions == 0


def test_no_progress_fires_after_the_window_but_not_during_a_spin() -> None:
    cfg = StuckConfig(no_progress_steps=24)
    det = StuckDetector(cfg)
    pose = Pose2D(1.0, 1.0, 0.0)
    det.observe(pose, None)
    for a in spin_actions():
        pose = apply(pose, a)
        det.observe(pose, a)
        assert not det.stuck
    for k in range(11):  # oscillate left / right on the spot
        a = Action.TURN_LEFT if k % 2 else Action.TURN_RIGHT
        pose = apply(pose, a)
        det.observe(pose, a)
    assert det.no_progress and det.stuck
    # Walking away clears it.
    for _ in range(2):
        pose = apply(pose, Action.MOVE_FORWARD)
        det.observe(pose, Action.MOVE_FORWARD)
    assert not det.no_progress


def test_spin_and_recovery_sequences() -> None:
    assert spin_actions() == [Action.TURN_LEFT] * 12
    assert spin_actions(3, Action.TURN_RIGHT) == [Action.TURN_RIGHT] * 3
    with pytest.raises(ValueError, match="TURN_LEFT or TURN_RIGHT"):
        spin_actions(direction=Action.MOVE_FORWARD)
    cfg = StuckConfig(recovery_turns=3, recovery_forward_steps=2)
    assert (
        recovery_actions(Action.TURN_RIGHT, cfg)
        == [Action.TURN_RIGHT] * 3 + [Action.MOVE_FORWARD] * 2
    )
    with pytest.raises(ValueError):
        recovery_actions(Action.STOP, cfg)
    np.testing.assert_allclose(
        collision_point(Pose2D(1.0, 2.0, math.pi / 2), 0.18, 0.1), [1.0, 2.28], atol=1e-12
    )


@settings(max_examples=40, deadline=None)
@given(st.floats(-math.pi, math.pi), st.floats(-math.pi, math.pi))
def test_face_turns_the_short_way_and_converges(yaw: float, bearing: float) -> None:
    ctrl = Controller(ControllerConfig())
    target = np.array([2.0 * math.cos(bearing), 2.0 * math.sin(bearing)])
    pose = Pose2D(0.0, 0.0, yaw)
    first = ctrl.face(pose, target)
    err = heading_error(pose, target)
    if abs(err) <= math.radians(15.0):
        assert first is None
    else:
        assert first == (Action.TURN_LEFT if err > 0 else Action.TURN_RIGHT)
    for _ in range(7):  # at most 180 deg / 30 deg = 6 turns
        a = ctrl.face(pose, target)
        if a is None:
            break
        pose = apply(pose, a)
    assert ctrl.face(pose, target) is None
    assert abs(heading_error(pose, target)) <= math.radians(15.0) + 1e-9


def test_controller_follows_a_u_turn_in_order_and_stops_at_the_end() -> None:
    """Out along y = 0 and back along y = 0.3: progress never jumps to the return leg."""
    ctrl = Controller(ControllerConfig())
    path = line((0.0, 0.0), (2.0, 0.0), (2.0, 0.3), (0.0, 0.3))
    pose = Pose2D(0.0, 0.0, 0.0)
    xs = []
    actions = []
    for _ in range(60):
        a = ctrl.next_action(pose, path)
        actions.append(a)
        if a == Action.STOP:
            break
        pose = apply(pose, a)
        xs.append(pose.x)
    assert actions[-1] == Action.STOP
    assert max(xs) >= 1.5  # went out to the far end first
    assert float(np.linalg.norm(pose.xy - path.goal)) < 0.25
    assert set(actions) <= {Action.MOVE_FORWARD, Action.TURN_LEFT, Action.TURN_RIGHT, Action.STOP}
    # A new path object restarts the progress from its beginning.
    again = line((0.0, 0.0), (2.0, 0.0), (2.0, 0.3), (0.0, 0.3))
    assert ctrl.next_action(Pose2D(0.0, 0.0, 0.0), again) == Action.MOVE_FORWARD


def test_no_progress_needs_a_full_window() -> None:
    det = StuckDetector(StuckConfig(no_progress_steps=5, min_progress_m=0.2))
    pose = Pose2D(0.0, 0.0, 0.0)
    for _ in range(4):
        det.observe(pose, Action.TURN_LEFT)
        assert not det.no_progress
    det.observe(pose, Action.TURN_LEFT)
    assert det.no_progress
    # Turns are never collisions, however little the agent moves.
    assert det.consecutive_collisions == 0 and not det.collided


def mapped_corridor(wall_on_right: bool) -> NavigationMap:
    """The agent at the origin, facing +x, a wall 0.3 m to one side, open space on the other."""
    y0, y1 = (-0.4, -0.3) if wall_on_right else (0.3, 0.4)
    wall = (-2.0, y0, 0.0, 3.0, y1, 2.5)
    boxes = [*room_boxes(-2.0, -2.5, 3.0, 2.5), wall]
    nav = NavigationMap(SMALL)
    for k in range(12):
        pose = Pose2D(0.0, 0.0, k * math.pi / 6)
        nav.update(render_depth(pose, boxes, SMALL), pose)
    return nav


@pytest.mark.parametrize("wall_on_right", [True, False])
def test_recovery_turns_away_from_the_blocked_side(wall_on_right: bool) -> None:
    nav = mapped_corridor(wall_on_right)
    pose = Pose2D(0.0, 0.0, 0.0)
    turn = nav.freer_turn(pose)
    assert turn == (Action.TURN_LEFT if wall_on_right else Action.TURN_RIGHT)
    cfg = StuckConfig()
    actions = recovery_actions(turn, cfg)
    for a in actions:
        pose = apply(pose, a)
    # After the recovery the agent has turned away from the wall and walked off it.
    away = pose.y if wall_on_right else -pose.y
    assert away > 0.3


def test_collision_marks_block_the_plan_straight_ahead() -> None:
    nav = NavigationMap(SMALL)
    boxes = room_boxes(-2.0, -2.5, 4.0, 2.5)
    for k in range(12):
        p = Pose2D(0.0, 0.0, k * math.pi / 6)
        nav.update(render_depth(p, boxes, SMALL), p)
    pose = Pose2D(0.0, 0.0, 0.0)
    goal = np.array([2.0, 0.0])
    before = nav.plan(pose.xy, goal)
    assert before is not None and float(np.abs(before.points[:, 1]).max()) < 0.1
    # Something the camera cannot see (glass) stops the agent: repeated collisions ahead.
    det = StuckDetector(StuckConfig())
    det.observe(pose, None)
    for _ in range(2):
        det.observe(pose, Action.MOVE_FORWARD)
        assert det.collided
        nav.mark_obstacle(collision_point(pose, 0.18, 0.1), 0.1)
    assert det.stuck
    after = nav.plan(pose.xy, goal)
    assert after is not None
    assert float(np.abs(after.points[:, 1]).max()) > 0.2  # goes around the marked disc
    assert not nav.is_navigable(collision_point(pose, 0.18, 0.1))
