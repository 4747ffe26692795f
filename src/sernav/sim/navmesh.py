"""Navigable grid and geodesic distances (the embedded simulator's navmesh).

The floor is rasterised at ``resolution`` (default 0.05 m) in plan coordinates ``(x, z)``
(``GridSpec`` rows follow ``x``, columns follow ``z``). A cell is *free* when it lies inside a
room and no wall or blocking object covers it; it is *navigable* when every point within the
agent radius of its centre is free (the agent is a cylinder). Geodesic distance fields are
computed with the fast-marching method (``scikit-fmm``), which is accurate to about 1% of
Euclidean distance in open space, unlike 8-connected Dijkstra (up to 8%).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np
import skfmm
from numpy.typing import NDArray
from scipy import ndimage

from sernav.geometry import GridSpec
from sernav.sim.house import SceneObject
from sernav.sim.scene import Scene

#: Objects whose top is at most this high can be stepped over (habitat's max_climb 0.2 m).
MAX_CLIMB = 0.2

BoolGrid = NDArray[np.bool_]
FloatGrid = NDArray[np.float64]


def blocks_agent(obj: SceneObject, agent_height: float) -> bool:
    """Whether an object blocks an agent of ``agent_height`` walking on the floor."""
    return obj.box.top > MAX_CLIMB and obj.box.bottom < agent_height


@dataclass(frozen=True)
class NavGrid:
    """Free / navigable cells of one scene and the tools to measure paths on them."""

    spec: GridSpec
    free: BoolGrid
    navigable: BoolGrid
    walls: BoolGrid
    agent_radius: float

    @staticmethod
    def from_scene(
        scene: Scene,
        agent_radius: float = 0.18,
        agent_height: float = 0.88,
        resolution: float = 0.05,
        margin: float = 0.5,
    ) -> NavGrid:
        x0, z0, x1, z1 = scene.house.bounds()
        origin = (x0 - margin, z0 - margin)
        shape = (
            math.ceil((x1 - x0 + 2 * margin) / resolution),
            math.ceil((z1 - z0 + 2 * margin) / resolution),
        )
        spec = GridSpec(origin=origin, resolution=resolution, shape=shape)
        inside = np.zeros(shape, dtype=np.uint8)
        for room in scene.house.rooms:
            fill_polygon(inside, spec, np.asarray(room.polygon, dtype=np.float64))
        walls = np.zeros(shape, dtype=np.uint8)
        blocked = np.zeros(shape, dtype=np.uint8)
        for obj in scene.objects:
            if obj.category == "wall":
                if obj.box.bottom < agent_height:
                    fill_polygon(walls, spec, obj.box.footprint())
            elif obj.category in ("floor", "ceiling"):
                continue
            elif blocks_agent(obj, agent_height):
                fill_polygon(blocked, spec, obj.box.footprint())
        free = (inside > 0) & (walls == 0) & (blocked == 0)
        # Distance (m) from each free cell centre to the nearest non-free cell centre; the
        # non-free cell's edge may be half a cell closer, hence the + resolution / 2.
        clearance = ndimage.distance_transform_edt(free) * resolution
        navigable = clearance >= agent_radius + 0.5 * resolution
        return NavGrid(
            spec=spec, free=free, navigable=navigable, walls=walls > 0, agent_radius=agent_radius
        )

    # ------------------------------------------------------------------ point queries

    def cell_of(self, x: float, z: float) -> tuple[int, int]:
        r, c = self.spec.to_cell(np.array([[x, z]]))[0]
        return int(r), int(c)

    def is_navigable(self, x: float, z: float) -> bool:
        r, c = self.cell_of(x, z)
        if not (0 <= r < self.spec.shape[0] and 0 <= c < self.spec.shape[1]):
            return False
        return bool(self.navigable[r, c])

    def segment_navigable(self, a: tuple[float, float], b: tuple[float, float]) -> bool:
        """Whether every point of the straight plan segment ``a``-``b`` is navigable."""
        length = math.hypot(b[0] - a[0], b[1] - a[1])
        n = max(2, math.ceil(length / (0.25 * self.spec.resolution)) + 1)
        t = np.linspace(0.0, 1.0, n)
        pts = np.stack([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])], axis=1)
        cells = self.spec.to_cell(pts)
        if not bool(self.spec.contains(cells).all()):
            return False
        return bool(self.navigable[cells[:, 0], cells[:, 1]].all())

    def components(self) -> tuple[NDArray[np.int32], int]:
        """8-connected components of navigable cells: ``(labels, count)``; 0 = not navigable."""
        labels, count = ndimage.label(self.navigable, structure=np.ones((3, 3), dtype=bool))
        return labels.astype(np.int32), int(count)

    def largest_component(self) -> BoolGrid:
        labels, count = self.components()
        if count == 0:
            return np.zeros_like(self.navigable)
        sizes = np.bincount(labels.ravel())
        sizes[0] = 0
        return np.asarray(labels == int(np.argmax(sizes)))

    def polygon_mask(self, polygon_xz: NDArray[np.floating]) -> BoolGrid:
        """Cells whose centres lie inside a plan polygon ``(N, 2)`` (a room, a footprint)."""
        out = np.zeros(self.spec.shape, dtype=np.uint8)
        fill_polygon(out, self.spec, np.asarray(polygon_xz, dtype=np.float64))
        return out > 0

    def navigable_points(self, mask: BoolGrid | None = None) -> NDArray[np.float64]:
        """Plan centres ``(N, 2)`` of navigable cells (optionally within ``mask``)."""
        m = self.navigable if mask is None else (self.navigable & mask)
        return self.spec.to_point(np.argwhere(m))

    # ------------------------------------------------------------------- geodesics

    def geodesic_field(self, sources: NDArray[np.floating]) -> GeodesicField:
        """Geodesic distance from every navigable cell to the nearest of ``sources``.

        ``sources`` are plan points ``(N, 2)`` on navigable cells. Unreachable cells are inf.
        """
        src = np.asarray(sources, dtype=np.float64).reshape(-1, 2)
        if src.shape[0] == 0:
            raise ValueError("geodesic_field needs at least one source point")
        res = self.spec.resolution
        # Exact Euclidean distance to the sources near them; the fast-marching front starts
        # from a small circle of radius r0 around each source, and r0 is added back.
        r0 = res
        band = 3
        phi = np.ones(self.spec.shape, dtype=np.float64)
        src_cells = self.spec.to_cell(src)
        offsets = np.stack(
            np.meshgrid(np.arange(-band, band + 1), np.arange(-band, band + 1), indexing="ij"),
            axis=-1,
        ).reshape(-1, 2)
        near = (src_cells[:, None, :] + offsets[None, :, :]).reshape(-1, 2)
        owner = np.repeat(np.arange(src.shape[0]), offsets.shape[0])
        ok = self.spec.contains(near)
        near, owner = near[ok], owner[ok]
        centres = self.spec.to_point(near)
        d = np.linalg.norm(centres - src[owner], axis=1) - r0
        flat = np.ravel_multi_index((near[:, 0], near[:, 1]), self.spec.shape)
        best = np.full(phi.size, np.inf)
        np.minimum.at(best, flat, d)
        touched = np.isfinite(best)
        phi.ravel()[touched] = best[touched]
        mask = ~self.navigable
        phi_m = np.ma.MaskedArray(phi, mask=mask)
        if not bool(((phi_m < 0) & ~mask).any()):
            raise ValueError("geodesic_field: no source lies on a navigable cell")
        dist = skfmm.distance(phi_m, dx=res, order=2)
        field = np.where(np.ma.getmaskarray(dist), np.inf, np.ma.getdata(dist) + r0)
        # The fast-marching solution is signed: inside the r0 circles it is negative.
        field = np.where(phi < 0, np.maximum(phi + r0, 0.0), field)
        field[mask] = np.inf
        return GeodesicField(grid=self, sources=src, distance=field)


@dataclass(frozen=True)
class GeodesicField:
    """Distances (m) from the cells of a :class:`NavGrid` to a set of source points."""

    grid: NavGrid
    sources: NDArray[np.float64]
    distance: FloatGrid

    def at(self, x: float, z: float) -> float:
        """Geodesic distance from plan point ``(x, z)`` to the nearest source.

        Near a source with a free straight line it is the Euclidean distance (exact, like a
        navmesh path); elsewhere the smallest ``field(cell) + |p - cell|`` over the 3x3
        cells around ``p``.
        """
        p = np.array([x, z], dtype=np.float64)
        euclid = np.linalg.norm(self.sources - p, axis=1)
        k = int(np.argmin(euclid))
        best = math.inf
        if euclid[k] <= 1.0 and self.grid.segment_navigable((x, z), tuple(self.sources[k])):
            best = float(euclid[k])
        r, c = self.grid.cell_of(x, z)
        h, w = self.grid.spec.shape
        r0, r1, c0, c1 = max(r - 1, 0), min(r + 2, h), max(c - 1, 0), min(c + 2, w)
        if r0 < r1 and c0 < c1:
            cells = np.argwhere(np.ones((r1 - r0, c1 - c0), dtype=bool)) + np.array([r0, c0])
            vals = self.distance[cells[:, 0], cells[:, 1]]
            if np.isfinite(vals).any():
                centres = self.grid.spec.to_point(cells)
                cand = vals + np.linalg.norm(centres - p, axis=1)
                best = min(best, float(np.min(cand)))
        # A path is never shorter than the straight line (fast marching can undershoot a bit).
        return max(best, float(euclid[k]))


def fill_polygon(target: NDArray[np.uint8], spec: GridSpec, poly_xz: NDArray[np.float64]) -> None:
    """Set cells whose centres lie inside a plan polygon (cv2, 8 bits of sub-cell precision)."""
    shift = 8
    rc = (poly_xz - np.asarray(spec.origin)) / spec.resolution - 0.5
    # cv2 points are (x = column, y = row).
    pts = np.round(rc[:, ::-1] * (1 << shift)).astype(np.int32)
    cv2.fillPoly(target, [pts], 1, lineType=cv2.LINE_8, shift=shift)
