"""Turning placements into the house format: oriented boxes, world-space render parts,
instance colours and ids."""

from __future__ import annotations

import math

import numpy as np

from sernav.geometry import wrap_angle
from sernav.sim.catalog import Catalog, CategorySpec
from sernav.sim.generator.furnish import Placed
from sernav.sim.house import Box, SceneObject


def object_box(p: Placed) -> Box:
    """The placement as an oriented box (``size`` = width, height, depth)."""
    yaw = wrap_angle(p.k * math.pi / 2.0)
    return Box(
        center=(p.cx, p.bottom + p.height / 2.0, p.cz), size=(p.width, p.height, p.depth), yaw=yaw
    )


def world_parts(spec: CategorySpec, box: Box) -> tuple[Box, ...]:
    """The category's normalized render parts placed in the world with ``box``.

    Normalized ``(x, y, d)``: ``x`` along local +x, ``y`` up from the bottom, ``d`` from the
    back (local +z) to the front (local -z).
    """
    if not spec.parts:
        return ()
    w, h, d = box.size
    c, s = math.cos(box.yaw), math.sin(box.yaw)
    out: list[Box] = []
    for part in spec.parts:
        (x0, y0, d0), (x1, y1, d1) = part.lo, part.hi
        lx = (0.5 * (x0 + x1) - 0.5) * w
        lz = (0.5 - 0.5 * (d0 + d1)) * d
        ly = box.bottom + 0.5 * (y0 + y1) * h
        # Same rotation as Box.footprint: x' = c x + s z, z' = -s x + c z.
        cx = box.center[0] + c * lx + s * lz
        cz = box.center[2] - s * lx + c * lz
        out.append(
            Box(
                center=(cx, ly, cz), size=((x1 - x0) * w, (y1 - y0) * h, (d1 - d0) * d), yaw=box.yaw
            )
        )
    return tuple(out)


def to_scene_objects(
    rooms: list[tuple[int, list[Placed]]],
    catalog: Catalog,
    color_jitter: float,
    rng: np.random.Generator,
) -> tuple[SceneObject, ...]:
    """Ids 1.. in room order; ``support_id`` resolved; colours jittered per instance."""
    out: list[SceneObject] = []
    next_id = 1
    for room_id, placed in rooms:
        ids = list(range(next_id, next_id + len(placed)))
        next_id += len(placed)
        for obj_id, p in zip(ids, placed, strict=True):
            spec = catalog.category(p.category)
            box = object_box(p)
            base = np.asarray(spec.color)
            color = np.clip(base + rng.uniform(-color_jitter, color_jitter, 3), 0.0, 1.0)
            out.append(
                SceneObject(
                    id=obj_id,
                    category=p.category,
                    box=box,
                    room_id=room_id,
                    support_id=ids[p.support] if p.support is not None else None,
                    color=(float(color[0]), float(color[1]), float(color[2])),
                    parts=world_parts(spec, box),
                )
            )
    return tuple(out)
