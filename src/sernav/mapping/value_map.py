"""VLFM-style value map: one score per view, spread over the cells the view saw.

Each visible cell gets the view's score with a *cone confidence* that is highest on the
optical axis: ``c = floor + (1 - floor) * cos^2(angle / (HFOV/2) * pi/2)`` (``angle`` is
the cell's horizontal bearing from the camera axis). Fusion with the stored value ``v_old``
and confidence ``c_old`` is the confidence-weighted mean

    v <- (c_old v_old + c v) / (c_old + c),     c <- (c_old^2 + c^2) / (c_old + c),

except that a cell whose new confidence is below ``low_confidence_skip`` and below
``c_old`` keeps its state. A frontier's value is the largest value within
``frontier_radius_m`` of its waypoint. Only the cells of the view's footprint are touched.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from sernav.geometry import GridSpec, Pose2D, wrap_angles
from sernav.mapping.config import ValueMapConfig
from sernav.mapping.obstacle_map import ViewFootprint

FloatArray = NDArray[np.float64]


def cone_confidence(angles: NDArray[np.floating], hfov_rad: float, floor: float) -> FloatArray:
    """Confidence of cells at horizontal bearings ``angles`` (rad) from the optical axis.

    ``cos^2(angle / (HFOV/2) * pi/2)`` remapped from [0, 1] to [floor, 1]; bearings beyond
    the half FOV get ``floor`` (they only occur on the rasterised polygon's edge).
    """
    ratio = np.minimum(np.abs(np.asarray(angles, dtype=np.float64)) / (0.5 * hfov_rad), 1.0)
    raw = np.cos(ratio * (0.5 * math.pi)) ** 2
    return np.asarray(floor + (1.0 - floor) * raw)


def fuse(
    value_old: FloatArray, conf_old: FloatArray, value_new: FloatArray, conf_new: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """VLFM's confidence-weighted fusion of one cell set (no skipping)."""
    denom = conf_old + conf_new
    safe = np.where(denom > 0.0, denom, 1.0)
    value = np.where(denom > 0.0, (conf_old * value_old + conf_new * value_new) / safe, 0.0)
    conf = np.where(denom > 0.0, (conf_old**2 + conf_new**2) / safe, 0.0)
    return np.asarray(value), np.asarray(conf)


class ValueMap:
    """Per-cell value and confidence (float32), zero where never seen."""

    def __init__(self, spec: GridSpec, hfov_rad: float, config: ValueMapConfig) -> None:
        self.spec = spec
        self.hfov_rad = hfov_rad
        self.config = config
        self.value = np.zeros(spec.shape, dtype=np.float32)
        self.confidence = np.zeros(spec.shape, dtype=np.float32)

    def update(self, score: float, pose: Pose2D, footprint: ViewFootprint) -> None:
        """Fuse one view's ``score`` into the cells it saw from ``pose``."""
        if footprint.window.empty:
            return
        rows, cols = np.nonzero(footprint.visible)
        rows = rows + footprint.window.r0
        cols = cols + footprint.window.c0
        centres = self.spec.to_point(np.stack([rows, cols], axis=1))
        bearing = np.arctan2(centres[:, 1] - pose.y, centres[:, 0] - pose.x) - pose.yaw
        conf_new = cone_confidence(
            wrap_angles(bearing), self.hfov_rad, self.config.confidence_floor
        )
        conf_old = self.confidence[rows, cols].astype(np.float64)
        value_old = self.value[rows, cols].astype(np.float64)
        value, conf = fuse(value_old, conf_old, np.full_like(conf_new, score), conf_new)
        skip = (conf_new < self.config.low_confidence_skip) & (conf_new < conf_old)
        keep = ~skip
        self.value[rows[keep], cols[keep]] = value[keep]
        self.confidence[rows[keep], cols[keep]] = conf[keep]

    def max_within(self, xy: FloatArray, radius_m: float) -> float:
        """Largest value among cells whose centre lies within ``radius_m`` of ``xy``."""
        spec = self.spec
        p = np.asarray(xy, dtype=np.float64).reshape(2)
        span = math.ceil(radius_m / spec.resolution) + 1
        centre = spec.to_cell(p.reshape(1, 2))[0]
        r0, r1 = max(int(centre[0]) - span, 0), min(int(centre[0]) + span + 1, spec.shape[0])
        c0, c1 = max(int(centre[1]) - span, 0), min(int(centre[1]) + span + 1, spec.shape[1])
        if r0 >= r1 or c0 >= c1:
            return 0.0
        dr = spec.origin[0] + (np.arange(r0, r1) + 0.5) * spec.resolution - p[0]
        dc = spec.origin[1] + (np.arange(c0, c1) + 0.5) * spec.resolution - p[1]
        disc = dr[:, None] ** 2 + dc[None, :] ** 2 <= radius_m**2
        if not bool(disc.any()):
            return (
                float(self.value[int(centre[0]), int(centre[1])])
                if spec.contains(centre.reshape(1, 2))[0]
                else 0.0
            )
        return float(self.value[r0:r1, c0:c1][disc].max())

    def values_at(self, points_xy: FloatArray, radius_m: float | None = None) -> FloatArray:
        """:meth:`max_within` for each of ``(N, 2)`` points (radius from the config if None)."""
        radius = self.config.frontier_radius_m if radius_m is None else radius_m
        pts = np.asarray(points_xy, dtype=np.float64).reshape(-1, 2)
        return np.array([self.max_within(p, radius) for p in pts], dtype=np.float64)
