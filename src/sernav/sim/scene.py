"""A loaded house ready for simulation: all instances, the instance table, render geometry."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from sernav.errors import ConfigError
from sernav.sim.catalog import Catalog
from sernav.sim.house import STRUCTURAL_CATEGORIES, House, SceneObject, structural_elements
from sernav.types import InstanceInfo, InstanceTable


@dataclass(frozen=True)
class RenderGeometry:
    """Boxes to draw, as flat arrays (one row per box; an object may own several boxes).

    ``centers`` / ``sizes`` ``(N, 3)`` world metres, ``yaws`` ``(N,)`` radians about ``+y``,
    ``colors`` ``(N, 3)`` linear RGB in [0, 1], ``ids`` ``(N,)`` int32 instance ids (>= 1).
    """

    centers: NDArray[np.float64]
    sizes: NDArray[np.float64]
    yaws: NDArray[np.float64]
    colors: NDArray[np.float64]
    ids: NDArray[np.int32]

    def __len__(self) -> int:
        return int(self.ids.shape[0])


class Scene:
    """A house plus its derived walls / floors / ceilings, with ids and colours resolved."""

    def __init__(self, house: House, catalog: Catalog) -> None:
        for i, obj in enumerate(house.objects):
            if obj.category not in catalog.categories:
                raise ConfigError(
                    f"house {house.id}: field 'objects.{i}.category': unknown category "
                    f"'{obj.category}' (not in the catalog)"
                )
        self.house = house
        first_structural = max((o.id for o in house.objects), default=0) + 1
        self.structure = tuple(structural_elements(house, first_structural))
        self.objects: tuple[SceneObject, ...] = house.objects + self.structure
        self._catalog = catalog
        room_types = {r.id: r.room_type for r in house.rooms}
        self.instance_table: InstanceTable = {
            o.id: _instance_info(o, room_types.get(o.room_id) if o.room_id is not None else None)
            for o in self.objects
        }
        self.geometry = self._build_geometry()

    def _build_geometry(self) -> RenderGeometry:
        centers: list[tuple[float, float, float]] = []
        sizes: list[tuple[float, float, float]] = []
        yaws: list[float] = []
        colors: list[tuple[float, float, float]] = []
        ids: list[int] = []
        for obj in self.objects:
            color = obj.color if obj.color is not None else self._catalog.color(obj.category)
            for part in obj.parts or (obj.box,):
                centers.append(part.center)
                sizes.append(part.size)
                yaws.append(part.yaw)
                colors.append(color)
                ids.append(obj.id)
        return RenderGeometry(
            centers=np.asarray(centers, dtype=np.float64).reshape(-1, 3),
            sizes=np.asarray(sizes, dtype=np.float64).reshape(-1, 3),
            yaws=np.asarray(yaws, dtype=np.float64),
            colors=np.asarray(colors, dtype=np.float64).reshape(-1, 3),
            ids=np.asarray(ids, dtype=np.int32),
        )

    def instances_of(self, category: str) -> list[SceneObject]:
        return [o for o in self.house.objects if o.category == category]


def _instance_info(obj: SceneObject, room_type: str | None) -> InstanceInfo:
    lo, hi = obj.box.aabb()
    center = tuple(0.5 * (a + b) for a, b in zip(lo, hi, strict=True))
    size = tuple(b - a for a, b in zip(lo, hi, strict=True))
    return InstanceInfo(
        instance_id=obj.id,
        category=obj.category,
        center=(center[0], center[1], center[2]),
        size=(size[0], size[1], size[2]),
        room_id=obj.room_id,
        room_type=room_type,
        structural=obj.category in STRUCTURAL_CATEGORIES,
    )
