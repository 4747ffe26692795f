"""``generate_house``: program -> floorplan -> doors -> furniture -> :class:`House`."""

from __future__ import annotations

from functools import partial

import numpy as np

from sernav.sim.catalog import Catalog, load_catalog
from sernav.sim.generator.assemble import to_scene_objects
from sernav.sim.generator.companions import (
    ContextSiteOrder,
    place_companions,
    place_threshold_companions,
)
from sernav.sim.generator.config import HouseGenConfig
from sernav.sim.generator.context import DEFAULT_CONTEXT_STRENGTH, scaled_cooccurrence
from sernav.sim.generator.doors import plan_doors, tree_cost
from sernav.sim.generator.floorplan import FloorPlan, generate_floorplan
from sernav.sim.generator.furnish import (
    LeafRequest,
    Placed,
    RoomFurnisher,
    furnish_groups,
    furnish_rest,
    furnish_room,
)
from sernav.sim.generator.program import make_program
from sernav.sim.generator.reach import ensure_reachable
from sernav.sim.generator.roomgeom import RoomGeometry
from sernav.sim.house import Door, House, Room
from sernav.vocabulary.cooccurrence import Cooccurrence, load_cooccurrence

#: Names the generator's output; bumped whenever the same (config, seed) gives other houses,
#: so dataset caches keyed by it are rebuilt.
GENERATOR_NAME = "sernav-procedural-v4"


def generate_house(
    config: HouseGenConfig,
    seed: int,
    house_id: str,
    catalog: Catalog | None = None,
    cooccurrence: Cooccurrence | None = None,
    goal_categories: frozenset[str] | None = None,
) -> House:
    """A furnished one-floor house, a pure function of ``(config, seed)`` (and the catalog
    and co-occurrence table, the packaged ones by default).

    Every room is reachable for the configured agent (see :func:`ensure_reachable`).

    ``goal_categories`` are the categories whose instances get companions above the
    default context strength (the dataset's vocabulary; None: every vocabulary of the
    catalog); the default world never reads them.

    Each stage draws from its own child of ``numpy.random.SeedSequence(seed)``, so changing
    furniture settings leaves floorplans and doors unchanged.
    """
    catalog = catalog if catalog is not None else load_catalog()
    cooc = cooccurrence if cooccurrence is not None else load_cooccurrence()
    cooc = scaled_cooccurrence(cooc, config.context_strength)  # the table itself at default
    rng_program, rng_plan, rng_doors, rng_furniture, rng_color = (
        np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(5)
    )
    program = make_program(config, catalog, rng_program)
    plan = generate_floorplan(
        program, config.floorplan, rng_plan, partial(tree_cost, config=config.doors)
    )
    doors = plan_doors(plan, config.doors, rng_doors)
    wall_height = round(float(rng_plan.uniform(*config.wall_height_range)), 2)
    rooms = tuple(
        Room(id=r, room_type=plan.room_types[r], polygon=plan.polygon(r))
        for r in range(plan.n_rooms)
    )
    furnished = furnish_house(
        plan, rooms, doors, catalog, cooc, config, wall_height, rng_furniture, goal_categories
    )
    objects = to_scene_objects(furnished, catalog, config.furniture.color_jitter, rng_color)
    house = House(
        id=house_id,
        rooms=rooms,
        doors=doors,
        objects=objects,
        wall_height=wall_height,
        wall_thickness=config.wall_thickness,
        metadata={
            "generator": GENERATOR_NAME,
            "seed": int(seed),
            "config_hash": config.config_hash(),
            "cooccurrence": cooc.digest,
            "area_m2": round(sum(plan.area(r) for r in range(plan.n_rooms)), 3),
            "grid_cell_m": plan.cell,
        },
    )
    return ensure_reachable(house, catalog, config.furniture)


def furnish_house(
    plan: FloorPlan,
    rooms: tuple[Room, ...],
    doors: tuple[Door, ...],
    catalog: Catalog,
    cooccurrence: Cooccurrence,
    config: HouseGenConfig,
    wall_height: float,
    rng: np.random.Generator,
    goal_categories: frozenset[str] | None = None,
) -> list[tuple[int, list[Placed]]]:
    """Door leaves first (they belong to the structure), then each room's furniture."""
    fc = config.furniture
    probe_lo = fc.agent_radius_m + fc.reach_margin_m + fc.raster_resolution_m
    furnishers = []
    for room in rooms:
        geom = RoomGeometry(
            room.id,
            room.room_type,
            room.polygon,
            doors,
            config.wall_thickness,
            plan.is_outside,
            fc.door_clearance_depth_m,
            fc.door_clearance_side_m,
            (probe_lo, max(probe_lo + 0.1, fc.door_clearance_depth_m - 0.1)),
        )
        furnishers.append(
            RoomFurnisher(
                geom,
                catalog.room_type(room.room_type),
                catalog,
                fc,
                wall_height,
                rng,
                cooccurrence,
            )
        )
    for door in doors:
        if rng.random() >= config.doors.leaf_prob:
            continue
        options = [(r, s) for r in door.rooms for s in (1, -1)]
        for k in rng.permutation(len(options)):
            room_id, side = options[int(k)]
            f = furnishers[room_id]
            door_side = next(ds for ds in f.geom.doors if ds.door.id == door.id)
            if f.place_leaf(LeafRequest(door_side, side)) is not None:
                break
    strength = config.context_strength
    if strength <= DEFAULT_CONTEXT_STRENGTH:  # the default world adds nothing
        return [(f.geom.room_id, furnish_room(f)) for f in furnishers]
    # Above the default: every room's groups first (the goals come with them), then the
    # companions in each goal's room and beyond its near doors while there is floor left,
    # then the rest of every room.
    goals = (
        goal_categories
        if goal_categories is not None
        else frozenset(c for v in catalog.vocabularies.values() for c in v)
    )
    order = ContextSiteOrder(strength, goals)

    # The rooms most likely to hold goals first, each with its companions and the
    # threshold companions in its neighbours, so those find floor by the doors before the
    # neighbours' own groups take it.
    def goal_prior(f: RoomFurnisher) -> float:
        return -sum(cooccurrence.room_prior(c, f.geom.room_type) for c in goals)

    for f in sorted(furnishers, key=goal_prior):
        f.site_order = order
        furnish_groups(f)
        place_companions(f, strength, goals)
        place_threshold_companions(furnishers, f, strength, goals)
    for f in furnishers:
        furnish_rest(f)
        f.prune_unreachable()
    return [(f.geom.room_id, f.placed) for f in furnishers]
