"""Geometry of one room for furnishing: free floor, wall edges, corners, doors, and the
reachability raster that keeps furniture from cutting the room's doors apart.

All footprints here are axis-aligned plan rectangles ``(x0, z0, x1, z1)``: the generator only
turns objects by quarter turns, so footprints stay axis-aligned and overlap tests are exact.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage
from shapely.geometry import Polygon
from shapely.geometry.polygon import orient

from sernav.sim.house import Door, rectangles_of

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]
_EPS = 1e-6

#: Plan front direction of an object turned by ``k`` quarter turns (yaw = k * pi / 2); the
#: same as :func:`sernav.geometry.yaw_forward_plan` at those yaws.
FRONT: tuple[tuple[int, int], ...] = ((0, -1), (-1, 0), (0, 1), (1, 0))
#: Plan direction of the object's local +x (its right-hand side seen from behind).
RIGHT: tuple[tuple[int, int], ...] = ((1, 0), (0, -1), (-1, 0), (0, 1))


def facing_index(normal: tuple[int, int]) -> int:
    """Quarter turns ``k`` whose front faces ``normal``."""
    return FRONT.index(normal)


def footprint(
    cx: float, cz: float, width: float, depth: float, k: int
) -> tuple[float, float, float, float]:
    ex, ez = (width, depth) if k % 2 == 0 else (depth, width)
    return (cx - ex / 2.0, cz - ez / 2.0, cx + ex / 2.0, cz + ez / 2.0)


def footprints(
    cx: FloatArray, cz: FloatArray, width: float, depth: float, k: NDArray[np.int64]
) -> FloatArray:
    """Vectorised :func:`footprint`: ``(N, 4)``."""
    odd = (k % 2).astype(bool)
    ex = np.where(odd, depth, width)
    ez = np.where(odd, width, depth)
    return np.stack([cx - ex / 2.0, cz - ez / 2.0, cx + ex / 2.0, cz + ez / 2.0], axis=1)


def overlaps(a: FloatArray, b: FloatArray) -> BoolArray:
    """``(N, M)`` whether rectangles ``a[i]`` and ``b[j]`` share interior area."""
    a = np.asarray(a, dtype=np.float64).reshape(-1, 4)
    b = np.asarray(b, dtype=np.float64).reshape(-1, 4)
    ox = np.minimum(a[:, None, 2], b[None, :, 2]) - np.maximum(a[:, None, 0], b[None, :, 0])
    oz = np.minimum(a[:, None, 3], b[None, :, 3]) - np.maximum(a[:, None, 1], b[None, :, 1])
    return np.asarray((ox > _EPS) & (oz > _EPS))


def any_overlap(a: FloatArray, b: FloatArray) -> BoolArray:
    """``(N,)`` whether ``a[i]`` overlaps any of ``b``."""
    if len(b) == 0:
        return np.zeros(len(a), dtype=bool)
    return np.asarray(overlaps(a, b).any(axis=1))


@dataclass(frozen=True)
class WallEdge:
    """A straight edge of the room's free floor (the wall face), with its inward normal.

    ``axis`` 0: the edge runs along x at ``z = coord``; 1: along z at ``x = coord``.
    ``exterior`` marks, at ``samples`` positions along the edge, the wall to the outside.
    """

    axis: int
    coord: float
    lo: float
    hi: float
    normal: tuple[int, int]
    samples: FloatArray
    exterior: BoolArray

    @property
    def length(self) -> float:
        return self.hi - self.lo

    def point(self, along: float) -> tuple[float, float]:
        return (along, self.coord) if self.axis == 0 else (self.coord, along)

    def points(self, along: FloatArray) -> tuple[FloatArray, FloatArray]:
        c = np.full_like(along, self.coord)
        return (along, c) if self.axis == 0 else (c, along)

    def is_exterior(self, lo: float, hi: float) -> bool:
        sel = (self.samples >= lo - _EPS) & (self.samples <= hi + _EPS)
        return bool(sel.any() and self.exterior[sel].all())


@dataclass(frozen=True)
class Corner:
    """A convex corner of the free floor between two edges (indices into ``edges``)."""

    point: tuple[float, float]
    edges: tuple[int, int]


@dataclass(frozen=True)
class DoorSide:
    """A door seen from this room: its wall edge, opening interval along the edge, the
    keep-out zone in front of it and the probe zone that must stay reachable."""

    door: Door
    edge: int
    along: float
    keepout: tuple[float, float, float, float]
    probe: tuple[float, float, float, float]

    @property
    def opening(self) -> tuple[float, float]:
        return (self.along - self.door.width / 2.0, self.along + self.door.width / 2.0)


class RoomGeometry:
    """Free floor of a room (its polygon shrunk by half a wall), edges, corners, doors."""

    def __init__(
        self,
        room_id: int,
        room_type: str,
        polygon: tuple[tuple[float, float], ...],
        doors: tuple[Door, ...],
        wall_thickness: float,
        is_outside: Callable[[FloatArray], BoolArray],
        door_clearance_depth: float,
        door_clearance_side: float,
        probe_depth: tuple[float, float],
    ) -> None:
        self.room_id = room_id
        self.room_type = room_type
        self.polygon = Polygon(polygon)
        half = wall_thickness / 2.0
        free = self.polygon.buffer(-half, join_style="mitre")
        if not isinstance(free, Polygon) or free.is_empty:
            raise ValueError(f"room {room_id} is too thin for its walls")
        self.free = orient(free, sign=1.0)
        self.rects = np.asarray(rectangles_of(self.free), dtype=np.float64).reshape(-1, 4)
        self.area = float(self.free.area)
        self.bounds = tuple(float(v) for v in self.free.bounds)
        self.edges = _edges(self.free, half, is_outside)
        self.corners = _corners(self.free, self.edges)
        self.doors = tuple(
            _door_side(d, self.edges, half, door_clearance_depth, door_clearance_side, probe_depth)
            for d in doors
            if room_id in d.rooms
        )

    def contains(self, rects: FloatArray) -> BoolArray:
        """``(N,)`` whether each rectangle lies inside the free floor."""
        r = np.asarray(rects, dtype=np.float64).reshape(-1, 4)
        f = self.rects
        ox = np.clip(
            np.minimum(r[:, None, 2], f[None, :, 2]) - np.maximum(r[:, None, 0], f[None, :, 0]),
            0,
            None,
        )
        oz = np.clip(
            np.minimum(r[:, None, 3], f[None, :, 3]) - np.maximum(r[:, None, 1], f[None, :, 1]),
            0,
            None,
        )
        inside = (ox * oz).sum(axis=1)
        area = (r[:, 2] - r[:, 0]) * (r[:, 3] - r[:, 1])
        return np.asarray(inside >= area - 1e-7)

    def door_intervals(self, edge: int, margin: float) -> list[tuple[float, float]]:
        return [
            (ds.opening[0] - margin, ds.opening[1] + margin) for ds in self.doors if ds.edge == edge
        ]


def _edges(
    free: Polygon, half: float, is_outside: Callable[[FloatArray], BoolArray]
) -> list[WallEdge]:
    pts = list(free.exterior.coords)[:-1]
    out: list[WallEdge] = []
    for (xa, za), (xb, zb) in zip(pts, pts[1:] + pts[:1], strict=True):
        dx, dz = xb - xa, zb - za
        if abs(dz) < _EPS:
            axis, coord, lo, hi = 0, za, min(xa, xb), max(xa, xb)
        elif abs(dx) < _EPS:
            axis, coord, lo, hi = 1, xa, min(za, zb), max(za, zb)
        else:
            raise ValueError("room polygons must be axis-aligned")
        length = math.hypot(dx, dz)
        normal = (round(-dz / length), round(dx / length))
        samples = np.arange(lo + 0.025, hi, 0.05)
        sx, sz = (
            (samples, np.full_like(samples, coord))
            if axis == 0
            else (np.full_like(samples, coord), samples)
        )
        probe = np.stack([sx - normal[0] * (half + 0.05), sz - normal[1] * (half + 0.05)], axis=1)
        out.append(WallEdge(axis, coord, lo, hi, normal, samples, is_outside(probe)))
    return out


def _corners(free: Polygon, edges: list[WallEdge]) -> list[Corner]:
    pts = list(free.exterior.coords)[:-1]
    n = len(pts)
    out: list[Corner] = []
    for k in range(n):
        a, b, c = pts[k - 1], pts[k], pts[(k + 1) % n]
        cross = (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0])
        if cross > _EPS:  # left turn on a counter-clockwise outline: convex
            out.append(Corner(point=(b[0], b[1]), edges=((k - 1) % n, k)))
    return out


def _door_side(
    door: Door,
    edges: list[WallEdge],
    half: float,
    depth: float,
    side: float,
    probe_depth: tuple[float, float],
) -> DoorSide:
    for i, e in enumerate(edges):
        line_coord = door.center[1] if e.axis == 0 else door.center[0]
        along = door.center[0] if e.axis == 0 else door.center[1]
        n_across = e.normal[1] if e.axis == 0 else e.normal[0]
        if (
            abs(line_coord + n_across * half - e.coord) < 1e-4
            and e.lo - _EPS <= along <= e.hi + _EPS
        ):
            a0, a1 = along - door.width / 2.0 - side, along + door.width / 2.0 + side
            keepout = strip(e, a0, a1, 0.0, depth)
            probe = strip(e, along - 0.2, along + 0.2, probe_depth[0], probe_depth[1])
            return DoorSide(door=door, edge=i, along=along, keepout=keepout, probe=probe)
    raise ValueError(f"door {door.id} does not lie on a wall of its room")


def strip(
    e: WallEdge, a0: float, a1: float, d0: float, d1: float
) -> tuple[float, float, float, float]:
    """Rectangle spanning ``[a0, a1]`` along an edge and ``[d0, d1]`` into the room."""
    n = e.normal[1] if e.axis == 0 else e.normal[0]
    c0, c1 = e.coord + n * d0, e.coord + n * d1
    lo, hi = min(c0, c1), max(c0, c1)
    return (a0, lo, a1, hi) if e.axis == 0 else (lo, a0, hi, a1)


# ------------------------------------------------------------------ reachability raster


class ReachRaster:
    """A fine raster of the room's free floor that answers: with these obstacles, do the
    room's doors stay connected for the agent, and how far is each object from where the
    agent can stand?"""

    def __init__(
        self, geom: RoomGeometry, resolution: float, clearance: float, max_pocket_m2: float
    ) -> None:
        self.res = resolution
        x0, z0, x1, z1 = geom.bounds
        self.origin = (x0 - resolution, z0 - resolution)
        self.shape = (
            math.ceil((x1 - x0) / resolution) + 2,
            math.ceil((z1 - z0) / resolution) + 2,
        )
        # The room's edge is painted as conservatively as obstacles: cells whose centres lie
        # within half a cell of a wall face count as outside (the house navmesh rasterises
        # walls inclusively), so a gap the raster accepts is never narrower on the navmesh.
        self.inside = np.zeros(self.shape, dtype=bool)
        inner = geom.free.buffer(-0.5 * resolution, join_style="mitre")
        if isinstance(inner, Polygon) and not inner.is_empty:
            for r in rectangles_of(inner):
                si, sj = self._cells(r)
                self.inside[si, sj] = True
        # A free cell is navigable when its centre is farther than this (in cells) from any
        # blocked cell centre; the half cell covers where in the cell the obstacle edge is.
        self._radius_cells = (clearance + 0.5 * resolution) / resolution
        self._max_pocket_cells = max_pocket_m2 / (resolution * resolution)
        self._probes = [self._cells(ds.probe) for ds in geom.doors]
        base = self._analyse(np.zeros(0))
        self._base_pocket = base[1] if base is not None else 0

    def _cells(self, rect: tuple[float, float, float, float] | FloatArray) -> tuple[slice, slice]:
        """Cells whose centres lie inside ``rect``."""
        i0 = math.ceil((rect[0] - self.origin[0]) / self.res - 0.5)
        i1 = math.floor((rect[2] - self.origin[0]) / self.res - 0.5) + 1
        j0 = math.ceil((rect[1] - self.origin[1]) / self.res - 0.5)
        j1 = math.floor((rect[3] - self.origin[1]) / self.res - 0.5) + 1
        return slice(max(i0, 0), max(min(i1, self.shape[0]), 0)), slice(
            max(j0, 0), max(min(j1, self.shape[1]), 0)
        )

    def _touched(self, rect: FloatArray) -> tuple[slice, slice]:
        """Cells a rectangle touches at all (obstacles are painted conservatively)."""
        h = 0.5 * self.res
        return self._cells((rect[0] - h, rect[1] - h, rect[2] + h, rect[3] + h))

    def navigable(self, obstacles: FloatArray) -> BoolArray:
        free = self.inside.copy()
        for r in np.asarray(obstacles, dtype=np.float64).reshape(-1, 4):
            si, sj = self._touched(r)
            free[si, sj] = False
        dist = ndimage.distance_transform_edt(free)
        return np.asarray(dist > self._radius_cells)

    def _analyse(self, obstacles: FloatArray) -> tuple[BoolArray, int] | None:
        """Main navigable component and the pocket cell count, or ``None`` if the doors are
        not all in one component."""
        nav = self.navigable(obstacles)
        labels, n = ndimage.label(nav)
        if n == 0:
            return None
        sizes = np.bincount(labels.ravel(), minlength=n + 1)
        sizes[0] = 0
        common: set[int] | None = None
        for si, sj in self._probes:
            present = set(np.unique(labels[si, sj]).tolist()) - {0}
            common = present if common is None else common & present
        if common is not None and not common:
            return None
        candidates = sorted(common) if common is not None else list(range(1, n + 1))
        main = max(candidates, key=lambda c: sizes[c])
        pocket = int(sizes.sum() - sizes[main])
        return np.asarray(labels == main), pocket

    def acceptable(self, obstacles: FloatArray) -> bool:
        result = self._analyse(obstacles)
        return result is not None and result[1] <= self._base_pocket + self._max_pocket_cells

    def distances(self, obstacles: FloatArray, rects: FloatArray) -> FloatArray:
        """Distance (m) from each rectangle to the main navigable component (inf if none)."""
        result = self._analyse(obstacles)
        rects = np.asarray(rects, dtype=np.float64).reshape(-1, 4)
        if result is None or not result[0].any():
            return np.full(len(rects), np.inf)
        to_main = ndimage.distance_transform_edt(~result[0]) * self.res
        out = np.empty(len(rects))
        for k, r in enumerate(rects):
            si, sj = self._touched(r)
            block = to_main[si, sj]
            out[k] = float(block.min()) if block.size else np.inf
        return out
