"""A synthetic house-like scene (rooms, walls with door openings, furniture boxes).

Used by the renderer's tests and benchmark, and handy for trying a renderer without the
house generator. It is built with the real house model (:mod:`sernav.sim.house`), so walls,
lintels, floors and ceilings are exactly what a generated house gets.
"""

from __future__ import annotations

import numpy as np
from shapely.geometry import Polygon

from sernav.sim.house import Box, Door, House, Room, SceneObject, structural_elements
from sernav.sim.scene import RenderGeometry

_STRUCTURE_COLORS = {
    "wall": (0.75, 0.72, 0.65),
    "floor": (0.40, 0.26, 0.16),
    "ceiling": (0.85, 0.85, 0.85),
}


def demo_house(
    seed: int = 0,
    rooms_x: int = 3,
    rooms_z: int = 2,
    room_size: tuple[float, float] = (4.0, 3.5),
    objects_per_room: int = 8,
) -> House:
    """A ``rooms_x`` x ``rooms_z`` grid of rooms joined by doors, with random furniture."""
    rng = np.random.default_rng(seed)
    sx, sz = room_size
    rooms: list[Room] = []
    for j in range(rooms_z):
        for i in range(rooms_x):
            x0, z0 = i * sx, -(j + 1) * sz
            poly = ((x0, z0), (x0 + sx, z0), (x0 + sx, z0 + sz), (x0, z0 + sz))
            rooms.append(Room(id=j * rooms_x + i, room_type="room", polygon=poly))
    doors: list[Door] = []
    for j in range(rooms_z):
        for i in range(rooms_x):
            rid = j * rooms_x + i
            zc = -(j + 0.5) * sz + float(rng.uniform(-0.8, 0.8))
            xc = (i + 0.5) * sx + float(rng.uniform(-1.0, 1.0))
            if i + 1 < rooms_x:  # wall x = (i + 1) sx between rid and rid + 1
                doors.append(Door(len(doors), (rid, rid + 1), ((i + 1) * sx, zc), 0.9))
            if j + 1 < rooms_z:  # wall z = -(j + 1) sz between rid and rid + rooms_x
                doors.append(Door(len(doors), (rid, rid + rooms_x), (xc, -(j + 1) * sz), 0.9))
    objects: list[SceneObject] = []
    house_wall_half = 0.05  # House's default wall thickness is 0.1 m

    def add(category: str, box: Box, room_id: int, support: int | None = None) -> int:
        oid = len(objects) + 1
        color = (
            float(rng.uniform(0.05, 0.9)),
            float(rng.uniform(0.05, 0.9)),
            float(rng.uniform(0.05, 0.9)),
        )
        objects.append(SceneObject(oid, category, box, room_id, support, color))
        return oid

    for room in rooms:
        x0, z0 = room.polygon[0]
        # A rug (1 cm thick) and a picture (2 cm off the wall): near-coplanar surfaces.
        rug = (float(rng.uniform(1.2, 2.0)), 0.01, float(rng.uniform(1.0, 1.6)))
        add("rug", Box((x0 + sx / 2, rug[1] / 2, z0 + sz / 2), rug), room.id)
        picture_z = z0 + house_wall_half + 0.02 + 0.01
        add("picture", Box((x0 + sx / 2, 1.5, picture_z), (0.8, 0.5, 0.02)), room.id)
        footprints: list[Polygon] = []
        for k in range(objects_per_room):
            box = _free_box(rng, room, room_size, house_wall_half, k % 2 == 0, footprints)
            if box is None:
                continue
            footprints.append(Polygon(box.footprint()))
            oid = add("thing", box, room.id)
            if rng.random() < 0.3:  # something standing on top of it
                top = (0.25, 0.3, 0.2)
                onto = Box(
                    (box.center[0], box.top + top[1] / 2.0, box.center[2]), top, box.yaw + 0.3
                )
                add("small", onto, room.id, support=oid)
    return House(id=f"demo-{seed}", rooms=tuple(rooms), doors=tuple(doors), objects=tuple(objects))


def _free_box(
    rng: np.random.Generator,
    room: Room,
    room_size: tuple[float, float],
    wall_half: float,
    against_wall: bool,
    taken: list[Polygon],
    tries: int = 30,
) -> Box | None:
    """A random furniture box in ``room`` that overlaps none of ``taken`` (None if no luck)."""
    sx, sz = room_size
    x0, z0 = room.polygon[0]
    for _ in range(tries):
        size = (
            float(rng.uniform(0.3, 1.4)),
            float(rng.uniform(0.3, 1.9)),
            float(rng.uniform(0.3, 0.9)),
        )
        if against_wall:  # back to one of the four walls, facing into the room
            side = int(rng.integers(4))
            t = float(rng.uniform(0.2, 0.8))
            back = wall_half + 0.05 + size[2] / 2.0
            yaw = side * np.pi / 2.0  # the front faces geometry.yaw_forward_plan(yaw)
            cx, cz = (
                (x0 + t * sx, z0 + sz - back),  # faces -z: back to the +z wall
                (x0 + sx - back, z0 + t * sz),  # faces -x
                (x0 + t * sx, z0 + back),  # faces +z
                (x0 + back, z0 + t * sz),  # faces +x
            )[side]
        else:
            cx = x0 + float(rng.uniform(1.0, sx - 1.0))
            cz = z0 + float(rng.uniform(1.0, sz - 1.0))
            yaw = float(rng.uniform(-np.pi, np.pi))
        box = Box((cx, size[1] / 2.0, cz), size, yaw)
        shape = Polygon(box.footprint())
        if not room.shape().contains(shape):
            continue
        if all(shape.distance(other) > 0.02 for other in taken):
            return box
    return None


def demo_geometry(seed: int = 0, objects_per_room: int = 8) -> RenderGeometry:
    """Render geometry of :func:`demo_house` (structure in fixed colours)."""
    house = demo_house(seed=seed, objects_per_room=objects_per_room)
    structure = structural_elements(house, max(o.id for o in house.objects) + 1)
    items = list(house.objects) + structure
    colors = [o.color if o.color is not None else _STRUCTURE_COLORS[o.category] for o in items]
    return RenderGeometry(
        centers=np.array([o.box.center for o in items], dtype=np.float64),
        sizes=np.array([o.box.size for o in items], dtype=np.float64),
        yaws=np.array([o.box.yaw for o in items], dtype=np.float64),
        colors=np.array(colors, dtype=np.float64),
        ids=np.array([o.id for o in items], dtype=np.int32),
    )
