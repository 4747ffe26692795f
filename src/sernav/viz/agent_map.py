"""The agent's map as a picture: obstacles, explored area, frontiers, value map, objects,
trajectory and (from the simulator, for the reader only) the goal.

Map layers are indexed ``[row = x forward, col = y left]`` in the episode frame. Pictures
put forward up and left on the left, which is the map array turned by 180 degrees; this
module's :func:`to_display` / :func:`display_pixel` are the only places that do it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from sernav.geometry import GridSpec
from sernav.mapping import NavigationMap

RGBImage = NDArray[np.uint8]

UNKNOWN = (236, 236, 236)
EXPLORED = (255, 255, 255)
OBSTACLE = (60, 60, 60)
INFLATED = (190, 190, 190)
FRONTIER = (230, 120, 0)
TRAJECTORY = (30, 90, 220)
AGENT = (0, 40, 160)
GOAL = (220, 0, 0)
OBJECT = (0, 150, 60)
COMMIT = (200, 0, 200)


@dataclass(frozen=True)
class MapCrop:
    """The part of the map that is drawn and the pixels per cell."""

    r0: int
    r1: int
    c0: int
    c1: int
    scale: int

    @staticmethod
    def around(
        nav: NavigationMap, points_xy: Sequence[NDArray[np.floating]], margin_m: float = 1.0
    ) -> MapCrop:
        spec = nav.spec
        known = nav.obstacles.known
        r0, r1, c0, c1 = known.r0, known.r1, known.c0, known.c1
        pts = [np.asarray(p, dtype=np.float64).reshape(-1, 2) for p in points_xy if np.size(p)]
        if pts:
            cells = spec.to_cell(np.vstack(pts))
            r0, r1 = min(r0, int(cells[:, 0].min())), max(r1, int(cells[:, 0].max()) + 1)
            c0, c1 = min(c0, int(cells[:, 1].min())), max(c1, int(cells[:, 1].max()) + 1)
        m = int(margin_m / spec.resolution)
        r0, c0 = max(r0 - m, 0), max(c0 - m, 0)
        r1, c1 = min(r1 + m, spec.shape[0]), min(c1 + m, spec.shape[1])
        if r1 <= r0 or c1 <= c0:
            r0, r1, c0, c1 = 0, 1, 0, 1
        span = max(r1 - r0, c1 - c0)
        scale = max(1, min(4, 640 // max(span, 1)))
        return MapCrop(r0, r1, c0, c1, scale)


def fixed_crop(nav: NavigationMap, half_extent_m: float, scale: int = 1) -> MapCrop:
    """A crop of fixed size centred on the start (video frames must share one size)."""
    spec = nav.spec
    centre = spec.to_cell(np.zeros((1, 2)))[0]
    m = int(half_extent_m / spec.resolution)
    r0, c0 = max(int(centre[0]) - m, 0), max(int(centre[1]) - m, 0)
    return MapCrop(r0, min(r0 + 2 * m, spec.shape[0]), c0, min(c0 + 2 * m, spec.shape[1]), scale)


def to_display(layer: NDArray[np.generic]) -> NDArray[np.generic]:
    """Map array (rows = x forward, cols = y left) -> picture (forward up, left left)."""
    return np.ascontiguousarray(layer[::-1, ::-1])


def display_pixel(spec: GridSpec, crop: MapCrop, xy: NDArray[np.floating]) -> NDArray[np.int32]:
    """Episode-frame points ``(N, 2)`` -> picture pixels ``(N, 2)`` as cv2 ``(x, y)``."""
    cells = (np.asarray(xy, dtype=np.float64).reshape(-1, 2) - np.asarray(spec.origin)) / (
        spec.resolution
    )
    rows = (crop.r1 - cells[:, 0]) * crop.scale
    cols = (crop.c1 - cells[:, 1]) * crop.scale
    return np.stack([cols, rows], axis=1).round().astype(np.int32)


def render_agent_map(
    nav: NavigationMap,
    trajectory_xy: NDArray[np.floating],
    crop: MapCrop,
    objects_xy: NDArray[np.floating] | None = None,
    goal_xy: NDArray[np.floating] | None = None,
    commit_xy: NDArray[np.floating] | None = None,
    value_alpha: float = 0.6,
) -> RGBImage:
    """The map picture (uint8 RGB)."""
    sl = (slice(crop.r0, crop.r1), slice(crop.c0, crop.c1))
    om = nav.obstacles
    img = np.empty((crop.r1 - crop.r0, crop.c1 - crop.c0, 3), dtype=np.float32)
    img[:] = UNKNOWN
    explored = om.explored[sl] > 0
    img[explored] = EXPLORED
    value = nav.values.value[sl]
    conf = nav.values.confidence[sl] > 0
    if bool(conf.any()):
        vmax = max(float(value[conf].max()), 1e-6)
        heat = cv2.applyColorMap(
            np.clip(value / vmax * 255, 0, 255).astype(np.uint8), cv2.COLORMAP_VIRIDIS
        )[:, :, ::-1].astype(np.float32)
        blend = conf & explored
        img[blend] = (1 - value_alpha) * img[blend] + value_alpha * heat[blend]
    img[(om.inflated[sl] > 0) & explored] = INFLATED
    img[om.obstacle[sl] > 0] = OBSTACLE
    img[nav.frontier_map.cells[sl] > 0] = FRONTIER
    pic: NDArray[np.uint8] = np.ascontiguousarray(to_display(img.astype(np.uint8)), dtype=np.uint8)
    if crop.scale > 1:
        pic = np.ascontiguousarray(
            cv2.resize(pic, None, fx=crop.scale, fy=crop.scale, interpolation=cv2.INTER_NEAREST),
            dtype=np.uint8,
        )
    spec = nav.spec
    traj = np.asarray(trajectory_xy, dtype=np.float64).reshape(-1, 2)
    if traj.shape[0] >= 2:
        cv2.polylines(pic, [display_pixel(spec, crop, traj)], False, TRAJECTORY, 2, cv2.LINE_AA)
    if objects_xy is not None:
        for p in display_pixel(spec, crop, objects_xy):
            cv2.circle(pic, (int(p[0]), int(p[1])), 4, OBJECT, -1, cv2.LINE_AA)
    if goal_xy is not None and np.size(goal_xy):
        for p in display_pixel(spec, crop, goal_xy):
            cv2.drawMarker(pic, (int(p[0]), int(p[1])), GOAL, cv2.MARKER_TILTED_CROSS, 9, 2)
    if commit_xy is not None:
        p = display_pixel(spec, crop, commit_xy)[0]
        cv2.circle(pic, (int(p[0]), int(p[1])), 7, COMMIT, 2, cv2.LINE_AA)
    if traj.shape[0]:
        p = display_pixel(spec, crop, traj[-1:])[0]
        cv2.circle(pic, (int(p[0]), int(p[1])), 5, AGENT, -1, cv2.LINE_AA)
    return pic


def legend_strip(width: int) -> RGBImage:
    """A one-line legend for the map picture."""
    strip = np.full((22, width, 3), 255, dtype=np.uint8)
    items = [
        ("obstacle", OBSTACLE), ("frontier", FRONTIER), ("path", TRAJECTORY),
        ("objects", OBJECT), ("goal", GOAL), ("commit", COMMIT),
    ]  # fmt: skip
    x = 4
    for name, color in items:
        cv2.rectangle(strip, (x, 6), (x + 10, 16), color, -1)
        cv2.putText(strip, name, (x + 14, 16), cv2.FONT_HERSHEY_SIMPLEX, 0.4, (0, 0, 0), 1)
        x += 16 + 8 * len(name) + 10
        if x > width - 40:
            break
    return strip
