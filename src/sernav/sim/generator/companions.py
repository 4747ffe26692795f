"""Companions: the positive side of the context-strength axis (see
:mod:`sernav.sim.generator.context`). The default world (and every level below it) never
calls this module.

Above the default level (``s > 1``, ``e = s - 1``) the world is arranged so that context is
both more frequent near goals and seen *before* them, as in a house where the bathroom's
sink or the bedroom's wardrobe shows through the door while the toilet or the bed is still
behind the wall. The goal instances are those of the dataset's target categories.

- **Goals by the door** (:class:`ContextSiteOrder`): a goal category's floor sites (a
  group anchor's: bed, sofa, toilet, ...) are tried nearest a door of its room first.
- **Unrelated objects away from goals** (the same order): any other category's floor
  sites farther than ``KEEP_AWAY_M`` from the room's goal instances it is a weak partner
  of (table strength below ``WEAK_PARTNER``) are tried first. Both orders apply to each
  placement with probability ``min(1, e / DOOR_FIRST_FULL_AT)``.
- **Companions in the room** (:func:`place_companions`): each goal instance gets about
  ``e * COMPANIONS_PER_STRENGTH`` floor objects, centres within ``COMPANION_RADIUS_M`` of
  its centre, against a wall or free-standing, nearest a door of the room first.
- **Companions at the threshold** (:func:`place_threshold_companions`): for each door of
  the goal's room up to ``COMPANION_RADIUS_M + THRESHOLD_SLACK_M`` from the goal, about
  ``e * THRESHOLD_PER_STRENGTH`` more stand in the room on the other side, against the
  door's wall beside the opening or just in front of it, centres still within
  ``COMPANION_RADIUS_M`` of the goal's: from the neighbouring room they are in view while
  the goal is hidden by the wall.

Companions are furniture (at least ``FURNITURE_MIN_M`` in their largest dimension, so seen
across a room) of the categories the room they stand in may hold, drawn with weight
``strength(goal, c) ** (2 s)`` from the scaled table: the more the world follows the table,
the more a companion is one of the goal's strongest partners. The house generator places
every room's groups first (the goals come with them), then the companions while the floor
is still free, then the rest of every room (:func:`sernav.sim.generator.house_gen.furnish_house`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Final

import numpy as np
from numpy.typing import NDArray

from sernav.sim.catalog import CategorySpec
from sernav.sim.generator.context import DEFAULT_CONTEXT_STRENGTH
from sernav.sim.generator.furnish import Placed, RoomFurnisher
from sernav.sim.generator.roomgeom import facing_index

FloatArray = NDArray[np.float64]

#: Companions in the goal's room per goal instance per unit of strength above the default.
COMPANIONS_PER_STRENGTH: Final = 1.0
#: Companions beyond each near door per goal instance per unit of strength above the default.
THRESHOLD_PER_STRENGTH: Final = 1.0
#: Strength above the default at which every goal placement tries sites by the door first.
DOOR_FIRST_FULL_AT: Final = 2.0
#: Other objects are a goal's weak partners below this table strength ...
WEAK_PARTNER: Final = 0.25
#: ... and keep this far from it where they can (m): the kernel's R.
KEEP_AWAY_M: Final = 2.3
#: Companions stand within this of the goal's centre (m): the kernel's R (2.3 m) less a margin.
COMPANION_RADIUS_M: Final = 2.0
#: Companions are furniture: at least this in their largest mean floor dimension (m).
FURNITURE_MIN_M: Final = 0.5
#: Doors up to this much farther than COMPANION_RADIUS_M from a goal get threshold
#: companions (those that still stand within COMPANION_RADIUS_M of it, through the wall).
THRESHOLD_SLACK_M: Final = 1.0
_COMPANION_CANDIDATES = 256


def door_first_probability(strength: float) -> float:
    """The probability that a goal's floor placement tries sites by the door first."""
    return float(np.clip((strength - DEFAULT_CONTEXT_STRENGTH) / DOOR_FIRST_FULL_AT, 0.0, 1.0))


class ContextSiteOrder:
    """The :attr:`RoomFurnisher.site_order` of a world above the default level: a goal
    category's floor sites nearest a door of the room first, any other category's sites
    away (farther than ``KEEP_AWAY_M``) from the room's goal instances it is a weak partner
    of (table strength below ``WEAK_PARTNER``) first; each with probability
    :func:`door_first_probability` per placement (a draw from the room's generator)."""

    def __init__(self, strength: float, goal_categories: frozenset[str]) -> None:
        self.goals = goal_categories
        self.probability = door_first_probability(strength)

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
        if points.shape[0] == 0 or float(f.rng.random()) >= self.probability:
            return lambda c: np.arange(len(c))
        goal = category in self.goals

        def order(cands: FloatArray) -> NDArray[np.int64]:
            if len(cands) == 0:
                return np.arange(0)
            d = np.linalg.norm(cands[:, None, :2] - points[None, :, :], axis=2).min(axis=1)
            key = d if goal else (d <= KEEP_AWAY_M).astype(np.float64)
            return np.argsort(key, kind="stable")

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
            if doors.shape[0] and len(cands):  # on the way in: nearest a door first
                near = np.linalg.norm(cands[:, None, :2] - doors[None, :, :], axis=2).min(axis=1)
                order = np.argsort(near, kind="stable")
                cands, modes = cands[order], modes[order]
            f.try_floor(name, size, cands, f._new_group(), [str(m) for m in modes])


def place_threshold_companions(
    furnishers: Sequence[RoomFurnisher], strength: float, goal_categories: frozenset[str]
) -> None:
    """Above the default level, after every room is furnished: companions beyond the doors
    near each goal instance (see the module docstring), placed with the neighbouring
    room's furnisher."""
    if strength <= DEFAULT_CONTEXT_STRENGTH:
        return
    by_room = {f.geom.room_id: i for i, f in enumerate(furnishers)}
    for f in furnishers:
        goals: list[Placed] = [p for p in list(f.placed) if p.category in goal_categories]
        for goal in goals:
            for ds in f.geom.doors:
                dx, dz = ds.door.center
                if np.hypot(goal.cx - dx, goal.cz - dz) > COMPANION_RADIUS_M + THRESHOLD_SLACK_M:
                    continue
                other_id = next(r for r in ds.door.rooms if r != f.geom.room_id)
                if other_id not in by_room:
                    continue
                _threshold(furnishers[by_room[other_id]], goal, ds.door.id, strength)


def _threshold(g: RoomFurnisher, goal: Placed, door_id: int, strength: float) -> None:
    """Companions of ``goal`` (in another room) in room ``g`` beside door ``door_id``."""
    side = next((ds for ds in g.geom.doors if ds.door.id == door_id), None)
    if side is None:
        return
    names, weights = companion_weights(g, goal.category, g.room.name, strength)
    if not names:
        return
    edge = g.geom.edges[side.edge]
    normal = np.asarray(edge.normal, dtype=np.float64)  # into room g
    tangent = np.array([1.0, 0.0]) if edge.axis == 0 else np.array([0.0, 1.0])
    door = np.asarray(side.door.center, dtype=np.float64)
    spread = COMPANION_RADIUS_M + THRESHOLD_SLACK_M
    for _ in range(companion_count(g, strength, THRESHOLD_PER_STRENGTH)):
        name = names[int(g.rng.choice(len(names), p=weights))]
        size = g._size(g.catalog.category(name), "floor")
        half_w, half_d = 0.5 * size[0], 0.5 * size[2]
        n = _COMPANION_CANDIDATES
        # Against the door's wall beside the opening, facing into the room ...
        lateral = g.rng.uniform(0.5 * side.door.width + half_w, spread, n)
        lateral *= np.where(g.rng.random(n) < 0.5, -1.0, 1.0)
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
        ok = ok[np.argsort(np.hypot(*(xy[ok] - door).T), kind="stable")]  # nearest the door
        cands = np.column_stack([xy[ok], k[ok]])
        g.try_floor(name, size, cands, g._new_group(), [modes[j] for j in ok])


def _is_furniture(spec: CategorySpec) -> bool:
    """At least ``FURNITURE_MIN_M`` in its largest mean floor dimension: seen across a room."""
    size = spec.size_for("floor")
    mean = [0.5 * (lo + hi) for lo, hi in (size.width, size.height, size.depth)]
    return max(mean) >= FURNITURE_MIN_M


def companion_weights(
    f: RoomFurnisher, goal: str, room_type: str, strength: float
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
    total = float(sum(weights))
    return names, np.asarray(weights, dtype=np.float64) / (total if total > 0 else 1.0)


__all__ = [
    "COMPANIONS_PER_STRENGTH",
    "COMPANION_RADIUS_M",
    "DOOR_FIRST_FULL_AT",
    "THRESHOLD_PER_STRENGTH",
    "ContextSiteOrder",
    "companion_weights",
    "door_first_probability",
    "place_companions",
    "place_threshold_companions",
]
