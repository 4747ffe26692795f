"""The object catalog: categories with real-world sizes, colours and render parts, the goal
vocabularies with Habitat's task ids, room types with object priors, and semantic groups.

The catalog is package data (``sernav/data/catalog.yaml``) read into typed models. It is the
simulator's world knowledge (what exists, how big it is, where it goes); it is written from
common knowledge and is independent of the relation sets the agent uses.

Object-local conventions (shared with :mod:`sernav.sim.house`): a category's ``width`` runs
along the object's local ``x``, ``height`` along ``y`` and ``depth`` along local ``z``; the
object's *front* is local ``-z``. Normalized part coordinates are ``(x, y, d)`` in ``[0, 1]``:
``x`` from local ``-x`` (0) to ``+x`` (1), ``y`` from the bottom (0) to the top (1), ``d``
from the back (0) to the front (1).
"""

from __future__ import annotations

import functools
import math
from pathlib import Path
from typing import Annotated, Literal

from pydantic import Field, ValidationError, field_validator, model_validator

from sernav.config import StrictModel, format_validation_error, package_data_path, read_yaml
from sernav.errors import ConfigError

Placement = Literal["floor", "surface", "wall"]
Anchor = Literal["wall", "corner", "middle", "any"]
Relation = Literal["on_top", "under", "beside", "in_front", "facing", "around", "above", "in_room"]
Side = Literal["front", "back", "left", "right"]
Align = Literal["any", "back", "center"]
Zone = Literal["public", "private", "circulation", "service"]
#: Room prior of a category: 0 never, 1 rare, 2 common.
Prior = Literal[0, 1, 2]

Unit = Annotated[float, Field(ge=0.0, le=1.0)]
RGB = tuple[Unit, Unit, Unit]
PositiveRange = tuple[Annotated[float, Field(gt=0.0)], Annotated[float, Field(gt=0.0)]]
NonNegativeRange = tuple[Annotated[float, Field(ge=0.0)], Annotated[float, Field(ge=0.0)]]

_STRUCTURAL = ("wall", "floor", "ceiling")
_PART_TOLERANCE = 1e-6


def _ordered(rng: tuple[float, float], what: str) -> tuple[float, float]:
    if rng[0] > rng[1]:
        raise ValueError(f"{what} range must be [low, high] with low <= high, got {list(rng)}")
    return rng


class SizeRange(StrictModel):
    """Real-world size ranges in metres (uniformly sampled per instance)."""

    width: PositiveRange
    depth: PositiveRange
    height: PositiveRange

    @field_validator("width", "depth", "height")
    @classmethod
    def _check_order(cls, v: tuple[float, float]) -> tuple[float, float]:
        return _ordered(v, "size")


class PartSpec(StrictModel):
    """A render sub-box in normalized object coordinates ``(x, y, d)``."""

    lo: tuple[Unit, Unit, Unit]
    hi: tuple[Unit, Unit, Unit]

    @model_validator(mode="after")
    def _check_extent(self) -> PartSpec:
        if any(h <= lo for lo, h in zip(self.lo, self.hi, strict=True)):
            raise ValueError(
                f"part hi {list(self.hi)} must exceed lo {list(self.lo)} on every axis"
            )
        return self


class SurfaceSpec(StrictModel):
    """Where stacked objects may stand: normalized ``height`` of the supporting face and the
    normalized ``region`` ``(x0, d0, x1, d1)`` of the face that is free to hold them."""

    height: Annotated[float, Field(gt=0.0, le=1.0)] = 1.0
    region: tuple[Unit, Unit, Unit, Unit] = (0.0, 0.0, 1.0, 1.0)

    @model_validator(mode="after")
    def _check_region(self) -> SurfaceSpec:
        x0, d0, x1, d1 = self.region
        if x1 <= x0 or d1 <= d0:
            raise ValueError(
                f"surface region {list(self.region)} must be (x0, d0, x1, d1), x0<x1, d0<d1"
            )
        return self


class CategorySpec(StrictModel):
    """One object category."""

    name: str
    coco: str | None = None
    color: RGB
    size: SizeRange
    #: Allowed placement kinds, the most typical first.
    placement: tuple[Placement, ...] = Field(min_length=1)
    #: Size ranges that differ for a placement kind (a table lamp vs a floor lamp).
    placement_size: dict[Placement, SizeRange] = Field(default_factory=dict)
    #: Where a floor object stands in a room.
    anchor: Anchor = "wall"
    #: Bottom height above the floor (metres) for wall-mounted instances.
    mount_height: NonNegativeRange | None = None
    #: Wall-mounted only on walls to the outside (windows).
    exterior_wall_only: bool = False
    #: Present when stacked objects can stand on it.
    surface: SurfaceSpec | None = None
    #: Categories this one may be stacked on when placed on a surface.
    rests_on: tuple[str, ...] = ()
    #: Render sub-boxes; together their bounding box is the unit cube (the object's box).
    parts: tuple[PartSpec, ...] = ()
    #: Flat things the agent walks over (rugs): never obstacles, never block doors.
    walkable: bool = False

    @model_validator(mode="after")
    def _check_consistency(self) -> CategorySpec:
        if len(set(self.placement)) != len(self.placement):
            raise ValueError("placement kinds must be unique")
        extra = set(self.placement_size) - set(self.placement)
        if extra:
            raise ValueError(f"placement_size for kinds not in placement: {sorted(extra)}")
        if "wall" in self.placement and self.mount_height is None:
            raise ValueError("wall-mounted categories need mount_height")
        if self.mount_height is not None:
            _ordered(self.mount_height, "mount_height")
        if "surface" in self.placement and not self.rests_on:
            raise ValueError("categories placed on surfaces need rests_on")
        if self.parts:
            for axis in range(3):
                lo = min(p.lo[axis] for p in self.parts)
                hi = max(p.hi[axis] for p in self.parts)
                if lo > _PART_TOLERANCE or hi < 1.0 - _PART_TOLERANCE:
                    raise ValueError(
                        f"parts must span [0, 1] on axis {'xyd'[axis]} (got [{lo}, {hi}]) so the "
                        "object's box is their union"
                    )
        return self

    def size_for(self, placement: Placement) -> SizeRange:
        """The size ranges of this category when placed as ``placement``."""
        return self.placement_size.get(placement, self.size)

    @property
    def supports(self) -> bool:
        return self.surface is not None


class StructuralSpec(StrictModel):
    color: RGB


class RoomTypeSpec(StrictModel):
    """A room type: its zone (drives door rules), typical floor area, object priors and the
    probability that each semantic group is furnished in one room of this type."""

    name: str
    zone: Zone
    area_m2: PositiveRange
    objects: dict[str, Prior] = Field(default_factory=dict)
    groups: dict[str, Unit] = Field(default_factory=dict)

    @field_validator("area_m2")
    @classmethod
    def _check_area(cls, v: tuple[float, float]) -> tuple[float, float]:
        return _ordered(v, "area_m2")

    def prior(self, category: str) -> int:
        return int(self.objects.get(category, 0))


class GroupMember(StrictModel):
    """A member of a semantic group, placed relative to ``of`` (``None``: the anchor).

    ``count`` instances are placed per instance of ``of`` with probability ``prob`` each
    draw; members sharing a ``choice`` tag are alternatives (one is chosen, weighted by
    ``prob``). ``gap`` is the free distance (metres) to ``of``; ``sides`` the sides of ``of``
    used by ``around``; ``align`` where on a surface an ``on_top`` member stands.
    """

    category: str
    relation: Relation
    of: str | None = None
    count: tuple[Annotated[int, Field(ge=0)], Annotated[int, Field(ge=0)]] = (1, 1)
    prob: Unit = 1.0
    gap: NonNegativeRange = (0.0, 0.05)
    sides: tuple[Side, ...] = ("front", "back", "left", "right")
    align: Align = "any"
    choice: str | None = None

    @model_validator(mode="after")
    def _check(self) -> GroupMember:
        if self.count[0] > self.count[1]:
            raise ValueError(f"count must be [low, high], got {list(self.count)}")
        _ordered(self.gap, "gap")
        return self


class GroupSpec(StrictModel):
    """Objects placed together: an anchor and members positioned relative to it."""

    name: str
    anchor: str
    members: tuple[GroupMember, ...] = ()


class Catalog(StrictModel):
    """The whole catalog. Load it with :func:`load_catalog`."""

    version: Literal[1] = 1
    structural: dict[str, StructuralSpec]
    categories: dict[str, CategorySpec]
    vocabularies: dict[str, dict[str, Annotated[int, Field(ge=0)]]]
    room_types: dict[str, RoomTypeSpec]
    groups: dict[str, GroupSpec]

    @model_validator(mode="before")
    @classmethod
    def _inject_names(cls, data: object) -> object:
        """Mapping keys are the names; copy them into the entries."""
        if not isinstance(data, dict):
            return data
        out = dict(data)
        for section in ("categories", "room_types", "groups"):
            entries = out.get(section)
            if isinstance(entries, dict):
                out[section] = {
                    k: ({"name": k, **v} if isinstance(v, dict) and "name" not in v else v)
                    for k, v in entries.items()
                }
        return out

    @model_validator(mode="after")
    def _check_references(self) -> Catalog:
        problem = _reference_problem(self)
        if problem is not None:
            raise ValueError(problem)
        return self

    # ------------------------------------------------------------------ lookups

    def color(self, category: str) -> tuple[float, float, float]:
        """Display colour (linear RGB in [0, 1]) of an object or structural category."""
        if category in self.categories:
            return self.categories[category].color
        if category in self.structural:
            return self.structural[category].color
        raise ValueError(f"unknown category '{category}' (not in the catalog)")

    def category(self, name: str) -> CategorySpec:
        try:
            return self.categories[name]
        except KeyError:
            raise ValueError(f"unknown category '{name}' (not in the catalog)") from None

    def vocabulary(self, name: str) -> dict[str, int]:
        """Goal vocabulary ``category -> task id`` (``"hm3d"``: 6 goals, ``"mp3d"``: 21)."""
        try:
            return dict(self.vocabularies[name])
        except KeyError:
            known = ", ".join(sorted(self.vocabularies))
            raise ValueError(f"unknown vocabulary '{name}' (known: {known})") from None

    def room_type(self, name: str) -> RoomTypeSpec:
        try:
            return self.room_types[name]
        except KeyError:
            raise ValueError(f"unknown room type '{name}' (not in the catalog)") from None

    def group(self, name: str) -> GroupSpec:
        try:
            return self.groups[name]
        except KeyError:
            raise ValueError(f"unknown group '{name}' (not in the catalog)") from None


def _reference_problem(cat: Catalog) -> str | None:
    """First cross-reference problem as ``field 'path': message``, or ``None``."""
    missing = [s for s in _STRUCTURAL if s not in cat.structural]
    if missing:
        return f"field 'structural': missing structural categories {missing}"
    clash = sorted(set(cat.structural) & set(cat.categories))
    if clash:
        return f"field 'categories': {clash} are structural categories"
    names = set(cat.categories)
    for name, spec in cat.categories.items():
        for i, sup in enumerate(spec.rests_on):
            if sup not in names:
                return f"field 'categories.{name}.rests_on.{i}': unknown category '{sup}'"
            if cat.categories[sup].surface is None:
                return f"field 'categories.{name}.rests_on.{i}': '{sup}' has no surface"
    colors: dict[tuple[float, float, float], str] = {}
    for name, spec in cat.categories.items():
        if spec.color in colors:
            return f"field 'categories.{name}.color': same colour as '{colors[spec.color]}'"
        colors[spec.color] = name
    for vname, vocab in cat.vocabularies.items():
        for c in vocab:
            if c not in names:
                return f"field 'vocabularies.{vname}.{c}': unknown category '{c}'"
        ids = sorted(vocab.values())
        if ids != list(range(len(ids))):
            return f"field 'vocabularies.{vname}': task ids must be 0..{len(ids) - 1}, each once"
    for rname, room in cat.room_types.items():
        for c in room.objects:
            if c not in names:
                return f"field 'room_types.{rname}.objects.{c}': unknown category '{c}'"
        for g in room.groups:
            if g not in cat.groups:
                return f"field 'room_types.{rname}.groups.{g}': unknown group '{g}'"
    for gname, group in cat.groups.items():
        if group.anchor not in names:
            return f"field 'groups.{gname}.anchor': unknown category '{group.anchor}'"
        if "floor" not in cat.categories[group.anchor].placement:
            return f"field 'groups.{gname}.anchor': '{group.anchor}' does not stand on the floor"
        seen = {group.anchor}
        for i, m in enumerate(group.members):
            where = f"groups.{gname}.members.{i}"
            if m.category not in names:
                return f"field '{where}.category': unknown category '{m.category}'"
            if m.of is not None and m.of not in seen:
                return f"field '{where}.of': '{m.of}' is not the anchor or an earlier member"
            problem = _relation_problem(cat, m, group.anchor if m.of is None else m.of)
            if problem is not None:
                return f"field '{where}.relation': {problem}"
            seen.add(m.category)
    return None


def _relation_problem(cat: Catalog, m: GroupMember, of: str) -> str | None:
    spec = cat.categories[m.category]
    target = cat.categories[of]
    if m.relation == "on_top":
        if "surface" not in spec.placement:
            return f"'{m.category}' cannot stand on a surface"
        if target.surface is None:
            return f"'{of}' has no surface to stand on"
    elif m.relation == "above":
        if "wall" not in spec.placement:
            return f"'{m.category}' is not wall-mounted"
    elif m.relation == "under":
        if not spec.walkable or spec.surface is None:
            return f"'{m.category}' must be walkable with a surface to lie under '{of}'"
    elif "floor" not in spec.placement and m.relation != "in_room":
        return f"'{m.category}' does not stand on the floor"
    return None


# ---------------------------------------------------------------------------- loading


def load_catalog(path: Path | None = None) -> Catalog:
    """Read a catalog YAML; ``None`` reads (once, then cached) the packaged catalog."""
    if path is None:
        return _packaged_catalog()
    return _load(Path(path))


@functools.lru_cache(maxsize=1)
def _packaged_catalog() -> Catalog:
    return _load(package_data_path("catalog.yaml"))


def _load(path: Path) -> Catalog:
    data = read_yaml(path)
    source = str(path)
    if not isinstance(data, dict):
        raise ConfigError(f"{source}: expected a mapping at the top level")
    try:
        return Catalog.model_validate(data)
    except ValidationError as exc:
        first = exc.errors()[0]
        if not first["loc"] and first["type"] == "value_error":
            # Cross-reference problems already name their field.
            raise ConfigError(f"{source}: {first['ctx']['error']}") from exc
        raise ConfigError(format_validation_error(exc, source)) from exc


def color_distance(a: tuple[float, float, float], b: tuple[float, float, float]) -> float:
    """Euclidean distance between two RGB colours (used to keep the palette readable)."""
    return math.dist(a, b)
