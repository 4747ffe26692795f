"""Companions: the positive side of the context-strength axis (see
:mod:`sernav.sim.generator.context`). The default world (and every level below it) never
calls this module.

Above the default level (``s > 1``, ``e = s - 1``) the world is arranged so that context is
both more frequent near goals and seen *before* them, as in a house where the bathroom's
sink or the bedroom's wardrobe shows through the door while the toilet or the bed is still
behind the wall. The goal instances are those of the dataset's target categories.

- **Goals behind the door's wall** (:class:`ContextSiteOrder`): a goal category's floor
  sites (a group anchor's: bed, sofa, toilet, ...) are tried first where they stand near a
  door of the room against its wall (:func:`behind_door_wall`) and out of sight from
  beyond the room's doors (:func:`seen_through_doors`).
- **Unrelated objects away from goals** (the same order): any other category's floor
  sites farther than ``KEEP_AWAY_M`` from the room's goal instances it is a weak partner
  of (table strength below ``WEAK_PARTNER``), and then off the floor by the doors, are
  tried first. Both orders apply to each placement with probability
  :func:`~sernav.sim.generator.context.arrangement_share` (``min(1, e / 2)``).
- **Companions in the room** (:func:`place_companions`): each goal instance gets about
  ``e * COMPANIONS_PER_STRENGTH`` floor objects, centres within ``COMPANION_RADIUS_M`` of
  its centre, against a wall or free-standing, in view from beyond the doors first, then
  nearest a door.
- **Companions at the threshold** (:func:`place_threshold_companions`): for each door of
  the goal's room up to ``COMPANION_RADIUS_M + THRESHOLD_SLACK_M`` from the goal, about
  ``e * THRESHOLD_PER_STRENGTH`` more in the room on the other side, centres still within
  ``COMPANION_RADIUS_M`` of the goal's: furniture against the door's wall on the goal's
  side of the opening (or free-standing just in front of it), a picture or mirror hung
  beside the door, or a rug before it (:func:`threshold_weights`; what hangs may belong to
  the goal's room, what stands must belong to the room it stands in). From the
  neighbouring room they are in view while the goal is hidden by the wall.

Companions on the floor are furniture (at least ``FURNITURE_MIN_M`` in their largest
dimension, so seen across a room), drawn with weight ``strength(goal, c) ** (2 s)`` from the
scaled table: the more the world follows the table, the more a companion is one of the
goal's strongest partners. The house generator furnishes the rooms most likely to hold
goals first, each with its groups (the goals come with them), its companions and its
threshold companions in the neighbouring rooms, so that those find floor by the doors
before the neighbours' own groups take it; then the rest of every room
(:func:`sernav.sim.generator.house_gen.furnish_house`). Corridors give way to rooms in the
room program (:func:`sernav.sim.generator.program.make_program`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Final

import numpy as np
from numpy.typing import NDArray

from sernav.sim.catalog import CategorySpec
from sernav.sim.generator.context import DEFAULT_CONTEXT_STRENGTH, arrangement_share
from sernav.sim.generator.furnish import Placed, RoomFurnisher
from sernav.sim.generator.roomgeom import DoorSide, facing_index

FloatArray = NDArray[np.float64]

#: Companions in the goal's room per goal instance per unit of strength above the default.
COMPANIONS_PER_STRENGTH: Final = 1.0
#: Companions beyond each near door per goal instance per unit of strength above the default.
THRESHOLD_PER_STRENGTH: Final = 1.0
#: Other objects are a goal's weak partners below this table strength ...
WEAK_PARTNER: Final = 0.25
#: ... and keep this far from it where they can (m): the kernel's R.
KEEP_AWAY_M: Final = 2.3
#: Other objects keep their centres this far from the doors where they can (m), leaving the
#: floor beside the doors to threshold companions.
DOOR_KEEP_CLEAR_M: Final = 2.0
#: Companions stand within this of the goal's centre (m): the kernel's R (2.3 m) less a margin.
COMPANION_RADIUS_M: Final = 2.0
#: Companions are furniture: at least this in their largest mean floor dimension (m).
FURNITURE_MIN_M: Final = 0.5
#: Doors up to this much farther than COMPANION_RADIUS_M from a goal get threshold
#: companions (those that still stand within COMPANION_RADIUS_M of it, through the wall).
THRESHOLD_SLACK_M: Final = 1.0
_COMPANION_CANDIDATES = 256
_WALL_TRIALS = 16


#: Where a goal is looked at from beyond a door, to keep it out of sight: distances (m) in
#: front of the door in the neighbouring room ...
_EYE_DEPTHS_M: Final = (0.75, 1.5, 2.5, 4.0)
#: ... and offsets (m) along the door's wall.
_EYE_OFFSETS_M: Final = (-2.0, -1.0, 0.0, 1.0, 2.0)
#: A goal site in view from every eye beyond a door is tried as if this much (m) farther
#: from the door than one out of sight from all of them (in proportion between).
SEEN_THROUGH_DOOR_M: Final = 5.0


def seen_through_doors(
    points: FloatArray,
    doors: Sequence[tuple[tuple[float, float], float, tuple[int, int]]],
) -> FloatArray:
    """The share of eyes in front of the room's ``doors`` (``(centre, width, inward normal)``
    each; ``_EYE_DEPTHS_M`` x ``_EYE_OFFSETS_M`` per door, in the neighbouring room) from
    which each plan point of the room is in view: the straight line from the eye to the
    point passes through the door's opening. The room's other walls and furniture are
    ignored, as in the context statistics' sight test (:mod:`sernav.sim.context_stats`)."""
    seen = np.zeros(points.shape[0], dtype=np.float64)
    if not doors:
        return seen
    for centre, width, normal in doors:
        c = np.asarray(centre, dtype=np.float64)
        n = np.asarray(normal, dtype=np.float64)
        t = np.array([-n[1], n[0]])
        depth = (points - c) @ n  # > 0: inside the room
        lateral = (points - c) @ t
        for back in _EYE_DEPTHS_M:
            for off in _EYE_OFFSETS_M:
                # The line from the eye (depth -back, lateral off) to the point meets the
                # door's wall (depth 0) at fraction back / (back + depth) of the way.
                lam = back / (back + np.maximum(depth, 1e-9))
                cross = off + lam * (lateral - off)
                seen += (depth > 0.0) & (np.abs(cross) < 0.5 * width)
    return seen / (len(doors) * len(_EYE_DEPTHS_M) * len(_EYE_OFFSETS_M))


#: How much a metre of depth behind a door's wall counts against a metre along it.
DEPTH_WEIGHT: Final = 2.0


def behind_door_wall(
    points: FloatArray,
    doors: Sequence[tuple[tuple[float, float], float, tuple[int, int]]],
) -> FloatArray:
    """How far each plan point of a room stands from the nearest of its ``doors``, as
    ``DEPTH_WEIGHT`` x depth into the room + distance along the door's wall: small for a
    point against the door's wall beside the opening, where the wall alone separates it
    from what stands at the threshold on the other side."""
    best = np.full(points.shape[0], np.inf)
    for centre, _width, normal in doors:
        c = np.asarray(centre, dtype=np.float64)
        n = np.asarray(normal, dtype=np.float64)
        t = np.array([-n[1], n[0]])
        key = DEPTH_WEIGHT * np.abs((points - c) @ n) + np.abs((points - c) @ t)
        best = np.minimum(best, key)
    return best


class ContextSiteOrder:
    """The :attr:`RoomFurnisher.site_order` of a world above the default level: a goal
    category's floor sites against the wall of a door of the room and least in view from
    beyond its doors first (:func:`behind_door_wall` plus ``SEEN_THROUGH_DOOR_M`` times
    :func:`seen_through_doors`), so the goal stands behind the door's wall while what
    stands at the threshold is seen; any
    other category's sites away (farther than ``KEEP_AWAY_M``) from the room's goal
    instances it is a weak partner of (table strength below ``WEAK_PARTNER``) first, and
    off the floor by the doors (``DOOR_KEEP_CLEAR_M``), which threshold companions need;
    each with probability :func:`~sernav.sim.generator.context.arrangement_share` per
    placement (a draw from the room's generator)."""

    def __init__(self, strength: float, goal_categories: frozenset[str]) -> None:
        self.goals = goal_categories
        self.probability = arrangement_share(strength)

    def __call__(
        self, f: RoomFurnisher, category: str
    ) -> Callable[[FloatArray], NDArray[np.int64]]:
        if category in self.goals:
            points = np.array([ds.door.center for ds in f.geom.doors], dtype=np.float64)
            points = points.reshape(-1, 2)
        else:
            points = np.array(
                [
                    (p.cx, p.cz)
                    for p in f.placed
                    if p.category in self.goals
                    and f.cooc.strength(p.category, category) < WEAK_PARTNER
                ],
                dtype=np.float64,
            ).reshape(-1, 2)
        goal = category in self.goals
        door_xy = np.array([ds.door.center for ds in f.geom.doors], dtype=np.float64)
        door_xy = door_xy.reshape(-1, 2)
        if (goal and points.shape[0] == 0) or float(f.rng.random()) >= self.probability:
            return lambda c: np.arange(len(c))
        doors = [
            (ds.door.center, ds.door.width, f.geom.edges[ds.edge].normal) for ds in f.geom.doors
        ]

        def order(cands: FloatArray) -> NDArray[np.int64]:
            if len(cands) == 0:
                return np.arange(0)
            if not goal:
                # Away from the goals it is a weak partner of first, then off the floor by
                # the doors, which the threshold companions of a neighbouring goal need.
                key = np.zeros(len(cands))
                if points.shape[0]:
                    d = np.linalg.norm(cands[:, None, :2] - points[None, :, :], axis=2)
                    key += (d.min(axis=1) <= KEEP_AWAY_M).astype(np.float64)
                if door_xy.shape[0]:
                    dd = np.linalg.norm(cands[:, None, :2] - door_xy[None, :, :], axis=2)
                    key += 0.5 * (dd.min(axis=1) <= DOOR_KEEP_CLEAR_M)
                return np.argsort(key, kind="stable")
            seen = seen_through_doors(cands[:, :2], doors)
            behind = behind_door_wall(cands[:, :2], doors)
            return np.argsort(behind + SEEN_THROUGH_DOOR_M * seen, kind="stable")

        return order


def companion_count(f: RoomFurnisher, strength: float, per_strength: float) -> int:
    """``(s - 1) * per_strength`` rounded stochastically (from the room's generator)."""
    extra = max(0.0, strength - DEFAULT_CONTEXT_STRENGTH)
    return int(np.floor(extra * per_strength + float(f.rng.random())))


def place_companions(f: RoomFurnisher, strength: float, goal_categories: frozenset[str]) -> None:
    """Above the default level: companions of every goal instance of the room (see the
    module docstring); a companion that finds no valid spot is dropped. Run before the
    room's reachability pruning; draws from the room's generator, so only worlds above the
    default call it."""
    if strength <= DEFAULT_CONTEXT_STRENGTH:
        return
    goals = [p for p in list(f.placed) if p.category in goal_categories]
    doors = np.array([ds.door.center for ds in f.geom.doors], dtype=np.float64).reshape(-1, 2)
    door_sides = [
        (ds.door.center, ds.door.width, f.geom.edges[ds.edge].normal) for ds in f.geom.doors
    ]
    for goal in goals:
        names, weights = companion_weights(f, goal.category, f.room.name, strength)
        if not names:
            continue
        for _ in range(companion_count(f, strength, COMPANIONS_PER_STRENGTH)):
            name = names[int(f.rng.choice(len(names), p=weights))]
            spec = f.catalog.category(name)
            size = f._size(spec, "floor")
            # Against a wall (the room's wall sites) or free-standing, centre within
            # COMPANION_RADIUS_M of the goal's; overlaps are try_floor's to reject.
            wall, _ = f.sites.wall(size[0], size[2], _COMPANION_CANDIDATES)
            lo = 0.5 * min(goal.width, goal.depth) + 0.5 * min(size[0], size[2])
            angle = f.rng.uniform(0.0, 2.0 * np.pi, _COMPANION_CANDIDATES)
            radius = f.rng.uniform(lo, COMPANION_RADIUS_M, _COMPANION_CANDIDATES)
            free = np.column_stack(
                [
                    goal.cx + radius * np.cos(angle),
                    goal.cz + radius * np.sin(angle),
                    f.rng.integers(0, 4, _COMPANION_CANDIDATES).astype(np.float64),
                ]
            )
            cands = np.concatenate([wall, free]) if spec.anchor != "middle" else free
            modes = np.array(["front"] * len(wall) + ["around"] * len(free))[-len(cands) :]
            within = np.hypot(cands[:, 0] - goal.cx, cands[:, 1] - goal.cz) <= COMPANION_RADIUS_M
            cands, modes = cands[within], modes[within]
            if doors.shape[0] and len(cands):
                # In view from beyond the doors first (the goal itself keeps out of it),
                # then nearest a door.
                near = np.linalg.norm(cands[:, None, :2] - doors[None, :, :], axis=2).min(axis=1)
                seen = seen_through_doors(cands[:, :2], door_sides)
                order = np.lexsort((near, -np.round(seen, 1)))
                cands, modes = cands[order], modes[order]
            f.try_floor(name, size, cands, f._new_group(), [str(m) for m in modes])


def place_threshold_companions(
    furnishers: Sequence[RoomFurnisher],
    f: RoomFurnisher,
    strength: float,
    goal_categories: frozenset[str],
) -> None:
    """Above the default level: the companions beyond the doors near each goal instance of
    room ``f`` (see the module docstring), placed with the neighbouring room's furnisher.
    Called right after ``f``'s own groups and companions, before the neighbours' groups
    take the floor by their doors."""
    if strength <= DEFAULT_CONTEXT_STRENGTH:
        return
    by_room = {g.geom.room_id: i for i, g in enumerate(furnishers)}
    goals: list[Placed] = [p for p in list(f.placed) if p.category in goal_categories]
    for goal in goals:
        for ds in f.geom.doors:
            dx, dz = ds.door.center
            if np.hypot(goal.cx - dx, goal.cz - dz) > COMPANION_RADIUS_M + THRESHOLD_SLACK_M:
                continue
            other_id = next(r for r in ds.door.rooms if r != f.geom.room_id)
            if other_id not in by_room:
                continue
            _threshold(furnishers[by_room[other_id]], goal, ds.door.id, strength, f.room.name)


def _threshold(
    g: RoomFurnisher, goal: Placed, door_id: int, strength: float, goal_room: str
) -> None:
    """Companions of ``goal`` (in room type ``goal_room``) in room ``g`` beside door
    ``door_id``."""
    side = next((ds for ds in g.geom.doors if ds.door.id == door_id), None)
    if side is None:
        return
    names, kinds, weights = threshold_weights(g, goal.category, g.room.name, strength, goal_room)
    if not names:
        return
    edge = g.geom.edges[side.edge]
    normal = np.asarray(edge.normal, dtype=np.float64)  # into room g
    tangent = np.array([1.0, 0.0]) if edge.axis == 0 else np.array([0.0, 1.0])
    door = np.asarray(side.door.center, dtype=np.float64)
    spread = COMPANION_RADIUS_M + THRESHOLD_SLACK_M
    for _ in range(companion_count(g, strength, THRESHOLD_PER_STRENGTH)):
        pick = int(g.rng.choice(len(names), p=weights))
        name = names[pick]
        if kinds[pick] == "wall":
            _hang_beside_door(g, goal, side, name)
            continue
        size = g._size(g.catalog.category(name), "floor")
        half_w, half_d = 0.5 * size[0], 0.5 * size[2]
        n = _COMPANION_CANDIDATES
        # Against the door's wall beside the opening, facing into the room, on the goal's
        # side of the opening (where the wall between them is thinnest) ...
        edge_lo = 0.5 * side.door.width + half_w
        beside = float((np.array([goal.cx, goal.cz]) - door) @ tangent)
        lateral = beside + g.rng.uniform(-COMPANION_RADIUS_M, COMPANION_RADIUS_M, n)
        lateral = np.where(np.abs(lateral) < edge_lo, np.copysign(edge_lo, lateral), lateral)
        back = g.cfg.wall_padding_m + half_d + g.rng.uniform(0.0, 0.6, n)
        wall_xy = door[None, :] + lateral[:, None] * tangent + back[:, None] * normal
        wall_k = np.full(n, float(facing_index(edge.normal)))
        # ... or free-standing in front of it.
        ahead = g.rng.uniform(0.5, COMPANION_RADIUS_M, n)
        across = g.rng.uniform(-spread, spread, n)
        free_xy = door[None, :] + ahead[:, None] * normal + across[:, None] * tangent
        free_k = g.rng.integers(0, 4, n).astype(np.float64)
        xy = np.concatenate([wall_xy, free_xy])
        k = np.concatenate([wall_k, free_k])
        modes = ["front"] * n + ["around"] * n
        ok = np.flatnonzero(np.hypot(xy[:, 0] - goal.cx, xy[:, 1] - goal.cz) <= COMPANION_RADIUS_M)
        # Against the wall before free-standing (those block the way in least), each
        # nearest the door first.
        free_first = (ok >= n).astype(np.float64)
        ok = ok[np.lexsort((np.hypot(*(xy[ok] - door).T), free_first))]
        cands = np.column_stack([xy[ok], k[ok]])
        g.try_floor(name, size, cands, g._new_group(), [modes[j] for j in ok])


def _hang_beside_door(g: RoomFurnisher, goal: Placed, side: DoorSide, name: str) -> bool:
    """Hang ``name`` on the wall of door ``side`` in room ``g``, beside the opening on
    the goal's side, its centre within ``COMPANION_RADIUS_M`` of the goal's."""
    edge = g.geom.edges[side.edge]
    width = g._size(g.catalog.category(name), "wall")[0]
    lo, hi = side.opening
    goal_along = goal.cx if edge.axis == 0 else goal.cz
    offsets = g.rng.uniform(0.05, COMPANION_RADIUS_M, _WALL_TRIALS) + 0.5 * width
    sides = np.where(goal_along >= side.along, 1.0, -1.0)
    along = np.where(sides > 0, hi + offsets, lo - offsets)
    for a in along[np.argsort(offsets, kind="stable")]:
        x, z = edge.point(float(a))
        if np.hypot(x - goal.cx, z - goal.cz) > COMPANION_RADIUS_M:
            continue
        if g.place_wall(name, g._new_group(), edge=side.edge, along=float(a)) is not None:
            return True
    return False


def _is_furniture(spec: CategorySpec) -> bool:
    """At least ``FURNITURE_MIN_M`` in its largest mean floor dimension: seen across a room."""
    size = spec.size_for("floor")
    mean = [0.5 * (lo + hi) for lo, hi in (size.width, size.height, size.depth)]
    return max(mean) >= FURNITURE_MIN_M


def threshold_weights(
    f: RoomFurnisher, goal: str, room_type: str, strength: float, goal_room: str
) -> tuple[list[str], list[str], FloatArray]:
    """What may stand at a goal's threshold in a room of ``room_type``: the companions of
    :func:`companion_weights` (kind ``floor``), and the categories hung on walls only
    (``wall``: a picture, a mirror beside the door) and walkable floor categories
    (``walkable``: a rug before it), which a corridor too narrow for furniture still
    holds; names, kinds and weights ``strength(goal, c) ** (2 s)``."""
    names, weights = companion_weights(f, goal, room_type, strength, normalise=False)
    kinds = ["floor"] * len(names)
    for name, spec in f.catalog.categories.items():
        if name == goal or name == "door":
            continue
        # What hangs beside the door may belong to the goal's room (a mirror outside
        # the bathroom); what stands on the floor must belong to the room it stands in.
        here = f.cooc.room_prior(name, room_type) > 0.0
        if not here and not ("wall" in spec.placement and f.cooc.room_prior(name, goal_room) > 0.0):
            continue
        if "wall" in spec.placement and "floor" not in spec.placement:
            kind = "wall"
        elif spec.walkable and "floor" in spec.placement:
            kind = "walkable"
        else:
            continue
        w = f.cooc.strength(goal, name) ** (2.0 * strength)
        if w > 0.0:
            names.append(name)
            kinds.append(kind)
            weights = np.append(weights, w)
    total = float(np.sum(weights))
    return names, kinds, np.asarray(weights, dtype=np.float64) / (total if total > 0 else 1.0)


def companion_weights(
    f: RoomFurnisher, goal: str, room_type: str, strength: float, *, normalise: bool = True
) -> tuple[list[str], FloatArray]:
    """Floor categories placeable in a room of ``room_type``, weighted by
    ``strength(goal, c) ** (2 s)``."""
    names: list[str] = []
    weights: list[float] = []
    for name, spec in f.catalog.categories.items():
        if name == goal or "floor" not in spec.placement or spec.walkable or name == "door":
            continue
        if f.cooc.room_prior(name, room_type) <= 0.0 or not _is_furniture(spec):
            continue
        w = f.cooc.strength(goal, name) ** (2.0 * strength)
        if w > 0.0:
            names.append(name)
            weights.append(w)
    total = float(sum(weights)) if normalise else 1.0
    return names, np.asarray(weights, dtype=np.float64) / (total if total > 0 else 1.0)


__all__ = [
    "COMPANIONS_PER_STRENGTH",
    "COMPANION_RADIUS_M",
    "THRESHOLD_PER_STRENGTH",
    "ContextSiteOrder",
    "companion_weights",
    "place_companions",
    "place_threshold_companions",
    "seen_through_doors",
]
