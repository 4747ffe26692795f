"""A planned path in the episode frame."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Path:
    """Polyline ``points`` ``(N, 2)`` (m, episode frame) from the start (first point, the
    exact start position; when that lies in a blocked cell the second point is the free
    cell it was snapped to) to the goal (last point, a free cell centre). ``cost`` is the
    planner's weighted length (m; unknown cells weighted by the planner's unknown cost);
    ``expanded`` the number of A* nodes it took."""

    points: FloatArray
    cost: float
    expanded: int = 0

    @property
    def goal(self) -> FloatArray:
        return np.asarray(self.points[-1])

    @property
    def length(self) -> float:
        """Euclidean length of the polyline (m)."""
        if self.points.shape[0] < 2:
            return 0.0
        return float(np.linalg.norm(np.diff(self.points, axis=0), axis=1).sum())
