"""Doors: a minimum spanning tree of the room adjacency graph, plus a few extra loops.

Edge costs come from the two rooms' zones (hallway to anything and public to public are
cheap, private to private is dear), so the tree prefers the connections real houses have:
rooms open off the hallway or the living area, a bathroom opens off a bedroom only when
nothing better touches it. Two rooms can be joined only where they share a straight wall run
long enough for a door and its jamb margins.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components, minimum_spanning_tree

from sernav.sim.generator.config import DoorConfig
from sernav.sim.generator.floorplan import FloorPlan, SharedWall
from sernav.sim.house import Door

#: Cost of a zone pair missing from ``DoorConfig.zone_costs``.
_UNLISTED_ZONE_COST = 5.0


def zone_cost(config: DoorConfig, zone_a: str, zone_b: str) -> float:
    key = "+".join(sorted((zone_a, zone_b)))
    return float(config.zone_costs.get(key, _UNLISTED_ZONE_COST))


def door_walls(plan: FloorPlan, config: DoorConfig) -> dict[tuple[int, int], list[SharedWall]]:
    """Shared wall runs long enough for the widest door, per room pair."""
    need = config.width_m[1] + 2.0 * config.corner_margin_m
    out: dict[tuple[int, int], list[SharedWall]] = {}
    for wall in plan.shared_walls():
        if wall.length >= need - 1e-9:
            out.setdefault(wall.rooms, []).append(wall)
    return out


def _cost_matrix(
    plan: FloorPlan, config: DoorConfig, pairs: list[tuple[int, int]], jitter: np.ndarray | None
) -> csr_matrix:
    n = plan.n_rooms
    rows = [a for a, _ in pairs]
    cols = [b for _, b in pairs]
    vals = np.array([zone_cost(config, plan.zones[a], plan.zones[b]) for a, b in pairs])
    if jitter is not None:
        vals = vals + jitter
    return csr_matrix((vals, (rows, cols)), shape=(n, n))


def tree_cost(plan: FloorPlan, config: DoorConfig) -> float | None:
    """Total zone cost of the cheapest door tree, ``None`` if some room cannot be joined."""
    pairs = sorted(door_walls(plan, config))
    if plan.n_rooms == 1:
        return 0.0
    if not pairs:
        return None
    m = _cost_matrix(plan, config, pairs, None)
    n_comp, _ = connected_components(m, directed=False)
    if n_comp != 1:
        return None
    return float(minimum_spanning_tree(m).sum())


def plan_doors(plan: FloorPlan, config: DoorConfig, rng: np.random.Generator) -> tuple[Door, ...]:
    """Doors along a (jittered) minimum spanning tree plus extra loops between public rooms."""
    walls = door_walls(plan, config)
    pairs = sorted(walls)
    chosen: list[tuple[int, int]] = []
    if plan.n_rooms > 1:
        jitter = rng.uniform(0.0, config.cost_jitter, size=len(pairs))
        tree = minimum_spanning_tree(_cost_matrix(plan, config, pairs, jitter)).tocoo()
        in_tree = {
            (min(int(a), int(b)), max(int(a), int(b)))
            for a, b in zip(tree.row, tree.col, strict=True)
        }
        for pair in pairs:
            if pair in in_tree or (
                zone_cost(config, plan.zones[pair[0]], plan.zones[pair[1]])
                <= config.extra_door_max_cost
                and rng.random() < config.extra_door_prob
            ):
                chosen.append(pair)
    doors: list[Door] = []
    for pair in chosen:
        options = walls[pair]
        lengths = np.array([w.length for w in options])
        wall = options[int(rng.choice(len(options), p=lengths / lengths.sum()))]
        doors.append(_door_on(wall, len(doors), config, rng))
    return tuple(doors)


def _door_on(wall: SharedWall, door_id: int, config: DoorConfig, rng: np.random.Generator) -> Door:
    width = round(float(rng.uniform(*config.width_m)), 3)
    lo = wall.lo + config.corner_margin_m + width / 2.0
    hi = wall.hi - config.corner_margin_m - width / 2.0
    along = round(float(rng.uniform(lo, hi)) if hi > lo else 0.5 * (lo + hi), 4)
    center = (wall.coord, along) if wall.axis == "z" else (along, wall.coord)
    return Door(id=door_id, rooms=wall.rooms, center=center, width=width, height=config.height_m)
