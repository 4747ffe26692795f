"""The house data model and its file format.

A house is rooms (rectilinear polygons in plan coordinates ``(x, z)``), doors on walls
shared by two rooms, and objects (oriented boxes standing on the floor or on another
object). Walls, floors and ceilings are *derived* from rooms and doors by
:func:`structural_elements`, so a hand-written house file only lists rooms, doors and
objects. The same format is written by the generator and read by every other part of the
simulator; ``docs/house-format.md`` documents it for people writing houses by hand.

All coordinates are world coordinates (see :mod:`sernav.geometry`): ``x`` right, ``y`` up,
``z`` backward; an object's *front* faces ``geometry.yaw_forward_plan(yaw)``.
"""

from __future__ import annotations

import gzip
import itertools
import json
import math
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from shapely.geometry import Polygon
from shapely.geometry import box as shapely_box

from sernav.errors import ConfigError

HOUSE_FORMAT_VERSION = 1

#: Categories of derived structural instances.
STRUCTURAL_CATEGORIES = ("wall", "floor", "ceiling")

Vec2 = tuple[float, float]
Vec3 = tuple[float, float, float]


@dataclass(frozen=True)
class Box:
    """Oriented box: ``center`` ``[x, y, z]``, full ``size`` ``[sx, sy, sz]`` along the
    box's own axes before the ``yaw`` rotation about ``+y``."""

    center: Vec3
    size: Vec3
    yaw: float = 0.0

    @property
    def bottom(self) -> float:
        return self.center[1] - self.size[1] / 2.0

    @property
    def top(self) -> float:
        return self.center[1] + self.size[1] / 2.0

    def footprint(self) -> NDArray[np.float64]:
        """``(4, 2)`` plan corners ``(x, z)``, counter-clockwise seen from above."""
        hx, hz = self.size[0] / 2.0, self.size[2] / 2.0
        local = np.array([[-hx, -hz], [-hx, hz], [hx, hz], [hx, -hz]], dtype=np.float64)
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        # Rotation about +y by yaw acting on (x, z): x' = c x + s z, z' = -s x + c z.
        rot = np.array([[c, s], [-s, c]], dtype=np.float64)
        return np.asarray(local @ rot.T + np.array([self.center[0], self.center[2]]))

    def aabb(self) -> tuple[Vec3, Vec3]:
        """World-axis-aligned bounding box as ``(min, max)``."""
        fp = self.footprint()
        lo = (float(fp[:, 0].min()), self.bottom, float(fp[:, 1].min()))
        hi = (float(fp[:, 0].max()), self.top, float(fp[:, 1].max()))
        return lo, hi

    def to_dict(self) -> dict[str, Any]:
        return {"center": list(self.center), "size": list(self.size), "yaw": self.yaw}

    @staticmethod
    def from_dict(d: dict[str, Any]) -> Box:
        return Box(center=_vec3(d["center"]), size=_vec3(d["size"]), yaw=float(d.get("yaw", 0.0)))


@dataclass(frozen=True)
class Room:
    id: int
    room_type: str
    polygon: tuple[Vec2, ...]

    def shape(self) -> Polygon:
        return Polygon(self.polygon)


@dataclass(frozen=True)
class Door:
    """An opening in the wall between ``rooms[0]`` and ``rooms[1]``.

    ``center`` is a plan point on the shared wall line, ``width`` the opening along the wall.
    """

    id: int
    rooms: tuple[int, int]
    center: Vec2
    width: float
    height: float = 2.05


@dataclass(frozen=True)
class SceneObject:
    """A placed object instance. ``id`` is its semantic instance id (>= 1).

    ``parts`` is optional render geometry (boxes in world coordinates) that together fill
    ``box``; without parts the object renders as ``box``. ``color`` is linear RGB in [0, 1]
    (``None``: the catalog colour of the category).
    """

    id: int
    category: str
    box: Box
    room_id: int | None = None
    support_id: int | None = None
    color: Vec3 | None = None
    parts: tuple[Box, ...] = ()


@dataclass(frozen=True)
class House:
    id: str
    rooms: tuple[Room, ...]
    doors: tuple[Door, ...]
    objects: tuple[SceneObject, ...]
    wall_height: float = 2.6
    wall_thickness: float = 0.1
    metadata: dict[str, Any] = field(default_factory=dict, compare=False)

    def room(self, room_id: int) -> Room:
        for r in self.rooms:
            if r.id == room_id:
                return r
        raise KeyError(room_id)

    def object(self, object_id: int) -> SceneObject:
        for o in self.objects:
            if o.id == object_id:
                return o
        raise KeyError(object_id)

    def outline(self) -> Polygon:
        """Union of the room polygons."""
        from shapely.ops import unary_union

        merged = unary_union([r.shape() for r in self.rooms])
        return merged if isinstance(merged, Polygon) else merged.convex_hull

    def bounds(self) -> tuple[float, float, float, float]:
        """Plan bounds ``(min_x, min_z, max_x, max_z)`` of all rooms."""
        xs = [p[0] for r in self.rooms for p in r.polygon]
        zs = [p[1] for r in self.rooms for p in r.polygon]
        return (min(xs), min(zs), max(xs), max(zs))

    def room_at(self, x: float, z: float) -> int | None:
        """Id of the room containing plan point ``(x, z)``, if any."""
        from shapely.geometry import Point

        pt = Point(x, z)
        for r in self.rooms:
            if r.shape().buffer(1e-6).contains(pt):
                return r.id
        return None


# ------------------------------------------------------------------------ structure


def structural_elements(house: House, first_id: int) -> list[SceneObject]:
    """Walls (with door openings and lintels), floors and ceilings as scene objects.

    Ids are assigned consecutively from ``first_id`` in a deterministic order.
    """
    out: list[SceneObject] = []
    next_id = first_id
    t = house.wall_thickness
    h = house.wall_height

    def add(category: str, box: Box, room_id: int | None) -> None:
        nonlocal next_id
        out.append(SceneObject(id=next_id, category=category, box=box, room_id=room_id))
        next_id += 1

    for axis, coord, lo, hi, lintel in _wall_segments(house):
        if lintel is None:
            y0, y1 = 0.0, h
        else:
            y0, y1 = lintel, h
            if y1 - y0 <= 1e-6:
                continue
        mid = 0.5 * (lo + hi)
        size_along = hi - lo
        cy = 0.5 * (y0 + y1)
        if axis == "x":  # wall runs along x at z = coord
            box = Box(center=(mid, cy, coord), size=(size_along, y1 - y0, t))
        else:  # wall runs along z at x = coord
            box = Box(center=(coord, cy, mid), size=(t, y1 - y0, size_along))
        add("wall", box, None)

    for room in house.rooms:
        for x0, z0, x1, z1 in rectangles_of(room.shape()):
            cx, cz = 0.5 * (x0 + x1), 0.5 * (z0 + z1)
            sx, sz = x1 - x0, z1 - z0
            add("floor", Box(center=(cx, -0.025, cz), size=(sx, 0.05, sz)), room.id)
            add("ceiling", Box(center=(cx, h + 0.025, cz), size=(sx, 0.05, sz)), room.id)
    return out


def rectangles_of(poly: Polygon) -> list[tuple[float, float, float, float]]:
    """Decompose a rectilinear polygon into ``(x0, z0, x1, z1)`` rectangles (x-slabs)."""
    xs = sorted({float(x) for x, _ in poly.exterior.coords})
    _, miny, _, maxy = poly.bounds
    rects: list[tuple[float, float, float, float]] = []
    for xa, xb in itertools.pairwise(xs):
        piece = poly.intersection(shapely_box(xa, miny - 1.0, xb, maxy + 1.0))
        geoms = getattr(piece, "geoms", [piece])
        for g in geoms:
            if g.is_empty or g.area <= 1e-9:
                continue
            gx0, gz0, gx1, gz1 = g.bounds
            rects.append((gx0, gz0, gx1, gz1))
    return rects


def _wall_segments(
    house: House,
) -> list[tuple[str, float, float, float, float | None]]:
    """Axis-aligned wall pieces ``(axis, coord, lo, hi, lintel_bottom)``.

    Room edges on the same line are merged into one set of intervals, door openings are cut
    out and a lintel piece (``lintel_bottom`` = door height) is added above each opening.
    """
    lines: dict[tuple[str, float], list[tuple[float, float]]] = defaultdict(list)
    for room in house.rooms:
        pts = list(room.polygon)
        for (xa, za), (xb, zb) in zip(pts, pts[1:] + pts[:1], strict=True):
            if abs(za - zb) < 1e-9:
                lines[("x", round(za, 6))].append((min(xa, xb), max(xa, xb)))
            elif abs(xa - xb) < 1e-9:
                lines[("z", round(xa, 6))].append((min(za, zb), max(za, zb)))
            else:
                raise ConfigError(
                    f"house {house.id}: room {room.id} has a non axis-aligned edge "
                    f"({xa}, {za})-({xb}, {zb})"
                )
    openings: dict[tuple[str, float], list[tuple[float, float, float]]] = defaultdict(list)
    for door in house.doors:
        key = _door_line(house, door, lines)
        along = door.center[0] if key[0] == "x" else door.center[1]
        openings[key].append((along - door.width / 2.0, along + door.width / 2.0, door.height))

    segments: list[tuple[str, float, float, float, float | None]] = []
    for key in sorted(lines):
        axis, coord = key
        merged = _merge_intervals(lines[key])
        cuts = sorted(openings.get(key, []))
        half_t = house.wall_thickness / 2.0
        for lo, hi in merged:
            # Ends of a wall line are extended by half a thickness so corners close.
            pieces = [(lo - half_t, hi + half_t)]
            for c_lo, c_hi, _ in cuts:
                nxt: list[tuple[float, float]] = []
                for a, b in pieces:
                    if c_hi <= a or c_lo >= b:
                        nxt.append((a, b))
                        continue
                    if c_lo > a:
                        nxt.append((a, c_lo))
                    if c_hi < b:
                        nxt.append((c_hi, b))
                pieces = nxt
            segments.extend((axis, coord, a, b, None) for a, b in pieces if b - a > 1e-6)
        segments.extend((axis, coord, c_lo, c_hi, height) for c_lo, c_hi, height in cuts)
    return segments


def _door_line(
    house: House, door: Door, lines: dict[tuple[str, float], list[tuple[float, float]]]
) -> tuple[str, float]:
    """The wall line a door lies on (the nearest one containing its centre)."""
    best: tuple[float, tuple[str, float]] | None = None
    for key, intervals in lines.items():
        axis, coord = key
        if axis == "x":  # the line z = coord
            along, across = door.center[0], door.center[1]
        else:  # the line x = coord
            along, across = door.center[1], door.center[0]
        dist = abs(across - coord)
        if dist > 0.05:
            continue
        if any(lo - 1e-6 <= along <= hi + 1e-6 for lo, hi in intervals) and (
            best is None or dist < best[0]
        ):
            best = (dist, key)
    if best is None:
        raise ConfigError(
            f"house {house.id}: door {door.id} at {door.center} does not lie on any wall"
        )
    return best[1]


def _merge_intervals(intervals: list[tuple[float, float]]) -> list[tuple[float, float]]:
    out: list[tuple[float, float]] = []
    for lo, hi in sorted(intervals):
        if out and lo <= out[-1][1] + 1e-9:
            out[-1] = (out[-1][0], max(out[-1][1], hi))
        else:
            out.append((lo, hi))
    return out


# --------------------------------------------------------------------------- file I/O


def house_to_dict(house: House) -> dict[str, Any]:
    return {
        "format": "sernav-house",
        "version": HOUSE_FORMAT_VERSION,
        "id": house.id,
        "wall_height": house.wall_height,
        "wall_thickness": house.wall_thickness,
        "metadata": house.metadata,
        "rooms": [
            {"id": r.id, "type": r.room_type, "polygon": [list(p) for p in r.polygon]}
            for r in house.rooms
        ],
        "doors": [
            {
                "id": d.id,
                "rooms": list(d.rooms),
                "center": list(d.center),
                "width": d.width,
                "height": d.height,
            }
            for d in house.doors
        ],
        "objects": [_object_to_dict(o) for o in house.objects],
    }


def _object_to_dict(o: SceneObject) -> dict[str, Any]:
    d: dict[str, Any] = {"id": o.id, "category": o.category, **o.box.to_dict()}
    if o.room_id is not None:
        d["room"] = o.room_id
    if o.support_id is not None:
        d["support"] = o.support_id
    if o.color is not None:
        d["color"] = [round(c, 4) for c in o.color]
    if o.parts:
        d["parts"] = [p.to_dict() for p in o.parts]
    return d


def house_from_dict(data: dict[str, Any], source: str = "<house>") -> House:
    """Parse the house format. Hand-written conveniences:

    - room ``polygon`` may be given as ``rect: [x0, z0, x1, z1]``;
    - object ``position: [x, z]`` (+ optional ``elevation``, bottom height) instead of
      ``center``; ``yaw_deg`` instead of ``yaw``; ids may be omitted (assigned in order);
    - door ``rooms`` may be omitted (the two rooms whose walls hold the door).
    """
    try:
        rooms = tuple(_room_from_dict(r, i) for i, r in enumerate(data["rooms"]))
        if not rooms:
            raise ConfigError(f"{source}: field 'rooms': at least one room is required")
        objects: list[SceneObject] = []
        used: set[int] = set()
        for i, od in enumerate(data.get("objects", [])):
            obj = _object_from_dict(od, i, source)
            objects.append(obj)
        next_id = max([o.id for o in objects if o.id > 0], default=0) + 1
        fixed: list[SceneObject] = []
        for obj in objects:
            if obj.id <= 0:
                obj = SceneObject(**{**obj.__dict__, "id": next_id})
                next_id += 1
            if obj.id in used:
                raise ConfigError(f"{source}: field 'objects': duplicate object id {obj.id}")
            used.add(obj.id)
            fixed.append(obj)
        house = House(
            id=str(data.get("id", Path(source).stem)),
            rooms=rooms,
            doors=(),
            objects=tuple(fixed),
            wall_height=float(data.get("wall_height", 2.6)),
            wall_thickness=float(data.get("wall_thickness", 0.1)),
            metadata=dict(data.get("metadata", {})),
        )
        doors = tuple(
            _door_from_dict(d, i, house, source) for i, d in enumerate(data.get("doors", []))
        )
    except ConfigError:
        raise
    except (KeyError, TypeError, ValueError, IndexError) as exc:
        raise ConfigError(f"{source}: malformed house file ({type(exc).__name__}: {exc})") from exc
    return House(
        id=house.id,
        rooms=house.rooms,
        doors=doors,
        objects=house.objects,
        wall_height=house.wall_height,
        wall_thickness=house.wall_thickness,
        metadata=house.metadata,
    )


def _room_from_dict(d: dict[str, Any], index: int) -> Room:
    if "rect" in d:
        x0, z0, x1, z1 = (float(v) for v in d["rect"])
        poly: tuple[Vec2, ...] = ((x0, z0), (x1, z0), (x1, z1), (x0, z1))
    else:
        poly = tuple((float(p[0]), float(p[1])) for p in d["polygon"])
    return Room(id=int(d.get("id", index)), room_type=str(d["type"]), polygon=poly)


def _object_from_dict(d: dict[str, Any], index: int, source: str) -> SceneObject:
    size = _vec3(d["size"])
    yaw = math.radians(float(d["yaw_deg"])) if "yaw_deg" in d else float(d.get("yaw", 0.0))
    if "center" in d:
        center = _vec3(d["center"])
    elif "position" in d:
        x, z = (float(v) for v in d["position"])
        elevation = float(d.get("elevation", 0.0))
        center = (x, elevation + size[1] / 2.0, z)
    else:
        raise ConfigError(f"{source}: field 'objects.{index}': needs 'center' or 'position'")
    if min(size) <= 0:
        raise ConfigError(f"{source}: field 'objects.{index}.size': sizes must be positive")
    color = _vec3(d["color"]) if "color" in d else None
    parts = tuple(Box.from_dict(p) for p in d.get("parts", []))
    return SceneObject(
        id=int(d.get("id", 0)),
        category=str(d["category"]),
        box=Box(center=center, size=size, yaw=yaw),
        room_id=int(d["room"]) if d.get("room") is not None else None,
        support_id=int(d["support"]) if d.get("support") is not None else None,
        color=color,
        parts=parts,
    )


def _door_from_dict(d: dict[str, Any], index: int, house: House, source: str) -> Door:
    center = (float(d["center"][0]), float(d["center"][1]))
    if "rooms" in d:
        a, b = (int(v) for v in d["rooms"])
    else:
        near = [r.id for r in house.rooms if r.shape().exterior.distance(_point(center)) < 0.05]
        if len(near) != 2:
            raise ConfigError(
                f"{source}: field 'doors.{index}': cannot tell which two rooms the door joins"
            )
        a, b = near
    return Door(
        id=int(d.get("id", index)),
        rooms=(a, b),
        center=center,
        width=float(d.get("width", 0.9)),
        height=float(d.get("height", 2.05)),
    )


def _point(p: Vec2) -> Any:
    from shapely.geometry import Point

    return Point(p)


def _vec3(v: Any) -> Vec3:
    a, b, c = (float(x) for x in v)
    return (a, b, c)


def save_house(house: House, path: Path) -> None:
    """Write a house as JSON (gzipped when the name ends in ``.gz``)."""
    blob = json.dumps(house_to_dict(house), separators=(",", ":")).encode()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_bytes(gzip.compress(blob, mtime=0) if path.suffix == ".gz" else blob)
    tmp.replace(path)


def load_house(path: Path) -> House:
    """Read a house file: ``.json``, ``.json.gz`` or ``.yaml`` (hand-written)."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read house file ({exc.strerror})") from exc
    if path.suffix == ".gz":
        raw = gzip.decompress(raw)
    if path.suffix in (".yaml", ".yml"):
        from sernav.config import read_yaml

        data = read_yaml(path)
    else:
        try:
            data = json.loads(raw)
        except json.JSONDecodeError as exc:
            raise ConfigError(f"{path}: invalid JSON ({exc.msg} at line {exc.lineno})") from exc
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: expected a mapping at the top level")
    return house_from_dict(data, str(path))
