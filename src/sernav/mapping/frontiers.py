"""Frontiers: navigable explored cells next to unknown cells, clustered into targets.

A frontier cell is explored, free, not inflated (so the agent can stand there) and has an
unknown 4-neighbour. The frontier layer is kept incrementally: an update recomputes it only
in the window the update changed (grown by one cell). Clustering runs on the known part of
the map only: 8-connected components (cv2), clusters under ``min_cells`` dropped, clusters
reaching farther than ``split_radius_m`` from their centroid split along their principal
axis. Each cluster's waypoint is its cell nearest its centroid (navigable by construction).

The clusters are kept until the frontier cells change: most updates (turning on the spot,
walking through seen rooms) leave them as they were, and then no clustering runs. cv2
numbers components in the order of the 2x2 blocks it scans, so the clusters' order also
depends on the parity of the known window's corner; the clusters are recomputed when that
changes too (see :meth:`FrontierMap.frontiers`).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from sernav.geometry import GridSpec
from sernav.mapping.config import FrontierConfig
from sernav.mapping.obstacle_map import ObstacleMap
from sernav.mapping.window import Window

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

_CROSS = np.array([[0, 1, 0], [1, 1, 1], [0, 1, 0]], dtype=np.uint8)


@dataclass(frozen=True)
class Frontier:
    """One frontier cluster. ``points`` ``(N, 2)`` cell centres (m, episode frame);
    ``waypoint`` ``(2,)`` the navigable cell centre nearest the centroid; ``size`` = N cells."""

    points: FloatArray
    waypoint: FloatArray
    size: int

    @property
    def centroid(self) -> FloatArray:
        return np.asarray(self.points.mean(axis=0))


class FrontierMap:
    """The frontier layer of an :class:`ObstacleMap` and its clusters."""

    def __init__(self, obstacles: ObstacleMap, config: FrontierConfig) -> None:
        self.obstacles = obstacles
        self.config = config
        self.cells = np.zeros(obstacles.spec.shape, dtype=np.uint8)
        self._cache: list[Frontier] | None = None
        #: Parity of the known window's corner the cached clusters were made with.
        self._cache_parity = (0, 0)

    def refresh(self, window: Window) -> None:
        """Recompute frontier cells in ``window`` (the cells an update may have changed)."""
        if window.empty:
            return
        shape = self.obstacles.spec.shape
        target = window.grow(1, shape)
        source = target.grow(1, shape)
        om = self.obstacles
        unknown = (om.explored[source.slices] == 0).astype(np.uint8)
        near_unknown = cv2.dilate(unknown, _CROSS)[target.inner(source)]
        free = (om.explored[target.slices] > 0) & (om.obstacle[target.slices] == 0)
        navigable = om.inflated[target.slices] == 0
        fresh = (free & navigable & (near_unknown > 0)).astype(np.uint8)
        if self._cache is not None and np.array_equal(fresh, self.cells[target.slices]):
            return  # the same frontier cells: the clusters stay valid
        self.cells[target.slices] = fresh
        self._cache = None

    def frontiers(self) -> list[Frontier]:
        """Current frontier clusters, in a deterministic order (the order in which cv2
        numbers the components, then the split parts in raster order)."""
        known = self.obstacles.known
        parity = (known.r0 % 2, known.c0 % 2)
        if self._cache is None or parity != self._cache_parity:
            # Frontier cells are explored, so they all lie in the known window: growing it
            # pads the crop with empty cells, which changes cv2's numbering only when the
            # corner moves by an odd number of cells.
            self._cache = self._cluster()
            self._cache_parity = parity
        return list(self._cache)

    def _cluster(self) -> list[Frontier]:
        known = self.obstacles.known
        if known.empty:
            return []
        crop = self.cells[known.slices]
        # Frontier cells are a thin fraction of the crop: read the labels at those cells
        # only (raster order, as np.nonzero gives them) rather than mapping every cell.
        count, labels = cv2.connectedComponents(crop, connectivity=8)
        rows, cols = np.nonzero(crop)
        lab = np.asarray(labels[rows, cols], dtype=np.intp)
        area = np.bincount(lab, minlength=count)
        keep = np.nonzero(area[1:] >= self.config.min_cells)[0] + 1
        if keep.size == 0:
            return []
        kept = np.zeros(count, dtype=bool)
        kept[keep] = True
        inside = kept[lab]
        rows, cols, lab = rows[inside], cols[inside], lab[inside]
        order = np.argsort(lab, kind="stable")
        cells = np.stack([rows[order] + known.r0, cols[order] + known.c0], axis=1)
        bounds = np.cumsum(area[keep])
        spec = self.obstacles.spec
        result: list[Frontier] = []
        for group in np.split(cells, bounds[:-1]):
            for part in split_cluster(group, spec, self.config.split_radius_m):
                if part.shape[0] >= self.config.min_cells:
                    result.append(make_frontier(part, spec))
        return result


def make_frontier(cells: IntArray, spec: GridSpec) -> Frontier:
    """Frontier of a cell cluster: its waypoint is the cell nearest the centroid."""
    points = spec.to_point(cells)
    centroid = points.mean(axis=0)
    nearest = int(np.argmin(((points - centroid) ** 2).sum(axis=1)))
    return Frontier(points=points, waypoint=points[nearest].copy(), size=int(cells.shape[0]))


def split_cluster(cells: IntArray, spec: GridSpec, split_radius_m: float | None) -> list[IntArray]:
    """Split a cluster along its principal axis until every part lies within
    ``split_radius_m`` of its own centroid."""
    if split_radius_m is None:
        return [cells]
    pending = [cells]
    done: list[IntArray] = []
    limit_cells2 = (split_radius_m / spec.resolution) ** 2
    while pending:
        part = pending.pop()
        if part.shape[0] == 0:
            continue
        pts = part.astype(np.float64)
        centred = pts - pts.mean(axis=0)
        if part.shape[0] < 2 or float((centred**2).sum(axis=1).max()) <= limit_cells2:
            done.append(part)
            continue
        # Principal axis of the cells; the sign of its projection halves the cluster.
        _, vecs = np.linalg.eigh(centred.T @ centred)
        side = centred @ vecs[:, -1] > 0.0
        if bool(side.all()) or not bool(side.any()):
            done.append(part)
            continue
        pending.extend([part[~side], part[side]])
    # Deterministic order: by each part's first cell in raster order.
    done.sort(key=lambda p: int((p[:, 0] * (1 << 32) + p[:, 1]).min()))
    return done
