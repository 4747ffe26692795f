"""The room program: how many rooms of which types, with target floor areas."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sernav.sim.catalog import Catalog
from sernav.sim.generator.config import HouseGenConfig
from sernav.sim.generator.context import arrangement_share

#: The catalog zone of corridors (hallways), which give way above the default context level.
CORRIDOR_ZONE = "circulation"


@dataclass(frozen=True)
class RoomRequest:
    room_type: str
    zone: str
    target_area_m2: float


@dataclass(frozen=True)
class RoomProgram:
    total_area_m2: float
    rooms: tuple[RoomRequest, ...]


def make_program(config: HouseGenConfig, catalog: Catalog, rng: np.random.Generator) -> RoomProgram:
    """Draw a room program: room count, house area, room types and their target areas.

    The area grows with the room count (``area_per_room_m2``) and is clipped to
    ``area_range_m2``; room targets are drawn from each type's typical area and rescaled so
    they sum to the house area.
    """
    prog = config.program
    lo, hi = config.room_count_range
    n_rooms = int(rng.integers(lo, hi + 1))
    per_room = float(rng.uniform(*prog.area_per_room_m2))
    area = float(np.clip(n_rooms * per_room, *config.area_range_m2))

    types = list(prog.required_rooms)
    counts: dict[str, int] = {}
    for t in types:
        counts[t] = counts.get(t, 0) + 1
    pool = {t: o.weight for t, o in prog.optional_rooms.items()}
    # Above the default the world shows context before the goal, and a corridor holds
    # almost none (the table gives hallways few partners), so corridors give way to rooms
    # as the arrangement grows; at the default and below the weights are untouched.
    keep = 1.0 - arrangement_share(config.context_strength)
    if keep < 1.0:
        corridors = {t for t in pool if catalog.room_type(t).zone == CORRIDOR_ZONE}
        pool = {t: w * keep if t in corridors else w for t, w in pool.items()}
        pool = {t: w for t, w in pool.items() if w > 0.0}
    while len(types) < n_rooms:
        names = [t for t in pool if counts.get(t, 0) < prog.optional_rooms[t].max_count]
        if not names:
            break
        weights = np.array([pool[t] for t in names], dtype=np.float64)
        pick = names[int(rng.choice(len(names), p=weights / weights.sum()))]
        types.append(pick)
        counts[pick] = counts.get(pick, 0) + 1

    raw = np.array([rng.uniform(*catalog.room_type(t).area_m2) for t in types], dtype=np.float64)
    targets = raw * (area / raw.sum())
    rooms = tuple(
        RoomRequest(room_type=t, zone=catalog.room_type(t).zone, target_area_m2=float(a))
        for t, a in zip(types, targets, strict=True)
    )
    return RoomProgram(total_area_m2=area, rooms=rooms)
