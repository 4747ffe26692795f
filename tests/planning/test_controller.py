"""Path following with discrete actions, stuck detection, recovery and the initial spin."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sernav.geometry import Pose2D, heading_vector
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
