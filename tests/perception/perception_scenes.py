"""Synthetic id / depth images with an instance table, for perception tests and benchmarks.

The view is a wall (upper half, 4 m away) over a floor (lower half, nearer towards the
bottom); objects are axis-aligned pixel rectangles at a constant depth painted on top.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from sernav.perception.simulated import GroundTruthFeed, SimulatorFrame
from sernav.types import InstanceInfo, InstanceTable

H, W = 480, 640
WALL_ID, FLOOR_ID, CEILING_ID = 1, 2, 3
FIRST_OBJECT_ID = 10


@dataclass(frozen=True)
class Rect:
    """An object drawn as pixel rectangle ``[x0, x1) x [y0, y1)`` at ``depth_m``."""

    category: str
    x0: int
    y0: int
    x1: int
    y1: int
    depth_m: float

    @property
    def pixels(self) -> int:
        return (self.x1 - self.x0) * (self.y1 - self.y0)


@dataclass(frozen=True)
class View:
    semantic: NDArray[np.int32]
    depth: NDArray[np.float32]
    rgb: NDArray[np.uint8]
    table: InstanceTable

    def frame(self, episode_key: str = "scene:0", step: int = 0) -> SimulatorFrame:
        return SimulatorFrame(self.semantic, self.table, episode_key, step)

    def publish(self, feed: GroundTruthFeed, episode_key: str = "scene:0", step: int = 0) -> None:
        feed.publish(self.frame(episode_key, step))

    def object_ids(self) -> list[int]:
        return sorted(i for i, info in self.table.items() if not info.structural)


def structural_table(room_type: str = "living_room") -> InstanceTable:
    box = ((0.0, 1.0, 0.0), (1.0, 1.0, 1.0))
    return {
        WALL_ID: InstanceInfo(WALL_ID, "wall", *box, room_id=None, structural=True),
        FLOOR_ID: InstanceInfo(
            FLOOR_ID, "floor", *box, room_id=0, room_type=room_type, structural=True
        ),
        CEILING_ID: InstanceInfo(
            CEILING_ID, "ceiling", *box, room_id=0, room_type=room_type, structural=True
        ),
    }


def make_view(
    rects: list[Rect], room_type: str = "living_room", first_id: int = FIRST_OBJECT_ID
) -> View:
    """Paint ``rects`` (later ones in front) over a wall/floor background."""
    semantic = np.full((H, W), WALL_ID, dtype=np.int32)
    semantic[H // 2 :] = FLOOR_ID
    depth = np.full((H, W), 4.0, dtype=np.float32)
    rows = np.arange(H // 2, H, dtype=np.float32)
    depth[H // 2 :] = (0.9 * 4.0 * (H // 2) / np.maximum(rows - H // 2 + 1, 1.0))[:, None].clip(
        0.6, 4.0
    )
    table = structural_table(room_type)
    for k, r in enumerate(rects):
        iid = first_id + k
        semantic[r.y0 : r.y1, r.x0 : r.x1] = iid
        depth[r.y0 : r.y1, r.x0 : r.x1] = r.depth_m
        table[iid] = InstanceInfo(
            iid,
            r.category,
            (0.0, 0.5, -r.depth_m),
            (0.5, 1.0, 0.5),
            room_id=0,
            room_type=room_type,
        )
    rgb = np.zeros((H, W, 3), dtype=np.uint8)
    return View(semantic, depth, rgb, table)


def grid_of(category: str, depth_m: float, side: int = 70, count: int = 20) -> list[Rect]:
    """``count`` equal squares of ``category`` in a grid (non-overlapping, inside the image)."""
    per_row = (W - 10) // (side + 10)
    rects = []
    for k in range(count):
        r, c = divmod(k, per_row)
        x0, y0 = 10 + c * (side + 10), 10 + r * (side + 10)
        if y0 + side > H:
            raise ValueError("grid does not fit the image")
        rects.append(Rect(category, x0, y0, x0 + side, y0 + side, depth_m))
    return rects
