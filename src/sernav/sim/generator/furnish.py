"""Furnishing one room: semantic groups, objects by room priors, wall-mounted and stacked
objects, clutter, with clearances and a reachability check after every obstacle.

What goes where comes from the co-occurrence table (:mod:`sernav.vocabulary.cooccurrence`,
ProcTHOR's placement statistics): the room priors weight the objects drawn for a room, a
group member is placed with the probability of its near relation to what it is placed with
(``in_room`` members: its room prior), and every receptacle carries each object of its
``on_top`` relations with that relation's probability. The catalog's groups give the
geometry (which side, how far, how many).

Rules (ProcTHOR-style): objects stand against walls, in corners or in the middle of the room
as their category says; wall and corner objects keep ``clearance_front_m`` free in front,
middle objects ``clearance_middle_m`` all round (members of one group may use each other's
clearance); nothing stands in front of a door; after each obstacle the room's doors must stay
connected for the agent and no real pocket of floor may be cut off, else the candidate is
dropped. At the end, objects the agent cannot get within ``reach_distance_m`` of are removed.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from shapely.geometry import LineString

from sernav.sim.catalog import (
    Catalog,
    CategorySpec,
    GroupMember,
    GroupSpec,
    Placement,
    RoomTypeSpec,
)
from sernav.sim.generator.config import FurnitureConfig
from sernav.sim.generator.roomgeom import (
    FRONT,
    RIGHT,
    DoorSide,
    ReachRaster,
    RoomGeometry,
    any_overlap,
    facing_index,
    footprint,
    footprints,
    strip,
)
from sernav.sim.generator.sites import PlacementSites, clearance_rects
from sernav.vocabulary.cooccurrence import Cooccurrence

FloatArray = NDArray[np.float64]
Rect = tuple[float, float, float, float]
_NO_GROUP = -1
#: Gap between a wall face and a wall-mounted object or door leaf (m).
_WALL_GAP = 0.005
#: Margin kept from the rim of a supporting surface (m).
_SURFACE_MARGIN = 0.01
#: Wall-mounted objects keep this far from door openings and wall ends (m).
_WALL_OBJECT_MARGIN = 0.1
#: Stacked and wall-mounted objects stay this far below the ceiling (m).
_CEILING_MARGIN = 0.05
#: Wall-mounted objects above another object hang at least this far above its top (m).
_ABOVE_GAP = 0.08
#: Raster checks per placement before giving up on the remaining candidates.
_RASTER_CHECKS = 4
#: Orders a category's floor sites ``(N, 3)`` in a room: the indices to try them in.
SiteOrder = Callable[["RoomFurnisher", str], Callable[[FloatArray], NDArray[np.int64]]]


@dataclass
class Placed:
    """An object being placed. ``k`` quarter turns: yaw = k * pi / 2, front = ``FRONT[k]``."""

    category: str
    kind: Placement
    cx: float
    cz: float
    width: float
    height: float
    depth: float
    k: int
    bottom: float
    group: int
    clearance: Rect
    support: int | None = None
    edge: int | None = None
    walkable: bool = False

    @property
    def footprint(self) -> Rect:
        return footprint(self.cx, self.cz, self.width, self.depth, self.k)

    @property
    def top(self) -> float:
        return self.bottom + self.height

    def box3(self) -> tuple[float, float, float, float, float, float]:
        x0, z0, x1, z1 = self.footprint
        return (x0, self.bottom, z0, x1, self.top, z1)


@dataclass(frozen=True)
class LeafRequest:
    """An open door leaf to lay flat against the wall beside a door (``side``: +1 / -1
    along the wall edge)."""

    door_side: DoorSide
    side: int


class RoomFurnisher:
    """Mutable placement state of one room."""

    def __init__(
        self,
        geom: RoomGeometry,
        room: RoomTypeSpec,
        catalog: Catalog,
        config: FurnitureConfig,
        wall_height: float,
        rng: np.random.Generator,
        cooccurrence: Cooccurrence,
    ) -> None:
        self.geom = geom
        self.room = room
        self.catalog = catalog
        self.cooc = cooccurrence
        self.cfg = config
        self.wall_height = wall_height
        self.rng = rng
        self.sites = PlacementSites(geom, config.wall_padding_m, rng)
        self.placed: list[Placed] = []
        self.raster = ReachRaster(
            geom,
            config.raster_resolution_m,
            config.agent_radius_m + config.reach_margin_m,
            config.max_pocket_m2,
        )
        self._keepouts = np.asarray([ds.keepout for ds in geom.doors], dtype=np.float64).reshape(
            -1, 4
        )
        self._groups = 0
        #: (support index, category) pairs a group already drew for stacking.
        self._stack_drawn: set[tuple[int, str]] = set()
        #: Above the default context strength only (:mod:`sernav.sim.generator.companions`):
        #: given the room and a category, the order to try that category's floor sites in
        #: (indices into the candidates). None: as drawn (the default world).
        self.site_order: SiteOrder | None = None

    # ------------------------------------------------------------------ state views

    def _new_group(self) -> int:
        self._groups += 1
        return self._groups

    def _obstacles(self) -> FloatArray:
        h = self.cfg.agent_height_m
        rects = [
            p.footprint
            for p in self.placed
            if not p.walkable and p.kind != "surface" and p.bottom < h
        ]
        return np.asarray(rects, dtype=np.float64).reshape(-1, 4)

    def _floor_rects(self, exclude: frozenset[int] = frozenset()) -> FloatArray:
        rects = [
            p.footprint for i, p in enumerate(self.placed) if p.kind == "floor" and i not in exclude
        ]
        return np.asarray(rects, dtype=np.float64).reshape(-1, 4)

    def _boxes(self, kinds: tuple[str, ...], exclude: frozenset[int] = frozenset()) -> FloatArray:
        boxes = [
            p.box3() for i, p in enumerate(self.placed) if p.kind in kinds and i not in exclude
        ]
        return np.asarray(boxes, dtype=np.float64).reshape(-1, 6)

    def _foreign_clearances(self, group: int) -> FloatArray:
        rects = [p.clearance for p in self.placed if p.group != group or group == _NO_GROUP]
        return np.asarray(rects, dtype=np.float64).reshape(-1, 4)

    def _foreign_obstacle_rects(self, group: int) -> FloatArray:
        rects = [
            p.footprint
            for p in self.placed
            if p.kind == "floor" and not p.walkable and (p.group != group or group == _NO_GROUP)
        ]
        return np.asarray(rects, dtype=np.float64).reshape(-1, 4)

    def count(self, category: str) -> int:
        return sum(1 for p in self.placed if p.category == category)

    # ------------------------------------------------------------------ sampling

    def _size(self, spec: CategorySpec, kind: Placement) -> tuple[float, float, float]:
        s = spec.size_for(kind)
        return (
            float(self.rng.uniform(*s.width)),
            float(self.rng.uniform(*s.height)),
            float(self.rng.uniform(*s.depth)),
        )

    # ------------------------------------------------------------------ floor objects

    def try_floor(
        self,
        category: str,
        size: tuple[float, float, float],
        cands: FloatArray,
        group: int,
        clearance: str | list[str],
        edges: NDArray[np.int64] | None = None,
        exclude: frozenset[int] = frozenset(),
        ignore_keepouts: bool = False,
    ) -> int | None:
        """Place a floor object at the first valid candidate ``(cx, cz, k)``; its index."""
        if len(cands) == 0:
            return None
        spec = self.catalog.category(category)
        width, height, depth = size
        k = cands[:, 2].astype(np.int64)
        fps = footprints(cands[:, 0], cands[:, 1], width, depth, k)
        modes = [clearance] * len(cands) if isinstance(clearance, str) else clearance
        clear = np.empty_like(fps)
        for mode in set(modes):
            sel = np.array([m == mode for m in modes])
            clear[sel] = clearance_rects(fps[sel], k[sel], mode, self.cfg)
        ok = self.geom.contains(fps) & self.geom.contains(clear)
        ok &= ~any_overlap(fps, self._floor_rects(exclude))
        if not spec.walkable:
            if not ignore_keepouts:
                ok &= ~any_overlap(fps, self._keepouts)
            ok &= ~any_overlap(fps, self._foreign_clearances(group))
            ok &= ~any_overlap(clear, self._foreign_obstacle_rects(group))
        walls = self._boxes(("wall",))
        if len(walls):
            boxes = np.stack(
                [
                    fps[:, 0],
                    np.zeros(len(fps)),
                    fps[:, 1],
                    fps[:, 2],
                    np.full(len(fps), height),
                    fps[:, 3],
                ],
                axis=1,
            )
            ok &= ~_any_overlap3(boxes, walls)
        # At most _RASTER_CHECKS candidates get the (costly) reachability check.
        for row in np.nonzero(ok)[0][:_RASTER_CHECKS]:
            p = Placed(
                category=category,
                kind="floor",
                cx=float(cands[row, 0]),
                cz=float(cands[row, 1]),
                width=width,
                height=height,
                depth=depth,
                k=int(k[row]),
                bottom=0.0,
                group=group,
                clearance=tuple(float(v) for v in clear[row]),  # type: ignore[arg-type]
                edge=int(edges[row]) if edges is not None and edges[row] >= 0 else None,
                walkable=spec.walkable,
            )
            self.placed.append(p)
            if spec.walkable or height <= 0.0:
                return len(self.placed) - 1
            if self.raster.acceptable(self._obstacles()):
                return len(self.placed) - 1
            self.placed.pop()
        return None

    def place_floor(
        self, category: str, group: int, size: tuple[float, float, float] | None = None
    ) -> int | None:
        """Place a floor object where its category's anchor says (wall, corner, middle, any)."""
        spec = self.catalog.category(category)
        w, h, d = size if size is not None else self._size(spec, "floor")
        n = self.cfg.placement_candidates
        anchor = spec.anchor
        by_door = self._site_order(category)
        if anchor == "corner":
            cands, edges = self.sites.corners(w, d)
            order = by_door(cands)
            got = self.try_floor(category, (w, h, d), cands[order], group, "front", edges[order])
            if got is not None:
                return got
            anchor = "wall"
        if anchor == "wall":
            cands, edges = self.sites.wall(w, d, n)
            order = by_door(cands)
            return self.try_floor(category, (w, h, d), cands[order], group, "front", edges[order])
        if anchor == "middle":
            cands = self.sites.middle(n)
            return self.try_floor(category, (w, h, d), cands[by_door(cands)], group, "around")
        wc, we = self.sites.wall(w, d, n // 2)
        mc = self.sites.middle(n - len(wc))
        cands = np.concatenate([wc, mc])
        edges = np.concatenate([we, np.full(len(mc), -1, dtype=np.int64)])
        modes = ["front"] * len(wc) + ["around"] * len(mc)
        order = self.rng.permutation(len(cands))
        order = order[by_door(cands[order])]
        return self.try_floor(
            category, (w, h, d), cands[order], group, [modes[i] for i in order], edges[order]
        )

    def _site_order(self, category: str) -> Callable[[FloatArray], NDArray[np.int64]]:
        """The order to try floor sites of ``category`` in: as drawn unless ``site_order``
        says otherwise (above the default context strength only)."""
        if self.site_order is None:
            return lambda c: np.arange(len(c))
        return self.site_order(self, category)

    # ------------------------------------------------------------------ wall objects

    def place_wall(
        self,
        category: str,
        group: int,
        edge: int | None = None,
        along: float | None = None,
        min_bottom: float = 0.0,
    ) -> int | None:
        """Hang a wall-mounted object on a wall (optionally a given edge and position)."""
        spec = self.catalog.category(category)
        w, h, d = self._size(spec, "wall")
        assert spec.mount_height is not None  # guaranteed by the catalog model
        bottom = max(float(self.rng.uniform(*spec.mount_height)), min_bottom)
        if bottom + h > self.wall_height - _CEILING_MARGIN:
            return None
        m = _WALL_OBJECT_MARGIN
        if edge is not None and along is not None:
            trials = [(edge, along)]
        else:
            edges = [i for i, e in enumerate(self.geom.edges) if e.length >= w + 2 * m]
            if not edges:
                return None
            lengths = np.array([self.geom.edges[i].length for i in edges])
            picks = self.rng.choice(
                len(edges), size=self.cfg.placement_candidates, p=lengths / lengths.sum()
            )
            trials = []
            for p_i in picks:
                e = self.geom.edges[edges[int(p_i)]]
                trials.append(
                    (edges[int(p_i)], float(self.rng.uniform(e.lo + w / 2 + m, e.hi - w / 2 - m)))
                )
        boxes = self._boxes(("floor", "wall", "surface"))
        low = bottom < self.cfg.agent_height_m
        checks = 0
        for e_i, a in trials:
            e = self.geom.edges[e_i]
            a0, a1 = a - w / 2.0, a + w / 2.0
            if a0 < e.lo + m - 1e-9 or a1 > e.hi - m + 1e-9:
                continue
            if any(lo < a1 and a0 < hi for lo, hi in self.geom.door_intervals(e_i, m)):
                continue
            if spec.exterior_wall_only and not e.is_exterior(a0, a1):
                continue
            fp = strip(e, a0, a1, _WALL_GAP, _WALL_GAP + d)
            box = np.array([[fp[0], bottom, fp[1], fp[2], bottom + h, fp[3]]])
            if len(boxes) and _any_overlap3(box, boxes)[0]:
                continue
            if low and any_overlap(np.asarray([fp]), self._keepouts)[0]:
                continue
            x0, z0, x1, z1 = fp
            p = Placed(
                category=category,
                kind="wall",
                cx=0.5 * (x0 + x1),
                cz=0.5 * (z0 + z1),
                width=w,
                height=h,
                depth=d,
                k=facing_index(e.normal),
                bottom=bottom,
                group=group,
                clearance=(x0, z0, x0, z0),
                edge=e_i,
            )
            self.placed.append(p)
            if not low or self.raster.acceptable(self._obstacles()):
                return len(self.placed) - 1
            self.placed.pop()
            checks += 1
            if checks >= _RASTER_CHECKS:
                break
        return None

    def place_leaf(self, request: LeafRequest) -> int | None:
        """Lay an open door leaf flat against the wall beside its door."""
        spec = self.catalog.category("door")
        w, h, d = self._size(spec, "floor")
        ds = request.door_side
        e = self.geom.edges[ds.edge]
        lo, hi = ds.opening
        if request.side > 0:
            a0, a1 = hi + 0.02, hi + 0.02 + w
        else:
            a0, a1 = lo - 0.02 - w, lo - 0.02
        if a0 < e.lo or a1 > e.hi:
            return None
        for other in self.geom.doors:
            if other is not ds and other.edge == ds.edge:
                o0, o1 = other.opening
                if o0 - 0.05 < a1 and a0 < o1 + 0.05:
                    return None
        fp = strip(e, a0, a1, _WALL_GAP, _WALL_GAP + d)
        cand = np.array([[0.5 * (fp[0] + fp[2]), 0.5 * (fp[1] + fp[3]), facing_index(e.normal)]])
        return self.try_floor(
            "door", (w, h, d), cand, _NO_GROUP, "none", np.array([ds.edge]), ignore_keepouts=True
        )

    # ------------------------------------------------------------------ stacked objects

    def place_on(
        self, category: str, support: int, group: int, align: str = "any", tries: int = 12
    ) -> int | None:
        """Stand an object on the surface of ``support``."""
        spec = self.catalog.category(category)
        sup = self.placed[support]
        surf = self.catalog.category(sup.category).surface
        if surf is None:
            return None
        w, h, d = self._size(spec, "surface")
        rx0, rd0, rx1, rd1 = surf.region
        # Region in the support's local frame: x right, z back (front is local -z).
        lx0, lx1 = (rx0 - 0.5) * sup.width, (rx1 - 0.5) * sup.width
        lz0, lz1 = (0.5 - rd1) * sup.depth, (0.5 - rd0) * sup.depth
        m = _SURFACE_MARGIN
        lo = spec.size_for("surface")
        w = min(w, lx1 - lx0 - 2 * m)
        d = min(d, lz1 - lz0 - 2 * m)
        if w < lo.width[0] - 1e-9 or d < lo.depth[0] - 1e-9:
            return None
        bottom = sup.bottom + surf.height * sup.height
        if bottom + h > self.wall_height - _CEILING_MARGIN:
            return None
        boxes = self._boxes(("floor", "wall", "surface"), exclude=frozenset({support}))
        rx, rz = RIGHT[sup.k]
        fx, fz = FRONT[sup.k]
        for _ in range(tries):
            if align == "center":
                lx, lz = 0.5 * (lx0 + lx1), 0.5 * (lz0 + lz1)
            else:
                lx = (
                    float(self.rng.uniform(lx0 + w / 2 + m, lx1 - w / 2 - m))
                    if lx1 - lx0 > w + 2 * m
                    else 0.5 * (lx0 + lx1)
                )
                if align == "back":
                    lz = lz1 - m - d / 2
                else:
                    lz = (
                        float(self.rng.uniform(lz0 + d / 2 + m, lz1 - d / 2 - m))
                        if lz1 - lz0 > d + 2 * m
                        else 0.5 * (lz0 + lz1)
                    )
            # local +z is the back: plan = centre + lx * right - lz * front
            cx = sup.cx + lx * rx - lz * fx
            cz = sup.cz + lx * rz - lz * fz
            fp = footprint(cx, cz, w, d, sup.k)
            box = np.array([[fp[0], bottom, fp[1], fp[2], bottom + h, fp[3]]])
            if len(boxes) and _any_overlap3(box, boxes)[0]:
                if align == "center":
                    return None
                continue
            self.placed.append(
                Placed(
                    category=category,
                    kind="surface",
                    cx=cx,
                    cz=cz,
                    width=w,
                    height=h,
                    depth=d,
                    k=sup.k,
                    bottom=bottom,
                    group=group,
                    clearance=(fp[0], fp[1], fp[0], fp[1]),
                    support=support,
                )
            )
            return len(self.placed) - 1
        return None

    def _lift(self, index: int, dy: float) -> None:
        """Raise an object and everything standing on it."""
        self.placed[index].bottom += dy
        for j, p in enumerate(self.placed):
            if p.support == index and p.kind == "surface":
                self._lift(j, dy)

    # ------------------------------------------------------------------ groups

    def place_group(self, group: GroupSpec) -> bool:
        """Place an anchor and its members; the best of ``group_attempts`` tries is kept."""
        best: tuple[float, list[Placed]] | None = None
        for _ in range(self.cfg.group_attempts):
            mark = len(self.placed)
            gid = self._new_group()
            anchor = self.place_floor(group.anchor, gid)
            if anchor is None:
                continue
            placed, wanted = self._place_members(group, anchor, gid)
            if placed >= wanted:
                return True
            score = placed / max(wanted, 1)
            if best is None or score > best[0]:
                best = (score, self.placed[mark:])
            del self.placed[mark:]
        if best is None:
            return False
        self.placed.extend(best[1])
        return True

    def member_prob(self, m: GroupMember, of: str) -> float:
        """Probability of a group member: its near relation to ``of`` in the co-occurrence
        table, or for ``in_room`` members its room prior; the catalog's ``prob`` only where
        the table has no such relation. Never placed where its room prior is 0."""
        prior = self.cooc.room_prior(m.category, self.room.name)
        if m.relation == "in_room" or prior <= 0.0:
            return prior
        rel = self.cooc.relation(of, m.category, m.relation)
        return rel.p if rel is not None else m.prob

    def _choices(self, group: GroupSpec) -> dict[str, int | None]:
        """For each choice tag, the index of the chosen member (or ``None``); alternatives
        are weighted by their probabilities (rescaled when they add up to more than 1)."""
        out: dict[str, int | None] = {}
        tags = {m.choice for m in group.members if m.choice is not None}
        for tag in sorted(tags):
            idx = [i for i, m in enumerate(group.members) if m.choice == tag]
            members = [group.members[i] for i in idx]
            probs = np.array([self.member_prob(m, m.of or group.anchor) for m in members])
            none = max(0.0, 1.0 - probs.sum())
            weights = np.append(probs, none)
            if weights.sum() <= 0.0:
                out[tag] = None
                continue
            pick = int(self.rng.choice(len(weights), p=weights / weights.sum()))
            out[tag] = idx[pick] if pick < len(idx) else None
        return out

    def _place_members(self, group: GroupSpec, anchor: int, gid: int) -> tuple[int, int]:
        instances: dict[str, list[int]] = {group.anchor: [anchor]}
        chosen = self._choices(group)
        placed = wanted = 0
        for i, m in enumerate(group.members):
            of = group.anchor if m.of is None else m.of
            if m.choice is not None:
                if chosen[m.choice] != i:
                    continue
                prob = 1.0
            else:
                prob = self.member_prob(m, of)
            targets = instances.get(of, [])
            for target in list(targets):
                if m.relation == "on_top":
                    self._stack_drawn.add((target, m.category))
                if self.rng.random() >= prob:
                    continue
                n = int(self.rng.integers(m.count[0], m.count[1] + 1))
                if n == 0:
                    continue
                got = self._place_member(m, target, gid, n)
                wanted += n
                placed += len(got)
                instances.setdefault(m.category, []).extend(got)
        return placed, wanted

    def _place_member(self, m: GroupMember, target: int, gid: int, n: int) -> list[int]:
        if m.relation == "around":
            return self._around(m, target, gid, n)
        out: list[int] = []
        for _ in range(n):
            got = self._relation(m, target, gid)
            if got is not None:
                out.append(got)
        return out

    def _gap(self, m: GroupMember) -> float:
        return float(self.rng.uniform(*m.gap))

    def _relation(self, m: GroupMember, target: int, gid: int) -> int | None:
        of = self.placed[target]
        spec = self.catalog.category(m.category)
        if m.relation == "on_top":
            return self.place_on(m.category, target, gid, m.align)
        if m.relation == "above":
            if of.edge is None:
                return None
            e = self.geom.edges[of.edge]
            along = of.cx if e.axis == 0 else of.cz
            return self.place_wall(m.category, gid, of.edge, along, of.top + _ABOVE_GAP)
        if m.relation == "in_room":
            kind = spec.placement[0]
            if kind == "wall":
                return self.place_wall(m.category, self._new_group())
            if kind == "surface":
                return None
            return self.place_floor(m.category, self._new_group())
        if m.relation == "under":
            return self._under(m, target, gid)
        w, h, d = self._size(spec, "floor")
        fx, fz = FRONT[of.k]
        rx, rz = RIGHT[of.k]
        if m.relation == "in_front":
            dist = of.depth / 2.0 + self._gap(m) + d / 2.0
            k = (of.k + 2) % 4
            rows = [
                (of.cx + fx * dist + rx * o, of.cz + fz * dist + rz * o, k)
                for o in (0.0, 0.1, -0.1)
            ]
            return self.try_floor(m.category, (w, h, d), np.asarray(rows), gid, "none")
        if m.relation == "beside":
            return self._beside(m, target, gid, (w, h, d))
        if m.relation == "facing":
            return self._facing(m, target, gid, (w, h, d))
        return None

    def _beside(
        self, m: GroupMember, target: int, gid: int, size: tuple[float, float, float]
    ) -> int | None:
        of = self.placed[target]
        w, _, d = size
        fx, fz = FRONT[of.k]
        rx, rz = RIGHT[of.k]

        def back(p: Placed) -> float:
            return (p.cx * fx + p.cz * fz) - p.depth / 2.0

        def along(p: Placed) -> float:
            return p.cx * rx + p.cz * rz

        line = back(of)
        run = [
            (along(p) - p.width / 2.0, along(p) + p.width / 2.0)
            for p in self.placed
            if p.group == gid and p.kind == "floor" and p.k == of.k and abs(back(p) - line) < 0.05
        ]
        lo, hi = along(of) - of.width / 2.0, along(of) + of.width / 2.0
        changed = True
        while changed:
            changed = False
            for a, b in run:
                if (a <= hi + 0.15 and b >= lo - 0.15) and (a < lo or b > hi):
                    lo, hi = min(lo, a), max(hi, b)
                    changed = True
        g = self._gap(m)
        f = line + d / 2.0
        rows = []
        for a in (hi + g + w / 2.0, lo - g - w / 2.0):
            rows.append((a * rx + f * fx, a * rz + f * fz, of.k))
        order = self.rng.permutation(2)
        cands = np.asarray(rows)[order]
        edges = np.full(2, -1 if of.edge is None else of.edge, dtype=np.int64)
        return self.try_floor(m.category, size, cands, gid, "front", edges)

    def _facing(
        self, m: GroupMember, target: int, gid: int, size: tuple[float, float, float]
    ) -> int | None:
        of = self.placed[target]
        d = size[2]
        fx, fz = FRONT[of.k]
        rx, rz = RIGHT[of.k]
        px, pz = of.cx + fx * of.depth / 2.0, of.cz + fz * of.depth / 2.0
        ray = LineString([(px, pz), (px + fx * 50.0, pz + fz * 50.0)])
        hit = ray.intersection(self.geom.free.exterior)
        pts = [hit] if hit.geom_type == "Point" else list(getattr(hit, "geoms", []))
        dists = [math.hypot(q.x - px, q.y - pz) for q in pts if q.geom_type == "Point"]
        if not dists:
            return None
        room_depth = min(dists)
        k = (of.k + 2) % 4
        pad = self.cfg.wall_padding_m
        wall_gap = room_depth - pad - d
        options: list[tuple[float, int]] = []
        if m.gap[0] <= wall_gap <= m.gap[1]:
            options.append((wall_gap, self._edge_at(px + fx * room_depth, pz + fz * room_depth)))
        free_gap = min(self._gap(m), wall_gap - 0.6)
        if free_gap >= m.gap[0]:
            options.append((free_gap, -1))
        for gap, edge in options:
            dist = gap + d / 2.0
            rows = [
                (px + fx * dist + rx * o, pz + fz * dist + rz * o, k)
                for o in (0.0, 0.2, -0.2, 0.4, -0.4)
            ]
            got = self.try_floor(
                m.category,
                size,
                np.asarray(rows),
                gid,
                "front",
                np.full(len(rows), edge, dtype=np.int64),
            )
            if got is not None:
                return got
        return None

    def _edge_at(self, x: float, z: float) -> int:
        for i, e in enumerate(self.geom.edges):
            along, across = (x, z) if e.axis == 0 else (z, x)
            if abs(across - e.coord) < 1e-6 and e.lo - 1e-6 <= along <= e.hi + 1e-6:
                return i
        return -1

    def _around(self, m: GroupMember, target: int, gid: int, n: int) -> list[int]:
        of = self.placed[target]
        spec = self.catalog.category(m.category)
        w, h, d = self._size(spec, "floor")
        fx, fz = FRONT[of.k]
        rx, rz = RIGHT[of.k]
        sides = {
            "front": ((fx, fz), (rx, rz), of.depth / 2.0, of.width),
            "back": ((-fx, -fz), (rx, rz), of.depth / 2.0, of.width),
            "left": ((-rx, -rz), (fx, fz), of.width / 2.0, of.depth),
            "right": ((rx, rz), (fx, fz), of.width / 2.0, of.depth),
        }
        per_side: list[list[tuple[float, float, int]]] = []
        for name in m.sides:
            (nx, nz), (ax, az), half, length = sides[name]
            slots = max(0, math.floor((length + 0.1) / (w + 0.1)))
            if slots == 0:
                continue
            dist = half + self._gap(m) + d / 2.0
            k = facing_index((-int(nx), -int(nz)))
            offsets = (np.arange(slots) - (slots - 1) / 2.0) * (length / slots)
            per_side.append(
                [(of.cx + nx * dist + ax * o, of.cz + nz * dist + az * o, k) for o in offsets]
            )
        # Long sides first, alternating, then the ends.
        per_side.sort(key=len, reverse=True)
        slots_in_order = [
            s[i]
            for i in range(max((len(s) for s in per_side), default=0))
            for s in per_side
            if i < len(s)
        ]
        out: list[int] = []
        for slot in slots_in_order:
            if len(out) >= n:
                break
            got = self.try_floor(m.category, (w, h, d), np.asarray([slot]), gid, "none")
            if got is not None:
                out.append(got)
        return out

    def _under(self, m: GroupMember, target: int, gid: int) -> int | None:
        of = self.placed[target]
        spec = self.catalog.category(m.category)
        s = spec.size_for("floor")
        margin = self._gap(m)
        w = max(of.width + 2 * margin, s.width[0])
        d = max(of.depth + 2 * margin, s.depth[0])
        if w > s.width[1] or d > s.depth[1]:
            return None
        h = float(self.rng.uniform(*s.height))
        cand = np.array([[of.cx, of.cz, of.k]])
        got = self.try_floor(m.category, (w, h, d), cand, gid, "none", exclude=frozenset({target}))
        if got is None:
            return None
        self._lift(target, h)
        of.support = got
        return got

    # ------------------------------------------------------------------ by priors

    def _weights(
        self, kind: Placement, exclude: frozenset[str] = frozenset()
    ) -> tuple[list[str], FloatArray]:
        """Categories placeable as ``kind`` with their room priors (the co-occurrence
        table) as weights, those with prior 0 and ``exclude`` left out."""
        names: list[str] = []
        weights: list[float] = []
        for name, spec in self.catalog.categories.items():
            if kind not in spec.placement or name in exclude:
                continue
            prior = self.cooc.room_prior(name, self.room.name)
            if prior <= 0.0:
                continue
            names.append(name)
            weights.append(prior)
        return names, np.asarray(weights, dtype=np.float64)

    def _allowed(self, name: str) -> bool:
        """Whether one more ``name`` may be placed on its own in this room."""
        n = self.count(name)
        return n < self.cfg.max_per_category and not (n and name in self.cfg.one_per_room)

    def _draw(self, names: list[str], weights: FloatArray) -> str | None:
        w = np.array(
            [wt if self._allowed(n) else 0.0 for n, wt in zip(names, weights, strict=True)]
        )
        if w.sum() <= 0:
            return None
        return names[int(self.rng.choice(len(names), p=w / w.sum()))]

    def _stochastic_round(self, x: float) -> int:
        return math.floor(x + float(self.rng.random()))

    def _group_anchors(self) -> frozenset[str]:
        """Anchors of the groups of this room type: they come with their group, not alone."""
        return frozenset(self.catalog.group(g).anchor for g in self.room.groups)

    def place_free_floor(self) -> None:
        names, weights = self._weights("floor", exclude=self._group_anchors() | {"door"})
        n = self._stochastic_round(self.geom.area * self.cfg.free_objects_per_m2)
        for _ in range(n):
            name = self._draw(names, weights)
            if name is None:
                return
            self.place_floor(name, self._new_group())

    def place_windows(self) -> None:
        prior = self.cooc.room_prior("window", self.room.name)
        if prior <= 0.0:
            return
        exterior = sum(
            e.length * float(e.exterior.mean()) for e in self.geom.edges if len(e.exterior)
        )
        rate = self.cfg.windows_per_exterior_m * prior
        for _ in range(self._stochastic_round(exterior * rate)):
            self.place_wall("window", self._new_group())

    def place_free_wall(self) -> None:
        names, weights = self._weights("wall", exclude=frozenset({"window"}))
        wall = sum(e.length for e in self.geom.edges) - sum(ds.door.width for ds in self.geom.doors)
        for _ in range(self._stochastic_round(max(wall, 0.0) * self.cfg.wall_objects_per_m)):
            name = self._draw(names, weights)
            if name is None:
                return
            self.place_wall(name, self._new_group())

    def place_receptacle_objects(self) -> None:
        """Objects on receptacles as ProcTHOR's small-object pass: for every supporting
        object and every ``on_top`` relation of its category, an instance with the
        relation's probability ``p``, then another with ``p`` again, up to
        ``max_per_receptacle``. Pairs a group already drew are skipped, and so are objects
        whose room prior here is 0."""
        supports = [
            i
            for i, p in enumerate(self.placed)
            if self.catalog.category(p.category).surface is not None and not p.walkable
        ]
        for i in supports:
            category = self.placed[i].category
            for rel in self.cooc.relations_from(category):
                if rel.relation != "on_top" or (i, rel.b) in self._stack_drawn:
                    continue
                spec = self.catalog.category(rel.b)
                if "surface" not in spec.placement or category not in spec.rests_on:
                    continue
                if self.cooc.room_prior(rel.b, self.room.name) <= 0.0:
                    continue
                self._stack_drawn.add((i, rel.b))
                for _ in range(self.cfg.max_per_receptacle):
                    if self.rng.random() >= rel.p or not self._allowed_stacked(rel.b):
                        break
                    if self.place_on(rel.b, i, self._new_group()) is None:
                        break

    def _allowed_stacked(self, name: str) -> bool:
        return not (name in self.cfg.one_per_room and self.count(name))

    def place_clutter(self) -> None:
        """Small floor objects by room prior, anywhere, without clearances (only doors and
        reachability are kept): the clutter that narrows passages in scanned homes."""
        lim = self.cfg.clutter_max_size_m
        small = frozenset(
            name
            for name, spec in self.catalog.categories.items()
            if "floor" in spec.placement
            and not spec.walkable
            and spec.size_for("floor").width[0] <= lim
            and spec.size_for("floor").depth[0] <= lim
        )
        exclude = frozenset(self.catalog.categories) - small | self._group_anchors() | {"door"}
        names, weights = self._weights("floor", exclude=exclude)
        n = self._stochastic_round(self.geom.area * self.cfg.clutter_per_m2)
        for _ in range(n):
            name = self._draw(names, weights)
            if name is None:
                return
            spec = self.catalog.category(name)
            w, h, d = self._size(spec, "floor")
            w, d = min(w, lim), min(d, lim)
            m = self.cfg.placement_candidates
            wc, we = self.sites.wall(w, d, m // 2)
            mc = self.sites.middle(m - len(wc))
            cands = np.concatenate([wc, mc])
            edges = np.concatenate([we, np.full(len(mc), -1, dtype=np.int64)])
            order = self.rng.permutation(len(cands))
            self.try_floor(name, (w, h, d), cands[order], self._new_group(), "none", edges[order])

    # ------------------------------------------------------------------ reachability

    def prune_unreachable(self) -> None:
        """Drop objects the agent cannot get within ``reach_distance_m`` of (and whatever
        stands on them)."""
        if not self.placed:
            return
        rects = np.asarray([self._anchor_rect(i) for i in range(len(self.placed))])
        dist = self.raster.distances(self._obstacles(), rects)
        doomed = {i for i in range(len(self.placed)) if dist[i] > self.cfg.reach_distance_m}
        changed = True
        while changed:
            changed = False
            for i, p in enumerate(self.placed):
                if i not in doomed and p.support is not None and p.support in doomed:
                    doomed.add(i)
                    changed = True
        if not doomed:
            return
        keep = [i for i in range(len(self.placed)) if i not in doomed]
        remap = {old: new for new, old in enumerate(keep)}
        out: list[Placed] = []
        for old in keep:
            p = self.placed[old]
            if p.support is not None:
                p.support = remap[p.support]
            out.append(p)
        self.placed = out

    def _anchor_rect(self, i: int) -> Rect:
        return self.placed[i].footprint


def _any_overlap3(a: FloatArray, b: FloatArray) -> NDArray[np.bool_]:
    """``(N,)`` whether 3D boxes ``a`` ``(x0, y0, z0, x1, y1, z1)`` overlap any of ``b``."""
    ov = np.ones((len(a), len(b)), dtype=bool)
    for lo, hi in ((0, 3), (1, 4), (2, 5)):
        ov &= (
            np.minimum(a[:, None, hi], b[None, :, hi]) - np.maximum(a[:, None, lo], b[None, :, lo])
        ) > 1e-6
    return np.asarray(ov.any(axis=1))


def furnish_room(f: RoomFurnisher) -> list[Placed]:
    """Groups (by their room-type probability), then objects by priors: floor, windows,
    wall, stacked on receptacles, clutter; finally the reachability pruning."""
    furnish_groups(f)
    furnish_rest(f)
    f.prune_unreachable()
    return f.placed


def furnish_groups(f: RoomFurnisher) -> None:
    """The first stage of :func:`furnish_room`: the room type's groups."""
    for name, prob in f.room.groups.items():
        if f.rng.random() < prob:
            f.place_group(f.catalog.group(name))


def furnish_rest(f: RoomFurnisher) -> None:
    """The second stage of :func:`furnish_room`: floor objects by priors, windows, wall
    objects, objects stacked on receptacles, clutter."""
    f.place_free_floor()
    f.place_windows()
    f.place_free_wall()
    f.place_receptacle_objects()
    f.place_clutter()
