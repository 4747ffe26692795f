"""Floorplans on a square grid: an outline with cut corners, rooms by constrained growth.

The method follows Lopes et al. (2010) as used by ProcTHOR: room seeds are dropped in the
outline (public rooms towards one end, private rooms towards the other, the hallway in the
middle), grow as rectangles while they can, then grow in L-shapes until the outline is full.
Several layouts are grown and the best by area fit, shape and door rules is kept. Rooms are
unions of grid cells, so they are rectilinear and neighbours share wall lines exactly.

Grid convention: ``labels[i, j]`` is the cell ``[i, i+1] x [j, j+1]`` (times ``cell``) in plan
coordinates ``(x, z)``; the value is the room index, or ``-1`` outside the house.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

from sernav.errors import SernavError
from sernav.sim.generator.config import FloorplanConfig
from sernav.sim.generator.program import RoomProgram

OUTSIDE = -1
_FREE = -2
IntGrid = NDArray[np.int64]
BoolGrid = NDArray[np.bool_]

#: Growth directions: (axis, step) -- axis 0 is x (i), axis 1 is z (j).
_DIRECTIONS = ((0, -1), (0, 1), (1, -1), (1, 1))


class GenerationError(SernavError):
    """The generator could not build a valid house from this config and seed."""


@dataclass(frozen=True)
class SharedWall:
    """A maximal straight wall run between two rooms.

    ``axis`` follows :mod:`sernav.sim.house`: ``"x"`` runs along x at ``z = coord``, ``"z"``
    runs along z at ``x = coord``; ``lo``/``hi`` bound it along its own direction (metres).
    """

    rooms: tuple[int, int]
    axis: str
    coord: float
    lo: float
    hi: float

    @property
    def length(self) -> float:
        return self.hi - self.lo


@dataclass(frozen=True)
class FloorPlan:
    labels: IntGrid
    cell: float
    room_types: tuple[str, ...]
    zones: tuple[str, ...]

    @property
    def n_rooms(self) -> int:
        return len(self.room_types)

    def room_mask(self, room: int) -> BoolGrid:
        return np.asarray(self.labels == room)

    def area(self, room: int) -> float:
        return float(np.count_nonzero(self.labels == room)) * self.cell * self.cell

    def coord(self, k: int) -> float:
        """Plan coordinate of grid line ``k`` (identical for every room that uses it)."""
        return round(k * self.cell, 6)

    def polygon(self, room: int) -> tuple[tuple[float, float], ...]:
        """The room outline, counter-clockwise, without collinear vertices."""
        return tuple((self.coord(i), self.coord(j)) for i, j in grid_polygon(self.room_mask(room)))

    def shared_walls(self) -> list[SharedWall]:
        return [
            SharedWall(rooms=r, axis=a, coord=self.coord(c), lo=self.coord(lo), hi=self.coord(hi))
            for r, a, c, lo, hi in grid_shared_runs(self.labels)
        ]

    def is_outside(self, points: NDArray[np.floating]) -> BoolGrid:
        """Whether plan points ``(N, 2)`` lie outside every room."""
        p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        idx = np.floor(p / self.cell).astype(np.int64)
        nx, nz = self.labels.shape
        inside = (idx[:, 0] >= 0) & (idx[:, 0] < nx) & (idx[:, 1] >= 0) & (idx[:, 1] < nz)
        out = np.ones(len(p), dtype=bool)
        out[inside] = self.labels[idx[inside, 0], idx[inside, 1]] == OUTSIDE
        return out


DoorCost = Callable[[FloorPlan], "float | None"]


def generate_floorplan(
    program: RoomProgram, config: FloorplanConfig, rng: np.random.Generator, door_cost: DoorCost
) -> FloorPlan:
    """Best of ``config.attempts`` grown layouts (over up to ``outline_attempts`` outlines).

    ``door_cost`` returns the door-rule cost of a layout, or ``None`` when its rooms cannot
    all be connected by doors (the layout is then rejected).
    """
    types = tuple(r.room_type for r in program.rooms)
    zones = tuple(r.zone for r in program.rooms)
    for _ in range(config.outline_attempts):
        mask, cell = make_outline(program, config, rng)
        targets = np.array([r.target_area_m2 for r in program.rooms]) / (cell * cell)
        best: tuple[float, FloorPlan] | None = None
        for _ in range(config.attempts):
            labels = grow_rooms(mask, targets, zones, config, cell, rng)
            if labels is None:
                continue
            plan = FloorPlan(labels=labels, cell=cell, room_types=types, zones=zones)
            cost = door_cost(plan)
            if cost is None:
                continue
            score = layout_score(labels, targets, zones, config) + config.door_cost_weight * cost
            if best is None or score < best[0]:
                best = (score, plan)
        if best is not None:
            return best[1]
    raise GenerationError(
        f"no valid floorplan for {len(types)} rooms in {program.total_area_m2:.0f} m^2 after "
        f"{config.outline_attempts} outlines"
    )


# ---------------------------------------------------------------------------- outline


def make_outline(
    program: RoomProgram, config: FloorplanConfig, rng: np.random.Generator
) -> tuple[BoolGrid, float]:
    """A rectangle of cells with corner rectangles cut away, and the rescaled cell size."""
    nominal = float(rng.uniform(*config.grid_cell_m))
    n_cuts = int(rng.integers(config.corner_cuts[0], config.corner_cuts[1] + 1))
    cells = program.total_area_m2 / (nominal * nominal) * (1.0 + 0.08 * n_cuts)
    # Enough cells that every room can get a few.
    cells = max(cells, 3.0 * len(program.rooms))
    aspect = float(rng.uniform(*config.outline_aspect))
    nx = max(2, round(math.sqrt(cells * aspect)))
    nz = max(2, round(cells / nx))
    if rng.random() < 0.5:
        nx, nz = nz, nx
    mask = np.ones((nx, nz), dtype=bool)
    for _ in range(n_cuts):
        ci = int(rng.integers(1, max(1, math.floor(config.corner_cut_fraction * nx)) + 1))
        cj = int(rng.integers(1, max(1, math.floor(config.corner_cut_fraction * nz)) + 1))
        trial = mask.copy()
        si = slice(0, ci) if rng.random() < 0.5 else slice(nx - ci, nx)
        sj = slice(0, cj) if rng.random() < 0.5 else slice(nz - cj, nz)
        trial[si, sj] = False
        if np.count_nonzero(trial) >= 3 * len(program.rooms) and _connected(trial):
            mask = trial
    cell = round(math.sqrt(program.total_area_m2 / np.count_nonzero(mask)), 2)
    return mask, cell


def _connected(mask: BoolGrid) -> bool:
    _, n = ndimage.label(mask)
    return bool(n == 1)


# ----------------------------------------------------------------------------- growth


def grow_rooms(
    mask: BoolGrid,
    targets: NDArray[np.float64],
    zones: tuple[str, ...],
    config: FloorplanConfig,
    cell: float,
    rng: np.random.Generator,
) -> IntGrid | None:
    """One constrained-growth layout; ``None`` when a room ends up with a hole."""
    labels = np.where(mask, _FREE, OUTSIDE).astype(np.int64)
    n = len(targets)
    seeds = _seeds(labels, zones, rng)
    if seeds is None:
        return None
    rects = []
    for r, (i, j) in enumerate(seeds):
        labels[i, j] = r
        rects.append([i, i + 1, j, j + 1])
    hall_w = max(1, math.floor(config.hallway_max_width_m / cell + 1e-9))
    _grow_rectangles(labels, rects, targets, zones, config, hall_w, rng)
    _grow_l_shapes(labels, targets, zones, rng)
    labels[labels == _FREE] = OUTSIDE  # unreachable leftovers (never with a connected mask)
    for r in range(n):
        m = labels == r
        if not m.any():
            return None
        if not np.array_equal(ndimage.binary_fill_holes(m), m):
            return None
        _, k = ndimage.label(m)
        if k != 1:
            return None
        try:
            grid_polygon(m)
        except ValueError:
            return None
    return labels


def _seeds(
    labels: IntGrid, zones: tuple[str, ...], rng: np.random.Generator
) -> list[tuple[int, int]] | None:
    free = np.argwhere(labels == _FREE)
    if len(free) < len(zones):
        return None
    axis = int(rng.integers(2))
    extent = free[:, axis].astype(np.float64)
    span = max(extent.max() - extent.min(), 1.0)
    p = (extent - extent.min()) / span
    if rng.random() < 0.5:
        p = 1.0 - p
    zone_weight = {
        "public": (1.0 - p) ** 2,
        "private": p**2,
        "circulation": 1.0 - np.abs(2.0 * p - 1.0),
        "service": np.full_like(p, 0.5),
    }
    taken = np.zeros(len(free), dtype=bool)
    seeds: list[tuple[int, int]] = []
    for zone in zones:
        w = zone_weight[zone] + 0.05
        if seeds:
            d = np.min(
                np.abs(free[:, None, :] - np.asarray(seeds)[None, :, :]).sum(axis=2), axis=1
            ).astype(np.float64)
            w = w * np.minimum(d, 6.0) ** 2
        w = np.where(taken, 0.0, w)
        if w.sum() <= 0:
            return None
        k = int(rng.choice(len(free), p=w / w.sum()))
        taken[k] = True
        seeds.append((int(free[k, 0]), int(free[k, 1])))
    return seeds


def _grow_rectangles(
    labels: IntGrid,
    rects: list[list[int]],
    targets: NDArray[np.float64],
    zones: tuple[str, ...],
    config: FloorplanConfig,
    hall_w: int,
    rng: np.random.Generator,
) -> None:
    active = list(range(len(rects)))
    while active:
        w = np.array([targets[r] for r in active])
        r = active[int(rng.choice(len(active), p=w / w.sum()))]
        i0, i1, j0, j1 = rects[r]
        area = (i1 - i0) * (j1 - j0)
        if area >= targets[r]:
            active.remove(r)
            continue
        options: list[tuple[float, int, int]] = []
        for d, (axis, step) in enumerate(_DIRECTIONS):
            line = _rect_line(labels, rects[r], axis, step)
            if line is None:
                continue
            new = list(rects[r])
            if axis == 0:
                new[0 if step < 0 else 1] += step
            else:
                new[2 if step < 0 else 3] += step
            sx, sz = new[1] - new[0], new[3] - new[2]
            new_area = sx * sz
            if new_area > 1.25 * targets[r] + 1:
                continue
            if zones[r] == "circulation":
                if min(sx, sz) > hall_w:
                    continue
                badness = -float(max(sx, sz))  # hallways grow long
            else:
                aspect = max(sx, sz) / min(sx, sz)
                if aspect > config.max_room_aspect:
                    continue
                badness = aspect
            options.append((badness + 0.3 * float(rng.random()), d, 0))
        if not options:
            active.remove(r)
            continue
        _, d, _ = min(options)
        axis, step = _DIRECTIONS[d]
        i0, i1, j0, j1 = rects[r]
        if axis == 0:
            i = i0 - 1 if step < 0 else i1
            labels[i, j0:j1] = r
            rects[r][0 if step < 0 else 1] += step
        else:
            j = j0 - 1 if step < 0 else j1
            labels[i0:i1, j] = r
            rects[r][2 if step < 0 else 3] += step


def _rect_line(labels: IntGrid, rect: list[int], axis: int, step: int) -> bool | None:
    """``True`` when the full line of cells beyond ``rect`` in a direction is free."""
    i0, i1, j0, j1 = rect
    nx, nz = labels.shape
    if axis == 0:
        i = i0 - 1 if step < 0 else i1
        if not 0 <= i < nx:
            return None
        line = labels[i, j0:j1]
    else:
        j = j0 - 1 if step < 0 else j1
        if not 0 <= j < nz:
            return None
        line = labels[i0:i1, j]
    return True if bool(np.all(line == _FREE)) else None


def _grow_l_shapes(
    labels: IntGrid,
    targets: NDArray[np.float64],
    zones: tuple[str, ...],
    rng: np.random.Generator,
) -> None:
    """Grow rooms by partial lines until no free cell touches a room."""
    n = len(targets)
    done = np.zeros(n, dtype=bool)
    while not done.all():
        free = labels == _FREE
        if not free.any():
            return
        areas = np.array([np.count_nonzero(labels == r) for r in range(n)], dtype=np.float64)
        ratio = areas / targets + 1e-3 * rng.random(n)
        # Hallways take leftovers only when nobody else can.
        ratio = ratio + np.array([100.0 if z == "circulation" else 0.0 for z in zones])
        ratio[done] = np.inf
        r = int(np.argmin(ratio))
        run = _best_run(labels == r, free)
        if run is None:
            done[r] = True
            continue
        ii, jj = run
        labels[ii, jj] = r


def _best_run(room: BoolGrid, free: BoolGrid) -> tuple[NDArray[np.int64], NDArray[np.int64]] | None:
    """The longest contiguous run of free cells along one side line of ``room``."""
    best: tuple[int, NDArray[np.int64], NDArray[np.int64]] | None = None
    for axis, step in _DIRECTIONS:
        grown = np.zeros_like(room)
        if axis == 0:
            if step > 0:
                grown[1:, :] = room[:-1, :]
            else:
                grown[:-1, :] = room[1:, :]
        elif step > 0:
            grown[:, 1:] = room[:, :-1]
        else:
            grown[:, :-1] = room[:, 1:]
        cand = grown & free
        if not cand.any():
            continue
        ci, cj = np.nonzero(cand)
        line_coord = ci if axis == 0 else cj
        along = cj if axis == 0 else ci
        values, counts = np.unique(line_coord, return_counts=True)
        line = values[int(np.argmax(counts))]
        pos = np.sort(along[line_coord == line])
        breaks = np.nonzero(np.diff(pos) != 1)[0]
        starts = np.concatenate([[0], breaks + 1])
        ends = np.concatenate([breaks + 1, [len(pos)]])
        k = int(np.argmax(ends - starts))
        seg = pos[starts[k] : ends[k]]
        if best is None or len(seg) > best[0]:
            fixed = np.full(len(seg), line, dtype=np.int64)
            best = (len(seg), fixed, seg) if axis == 0 else (len(seg), seg, fixed)
    if best is None:
        return None
    return best[1], best[2]


# ------------------------------------------------------------------------------ score


def layout_score(
    labels: IntGrid, targets: NDArray[np.float64], zones: tuple[str, ...], config: FloorplanConfig
) -> float:
    """Lower is better: relative area error, extra corners, one-cell-thin cells."""
    score = 0.0
    for r, target in enumerate(targets):
        m = labels == r
        area = float(np.count_nonzero(m))
        score += config.area_weight * abs(area / target - 1.0) / len(targets)
        score += config.corner_weight * (count_corners(m) - 4)
        if zones[r] != "circulation":
            score += config.thin_weight * thin_cells(m)
    return score


def count_corners(mask: BoolGrid) -> int:
    """Number of polygon vertices of a rectilinear cell region."""
    p = np.pad(mask, 1).astype(np.int8)
    a, b, c, d = p[:-1, :-1], p[1:, :-1], p[:-1, 1:], p[1:, 1:]
    s = a + b + c + d
    diagonal = (s == 2) & (a == d)
    return int(np.count_nonzero((s == 1) | (s == 3)) + 2 * np.count_nonzero(diagonal))


def thin_cells(mask: BoolGrid) -> int:
    """Cells of the region not covered by any 2x2 block inside the region."""
    blocks = mask[:-1, :-1] & mask[1:, :-1] & mask[:-1, 1:] & mask[1:, 1:]
    covered = np.zeros_like(mask)
    covered[:-1, :-1] |= blocks
    covered[1:, :-1] |= blocks
    covered[:-1, 1:] |= blocks
    covered[1:, 1:] |= blocks
    return int(np.count_nonzero(mask & ~covered))


# --------------------------------------------------------------------- grid geometry


def grid_polygon(mask: BoolGrid) -> list[tuple[int, int]]:
    """Counter-clockwise vertices (grid coordinates) of a hole-free, 4-connected region."""
    # Directed boundary edges with the region on the left (counter-clockwise in (x, z)).
    p = np.pad(mask, 1)
    nxt: dict[tuple[int, int], tuple[int, int]] = {}

    def edge(a: tuple[int, int], b: tuple[int, int]) -> None:
        if a in nxt:
            raise ValueError("region touches itself at a corner")
        nxt[a] = b

    ii, jj = np.nonzero(p[1:-1, 1:-1])
    for i, j in zip(ii.tolist(), jj.tolist(), strict=True):
        pi, pj = i + 1, j + 1
        if not p[pi, pj - 1]:  # face at z = j, walk +x
            edge((i, j), (i + 1, j))
        if not p[pi + 1, pj]:  # face at x = i + 1, walk +z
            edge((i + 1, j), (i + 1, j + 1))
        if not p[pi, pj + 1]:  # face at z = j + 1, walk -x
            edge((i + 1, j + 1), (i, j + 1))
        if not p[pi - 1, pj]:  # face at x = i, walk -z
            edge((i, j + 1), (i, j))
    start = min(nxt)
    loop = [start]
    cur = nxt[start]
    while cur != start:
        loop.append(cur)
        cur = nxt[cur]
    if len(loop) != len(nxt):
        raise ValueError("region boundary is not a single loop")
    # Drop collinear vertices.
    out: list[tuple[int, int]] = []
    m = len(loop)
    for k in range(m):
        a, b, c = loop[k - 1], loop[k], loop[(k + 1) % m]
        if (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0]) != 0:
            out.append(b)
    return out


def grid_shared_runs(labels: IntGrid) -> list[tuple[tuple[int, int], str, int, int, int]]:
    """Maximal runs of grid edges between two rooms: ``(rooms, axis, line, lo, hi)``."""
    runs: list[tuple[tuple[int, int], str, int, int, int]] = []
    # Lines x = i (walls along z) between labels[i-1, j] and labels[i, j].
    a, b = labels[:-1, :], labels[1:, :]
    _collect(runs, a, b, "z")
    a2, b2 = labels[:, :-1].T, labels[:, 1:].T
    _collect(runs, a2, b2, "x")
    return runs


def _collect(
    runs: list[tuple[tuple[int, int], str, int, int, int]],
    a: IntGrid,
    b: IntGrid,
    axis: str,
) -> None:
    diff = (a != b) & (a >= 0) & (b >= 0)
    li, pos = np.nonzero(diff)
    if len(li) == 0:
        return
    pa, pb = np.minimum(a[li, pos], b[li, pos]), np.maximum(a[li, pos], b[li, pos])
    order = np.lexsort((pos, pb, pa, li))
    li, pos, pa, pb = li[order], pos[order], pa[order], pb[order]
    start = 0
    for k in range(1, len(li) + 1):
        if (
            k == len(li)
            or li[k] != li[start]
            or pa[k] != pa[start]
            or pb[k] != pb[start]
            or pos[k] != pos[k - 1] + 1
        ):
            runs.append(
                (
                    (int(pa[start]), int(pb[start])),
                    axis,
                    int(li[start]) + 1,
                    int(pos[start]),
                    int(pos[k - 1]) + 1,
                )
            )
            start = k
