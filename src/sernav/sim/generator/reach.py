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
    """Cell masks the agent cannot reach: navigable regions larger than ``max_stranded_m2``
    cut off from the main component (largest first), then rooms without navigable floor in
    the main component."""
    labels, count = grid.components()
    if count == 0:
        return [grid.polygon_mask(np.asarray(r.polygon)) for r in house.rooms]
    sizes = np.bincount(labels.ravel(), minlength=count + 1)
    sizes[0] = 0
    main = int(np.argmax(sizes))
    cell_area = grid.spec.resolution**2
    out: list[BoolGrid] = []
    cut_off = [
        k for k in range(1, count + 1) if k != main and sizes[k] * cell_area > max_stranded_m2
    ]
    for k in sorted(cut_off, key=lambda k: (-int(sizes[k]), k)):
        out.append(np.asarray(labels == k))
    for room in house.rooms:
        mask = grid.polygon_mask(np.asarray(room.polygon))
        if not bool((labels[mask] == main).any()):
            out.append(mask)
    return out


def _unreachable_cells(regions: list[BoolGrid]) -> int:
    if not regions:
        return 0
    return int(np.logical_or.reduce(regions).sum())


def _touches(grid: NavGrid, obj: SceneObject, region: BoolGrid, reach: float) -> bool:
    """Whether ``obj``'s footprint grown by ``reach`` overlaps ``region``."""
    (x0, _, z0), (x1, _, z1) = obj.box.aabb()
    lo = grid.spec.to_cell(np.array([[x0 - reach, z0 - reach]]))[0]
    hi = grid.spec.to_cell(np.array([[x1 + reach, z1 + reach]]))[0] + 1
    h, w = grid.spec.shape
    si = slice(max(int(lo[0]), 0), min(int(hi[0]), h))
    sj = slice(max(int(lo[1]), 0), min(int(hi[1]), w))
    return bool(region[si, sj].any())


def _without(house: House, obj_id: int) -> House:
    """``house`` without ``obj_id`` and whatever stands on it, directly or not."""
    doomed = {obj_id}
    changed = True
    while changed:
        changed = False
        for o in house.objects:
            if o.id not in doomed and o.support_id is not None and o.support_id in doomed:
                doomed.add(o.id)
                changed = True
    return dataclasses.replace(house, objects=tuple(o for o in house.objects if o.id not in doomed))


def ensure_reachable(house: House, catalog: Catalog, config: FurnitureConfig) -> House:
    """``house`` with the furniture removed that strands part of it from the agent.

    For the first stranded region, the blocking objects next to it are tried latest placed
    first; the first whose removal shrinks the unreachable area goes (when none does alone,
    the latest placed goes and the search repeats). Raises :class:`GenerationError` when
    removing furniture cannot open a region (a room whose doors are missing or too narrow).
    """
    reach = config.agent_radius_m + 2.0 * config.raster_resolution_m
    removed = 0
    grid = house_nav_grid(house, catalog, config)
    regions = stranded_regions(house, grid, config.max_stranded_m2)
    while regions:
        region = regions[0]
        nearby = sorted(
            (
                o
                for o in house.objects
                if not catalog.category(o.category).walkable
                and blocks_agent(o, config.agent_height_m)
                and _touches(grid, o, region, reach)
            ),
            key=lambda o: -o.id,
        )
        if not nearby or removed >= config.max_repair_removals:
            area = float(region.sum()) * grid.spec.resolution**2
            raise GenerationError(
                f"house {house.id}: a region of {area:.1f} m^2 stays unreachable for an agent "
                f"of radius {config.agent_radius_m} m"
            )
        before = _unreachable_cells(regions)
        choice: tuple[House, NavGrid, list[BoolGrid]] | None = None
        for obj in nearby:
            trial = _without(house, obj.id)
            trial_grid = house_nav_grid(trial, catalog, config)
            trial_regions = stranded_regions(trial, trial_grid, config.max_stranded_m2)
            if choice is None:
                choice = (trial, trial_grid, trial_regions)  # the fallback: latest placed
            if _unreachable_cells(trial_regions) < before:
                choice = (trial, trial_grid, trial_regions)
                break
        assert choice is not None
        house, grid, regions = choice
        removed += 1
    return house
