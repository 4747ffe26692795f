"""The final reachability guarantee on the whole house's navmesh.

The per-room raster in :mod:`sernav.sim.generator.roomgeom` keeps each room's doors
connected while furnishing, but it sees one room at a time on its own raster. This check
runs the simulator's own :class:`~sernav.sim.navmesh.NavGrid` on the finished house: every
room must have navigable floor in the house's main component, and no navigable region larger
than ``max_stranded_m2`` may be cut off from it. Where that fails, the furniture closing the
region off is removed, the latest placed first, until the house passes.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from numpy.typing import NDArray

from sernav.sim.catalog import Catalog
from sernav.sim.generator.config import FurnitureConfig
from sernav.sim.generator.floorplan import GenerationError
from sernav.sim.house import House, SceneObject
from sernav.sim.navmesh import NavGrid, blocks_agent
from sernav.sim.scene import Scene

BoolGrid = NDArray[np.bool_]


def house_nav_grid(house: House, catalog: Catalog, config: FurnitureConfig) -> NavGrid:
    """The navmesh an agent of the configured size will use in ``house``."""
    return NavGrid.from_scene(
        Scene(house, catalog),
        agent_radius=config.agent_radius_m,
        agent_height=config.agent_height_m,
        resolution=config.raster_resolution_m,
    )


def stranded_regions(house: House, grid: NavGrid, max_stranded_m2: float) -> list[BoolGrid]:
    """Cell masks the agent cannot reach: rooms without navigable floor in the main
    component, and cut-off navigable regions larger than ``max_stranded_m2``."""
    labels, count = grid.components()
    if count == 0:
        return [grid.polygon_mask(np.asarray(r.polygon)) for r in house.rooms]
    sizes = np.bincount(labels.ravel(), minlength=count + 1)
    sizes[0] = 0
    main = int(np.argmax(sizes))
    cell_area = grid.spec.resolution**2
    out: list[BoolGrid] = []
    for room in house.rooms:
        mask = grid.polygon_mask(np.asarray(room.polygon))
        if not bool((labels[mask] == main).any()):
            out.append(mask)
    for k in range(1, count + 1):
        if k != main and sizes[k] * cell_area > max_stranded_m2:
            out.append(np.asarray(labels == k))
    return out


def _touching(grid: NavGrid, obj: SceneObject, region: BoolGrid, reach: float) -> tuple[bool, bool]:
    """Whether ``obj``'s footprint grown by ``reach`` touches ``region`` / the main part."""
    (x0, _, z0), (x1, _, z1) = obj.box.aabb()
    lo = grid.spec.to_cell(np.array([[x0 - reach, z0 - reach]]))[0]
    hi = grid.spec.to_cell(np.array([[x1 + reach, z1 + reach]]))[0] + 1
    h, w = grid.spec.shape
    si = slice(max(int(lo[0]), 0), min(int(hi[0]), h))
    sj = slice(max(int(lo[1]), 0), min(int(hi[1]), w))
    window_nav = grid.navigable[si, sj]
    window_region = region[si, sj]
    return bool(window_region.any()), bool((window_nav & ~window_region).any())


def _with_dependents(house: House, obj_id: int) -> set[int]:
    """``obj_id`` and every object standing on it, directly or not."""
    doomed = {obj_id}
    changed = True
    while changed:
        changed = False
        for o in house.objects:
            if o.id not in doomed and o.support_id is not None and o.support_id in doomed:
                doomed.add(o.id)
                changed = True
    return doomed


def ensure_reachable(house: House, catalog: Catalog, config: FurnitureConfig) -> House:
    """``house`` with the furniture removed that strands part of it from the agent.

    Raises :class:`GenerationError` when removing furniture cannot open a region (a room
    whose doors are missing or too narrow).
    """
    reach = config.agent_radius_m + 2.0 * config.raster_resolution_m
    removed = 0
    while True:
        grid = house_nav_grid(house, catalog, config)
        regions = stranded_regions(house, grid, config.max_stranded_m2)
        if not regions:
            return house
        region = regions[0]
        blockers = [
            o
            for o in house.objects
            if catalog.categories.get(o.category) is not None
            and not catalog.category(o.category).walkable
            and blocks_agent(o, config.agent_height_m)
        ]
        touching = [(o, _touching(grid, o, region, reach)) for o in blockers]
        bridging = [o for o, (inside, outside) in touching if inside and outside]
        nearby = bridging or [o for o, (inside, _) in touching if inside]
        if not nearby or removed >= config.max_repair_removals:
            area = float(region.sum()) * grid.spec.resolution**2
            raise GenerationError(
                f"house {house.id}: a region of {area:.1f} m^2 stays unreachable for an agent "
                f"of radius {config.agent_radius_m} m"
            )
        victim = max(o.id for o in nearby)
        doomed = _with_dependents(house, victim)
        removed += 1
        house = dataclasses.replace(
            house, objects=tuple(o for o in house.objects if o.id not in doomed)
        )
