"""ObjectNav measures with habitat-lab's exact definitions, one small object per metric.

Like habitat-lab's ``Measure`` classes, each has ``reset(state)`` at episode start and
``update(state)`` after every step, and exposes ``value``. They read a
:class:`MeasureState` that the environment fills in; SPL and SoftSPL read DistanceToGoal.

- DistanceToGoal: geodesic distance to the nearest view point of any goal instance.
- Success: STOP was called and DistanceToGoal < success_distance (strict).
- SPL: success * d0 / max(d0, path), d0 = DistanceToGoal at reset, path = sum of the
  Euclidean lengths of the agent's steps.
- SoftSPL: max(0, 1 - d / d0) * d0 / max(d0, path).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

Position = tuple[float, float, float]


@dataclass
class MeasureState:
    """What the measures read from the environment at each update."""

    position: Position
    called_stop: bool


class DistanceToGoal:
    """Geodesic distance to the goal, recomputed when the agent moved more than 1e-4 m."""

    uuid = "distance_to_goal"

    def __init__(self, geodesic: Callable[[Position], float]) -> None:
        self._geodesic = geodesic
        self._last: Position | None = None
        self.value = math.inf

    def reset(self, state: MeasureState) -> None:
        self._last = None
        self.update(state)

    def update(self, state: MeasureState) -> None:
        if self._last is None or _dist(self._last, state.position) > 1e-4:
            self.value = float(self._geodesic(state.position))
            self._last = state.position


class Success:
    uuid = "success"

    def __init__(self, distance: DistanceToGoal, success_distance: float) -> None:
        self._distance = distance
        self._success_distance = success_distance
        self.value = 0.0

    def reset(self, state: MeasureState) -> None:
        self.update(state)

    def update(self, state: MeasureState) -> None:
        reached = self._distance.value < self._success_distance
        self.value = 1.0 if (state.called_stop and reached) else 0.0


class SPL:
    uuid = "spl"

    def __init__(self, distance: DistanceToGoal, success: Success) -> None:
        self._distance = distance
        self._success = success
        self._start_distance = 0.0
        self._path_length = 0.0
        self._previous: Position | None = None
        self.value = 0.0

    def reset(self, state: MeasureState) -> None:
        self._start_distance = self._distance.value
        self._path_length = 0.0
        self._previous = state.position
        self.value = 0.0
        self.update(state)

    def update(self, state: MeasureState) -> None:
        if self._previous is not None:
            self._path_length += _dist(self._previous, state.position)
        self._previous = state.position
        self.value = self._success.value * _efficiency(self._start_distance, self._path_length)

    @property
    def path_length(self) -> float:
        return self._path_length


class SoftSPL(SPL):
    uuid = "soft_spl"

    def update(self, state: MeasureState) -> None:
        if self._previous is not None:
            self._path_length += _dist(self._previous, state.position)
        self._previous = state.position
        d0 = self._start_distance
        progress = max(0.0, 1.0 - self._distance.value / d0) if d0 > 0 else 1.0
        self.value = progress * _efficiency(d0, self._path_length)


def _efficiency(start_distance: float, path_length: float) -> float:
    denom = max(start_distance, path_length)
    return start_distance / denom if denom > 0 else 1.0


def _dist(a: Position, b: Position) -> float:
    return math.sqrt((a[0] - b[0]) ** 2 + (a[1] - b[1]) ** 2 + (a[2] - b[2]) ** 2)


class ObjectNavMeasures:
    """The four ObjectNav measures wired together, updated in dependency order."""

    def __init__(self, geodesic: Callable[[Position], float], success_distance: float) -> None:
        self.distance_to_goal = DistanceToGoal(geodesic)
        self.success = Success(self.distance_to_goal, success_distance)
        self.spl = SPL(self.distance_to_goal, self.success)
        self.soft_spl = SoftSPL(self.distance_to_goal, self.success)
        self._ordered = (self.distance_to_goal, self.success, self.spl, self.soft_spl)

    def reset(self, state: MeasureState) -> None:
        for m in self._ordered:
            m.reset(state)

    def update(self, state: MeasureState) -> None:
        for m in self._ordered:
            m.update(state)

    def values(self) -> dict[str, float]:
        return {m.uuid: float(m.value) for m in self._ordered}
