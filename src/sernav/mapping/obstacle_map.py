"""Occupancy layers in the episode frame: obstacles, explored area, inflated obstacles.

Cells are *unknown* (never inside a visibility polygon), *obstacle* (an obstacle point fell
in them), or *free* (explored and no obstacle). *Navigable* cells are those not within the
agent radius of an obstacle (:attr:`ObstacleMap.inflated` is its complement); unknown cells
are navigable too until something is seen there. Obstacles are sticky: a cell once hit
stays an obstacle (the embedded scenes are static), except under the agent itself, whose
body proves the space free.

Each :meth:`ObstacleMap.integrate` touches only the window the view can reach, grown by the
inflation radius; nothing scans the whole map per step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from sernav.geometry import GridSpec
from sernav.mapping.config import ObstacleConfig
from sernav.mapping.depth import DepthView
from sernav.mapping.window import Window

U8Grid = NDArray[np.uint8]
BoolGrid = NDArray[np.bool_]
FloatArray = NDArray[np.float64]

#: Fixed-point bits cv2 uses for sub-cell polygon vertices.
_SHIFT = 8


def disc_kernel(radius_cells: float) -> U8Grid:
    """Cells whose centre is strictly closer than ``radius_cells`` to the centre cell's."""
    # |offset| < radius_cells  <=>  |offset| <= ceil(radius_cells) - 1.
    r = max(math.ceil(radius_cells) - 1, 0)
    ii, jj = np.mgrid[-r : r + 1, -r : r + 1]
    return np.asarray(ii * ii + jj * jj < radius_cells * radius_cells, dtype=np.uint8)


def polygon_to_cv(polygon_xy: FloatArray, spec: GridSpec, window: Window) -> NDArray[np.int32]:
    """Metric polygon -> cv2 fixed-point vertices ``(x = col, y = row)`` inside ``window``."""
    rc = (polygon_xy - np.asarray(spec.origin)) / spec.resolution - 0.5
    rc = rc - np.array([window.r0, window.c0], dtype=np.float64)
    return np.asarray(np.round(rc[:, ::-1] * (1 << _SHIFT)), dtype=np.int32)


@dataclass(frozen=True)
class ViewFootprint:
    """Cells one view saw: ``visible`` covers ``window`` of the map."""

    window: Window
    visible: BoolGrid


class ObstacleMap:
    """Obstacle, explored and inflated layers of one episode (uint8 0/1 arrays)."""

    def __init__(self, spec: GridSpec, config: ObstacleConfig) -> None:
        self.spec = spec
        self.config = config
        self.obstacle: U8Grid = np.zeros(spec.shape, dtype=np.uint8)
        self.explored: U8Grid = np.zeros(spec.shape, dtype=np.uint8)
        self.inflated: U8Grid = np.zeros(spec.shape, dtype=np.uint8)
        #: Obstacle cells that only a collision mark put there (depth never saw them).
        self.marked: U8Grid = np.zeros(spec.shape, dtype=np.uint8)
        self._marks = Window(0, 0, 0, 0)
        #: Cells whose centre is closer than this to an obstacle cell centre are inflated.
        self.inflation_cells = config.agent_radius / spec.resolution + 0.5
        self._kernel = disc_kernel(self.inflation_cells)
        self._margin = self._kernel.shape[0] // 2
        #: Smallest window holding every explored or obstacle cell.
        self.known = Window(0, 0, 0, 0)

    # ----------------------------------------------------------------------- updates

    def integrate(self, view: DepthView) -> tuple[ViewFootprint, Window]:
        """Add one view; returns its footprint and the window of cells that may have changed
        (the footprint grown by the inflation radius)."""
        spec = self.spec
        obstacle_cells = spec.to_cell(view.obstacle_xy)
        poly_cells = spec.to_cell(view.polygon_xy)
        reach = Window.around_cells(np.vstack([poly_cells, obstacle_cells]), spec.shape)
        reach = reach.grow(1, spec.shape)
        if reach.empty:
            return ViewFootprint(reach, np.zeros((0, 0), dtype=bool)), reach
        visible = np.zeros(reach.shape, dtype=np.uint8)
        cv2.fillPoly(visible, [polygon_to_cv(view.polygon_xy, spec, reach)], 1, cv2.LINE_8, _SHIFT)
        self.explored[reach.slices] |= visible
        inside = spec.contains(obstacle_cells)
        hit = obstacle_cells[inside]
        self.obstacle[hit[:, 0], hit[:, 1]] = 1
        self.explored[hit[:, 0], hit[:, 1]] = 1
        self.marked[hit[:, 0], hit[:, 1]] = 0  # seen by depth: a real obstacle now
        self.known = self.known.union(reach)
        changed = self._clear_agent(view).union(reach)
        changed = self._refresh_inflation(changed)
        return ViewFootprint(reach, visible.astype(bool)), changed

    def _clear_agent(self, view: DepthView) -> Window:
        """Mark the agent's own disc explored and obstacle-free (its body stands there).

        The disc is one cell smaller than the agent radius, so a cell marked blocked just in
        front of the agent after a collision is never cleared by it.
        """
        radius = max(self.config.agent_radius - self.spec.resolution, 0.0)
        return self._paint_disc(np.array([view.pose.x, view.pose.y]), radius, obstacle=False)

    def mark_obstacle_disc(self, center_xy: FloatArray, radius_m: float) -> Window:
        """Mark an obstacle disc (e.g. after a collision with something the camera missed)."""
        window = self._paint_disc(
            np.asarray(center_xy, dtype=np.float64), radius_m, True, record_mark=True
        )
        self._marks = self._marks.union(window)
        return self._refresh_inflation(window)

    def clear_marks(self) -> Window:
        """Remove every collision mark that depth has not confirmed (a last resort when the
        marks have closed every way out); returns the window that may have changed."""
        window = self._marks
        if window.empty:
            return window
        sub = self.marked[window.slices] > 0
        self.obstacle[window.slices][sub] = 0
        self.marked[window.slices] = 0
        self._marks = Window(0, 0, 0, 0)
        return self._refresh_inflation(window)

    @property
    def has_marks(self) -> bool:
        return not self._marks.empty and bool(self.marked[self._marks.slices].any())

    def _paint_disc(
        self, center_xy: FloatArray, radius_m: float, obstacle: bool, record_mark: bool = False
    ) -> Window:
        spec = self.spec
        r_cells = radius_m / spec.resolution
        centre = spec.to_cell(center_xy.reshape(1, 2))[0]
        span = math.ceil(r_cells) + 1
        win = Window(
            int(centre[0]) - span, int(centre[0]) + span + 1,
            int(centre[1]) - span, int(centre[1]) + span + 1,
        ).clip(spec.shape)  # fmt: skip
        if win.empty:
            return win
        rows = np.arange(win.r0, win.r1)[:, None]
        cols = np.arange(win.c0, win.c1)[None, :]
        pts_r = spec.origin[0] + (rows + 0.5) * spec.resolution - center_xy[0]
        pts_c = spec.origin[1] + (cols + 0.5) * spec.resolution - center_xy[1]
        disc = pts_r**2 + pts_c**2 <= radius_m**2
        if not bool(disc.any()):
            # Smaller than a cell: still mark the cell holding the centre.
            disc = np.zeros(win.shape, dtype=bool)
            disc[int(centre[0]) - win.r0, int(centre[1]) - win.c0] = True
        self.explored[win.slices][disc] = 1
        if record_mark:
            self.marked[win.slices][disc & (self.obstacle[win.slices] == 0)] = 1
        elif not obstacle:
            self.marked[win.slices][disc] = 0
        self.obstacle[win.slices][disc] = 1 if obstacle else 0
        self.known = self.known.union(win)
        return win

    def _refresh_inflation(self, window: Window) -> Window:
        """Recompute inflation where obstacles in ``window`` reach; returns that window."""
        if window.empty:
            return window
        changed = window.grow(self._margin, self.spec.shape)
        source = changed.grow(self._margin, self.spec.shape)
        dilated = cv2.dilate(self.obstacle[source.slices], self._kernel)
        self.inflated[changed.slices] = dilated[changed.inner(source)]
        return changed

    # ----------------------------------------------------------------------- queries

    def free(self, window: Window | None = None) -> BoolGrid:
        """Explored cells without obstacles."""
        w = window.slices if window is not None else (slice(None), slice(None))
        return np.asarray((self.explored[w] > 0) & (self.obstacle[w] == 0))

    def navigable(self, window: Window | None = None) -> BoolGrid:
        """Cells not within the agent radius of an obstacle (unknown cells included)."""
        w = window.slices if window is not None else (slice(None), slice(None))
        return np.asarray(self.inflated[w] == 0)

    def is_navigable(self, xy: FloatArray) -> bool:
        cell = self.spec.to_cell(np.asarray(xy, dtype=np.float64).reshape(1, 2))
        if not bool(self.spec.contains(cell)[0]):
            return False
        return bool(self.inflated[int(cell[0, 0]), int(cell[0, 1])] == 0)

    def explored_area_m2(self) -> float:
        return float(np.count_nonzero(self.explored[self.known.slices])) * self.spec.resolution**2
