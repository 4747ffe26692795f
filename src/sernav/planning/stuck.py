"""Stuck detection and recovery.

:class:`StuckDetector` is fed the pose after every step and the action that led to it. A
MOVE_FORWARD that moved the agent less than ``collision_displacement_m`` was a collision
(Habitat does not slide). The agent is *stuck* after ``max_consecutive_collisions``
collisions in a row, or when its position stayed within ``min_progress_m`` for
``no_progress_steps`` steps (turning on the spot, oscillating).

Recovery, wired by the navigation loop: on a collision mark the cell in front of the agent
blocked (:func:`collision_point` -> ``NavigationMap.mark_obstacle``) and replan; when stuck,
play :func:`recovery_actions` (turn away from the blocked side, then walk) and reset the
detector.
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np
from numpy.typing import NDArray

from sernav.geometry import Pose2D, heading_vector
from sernav.planning.config import StuckConfig
from sernav.types import Action

FloatArray = NDArray[np.float64]


def collision_point(pose: Pose2D, agent_radius: float, mark_radius: float) -> FloatArray:
    """Centre of the disc to mark blocked after a collision: just in front of the body."""
    return np.asarray(pose.xy + (agent_radius + mark_radius) * heading_vector(pose.yaw))


def recovery_actions(turn: Action, config: StuckConfig) -> list[Action]:
    """Turn ``config.recovery_turns`` times in direction ``turn``, then walk forward."""
    if turn not in (Action.TURN_LEFT, Action.TURN_RIGHT):
        raise ValueError(f"recovery turn must be TURN_LEFT or TURN_RIGHT, not {turn.name}")
    return [turn] * config.recovery_turns + [Action.MOVE_FORWARD] * config.recovery_forward_steps


class StuckDetector:
    """Collision and no-progress bookkeeping of one episode."""

    def __init__(self, config: StuckConfig) -> None:
        self.config = config
        self._positions: deque[tuple[float, float]] = deque(maxlen=config.no_progress_steps)
        self._last: Pose2D | None = None
        self.consecutive_collisions = 0
        self.collided = False

    def reset(self) -> None:
        """Forget the history (after a recovery, or at a new episode)."""
        self._positions.clear()
        self._last = None
        self.consecutive_collisions = 0
        self.collided = False

    def observe(self, pose: Pose2D, action: Action | None) -> None:
        """Record the pose reached by ``action`` (None for the first pose of an episode)."""
        self.collided = False
        if action == Action.MOVE_FORWARD and self._last is not None:
            moved = math.hypot(pose.x - self._last.x, pose.y - self._last.y)
            self.collided = moved < self.config.collision_displacement_m
            self.consecutive_collisions = self.consecutive_collisions + 1 if self.collided else 0
        self._last = pose
        self._positions.append((pose.x, pose.y))

    @property
    def no_progress(self) -> bool:
        if len(self._positions) < self.config.no_progress_steps:
            return False
        pts = np.asarray(self._positions)
        spread = np.linalg.norm(pts - pts[0], axis=1).max()
        return bool(spread < self.config.min_progress_m)

    @property
    def stuck(self) -> bool:
        return (
            self.consecutive_collisions >= self.config.max_consecutive_collisions
            or self.no_progress
        )
