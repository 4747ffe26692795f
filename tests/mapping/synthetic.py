"""Analytic depth images of a floor plus axis-aligned boxes, computed by exact ray casting.

Boxes are given in the episode frame ``(x0, y0, z0, x1, y1, z1)`` (x forward, y left, z up,
metres). Depth is the z-distance along the optical axis, as habitat-sim renders it, clipped
to ``max_depth`` (a farther hit reads ``max_depth``); rays that hit nothing read 0.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from sernav.geometry import CameraIntrinsics, Pose2D, pixel_rays

HABITAT = CameraIntrinsics(width=640, height=480, hfov_deg=79.0)
CAMERA_HEIGHT = 0.88

Box = tuple[float, float, float, float, float, float]


def render_depth(
    pose: Pose2D,
    boxes: list[Box],
    intr: CameraIntrinsics = HABITAT,
    floor: bool = True,
    max_depth: float = 5.0,
    camera_height: float = CAMERA_HEIGHT,
) -> NDArray[np.float32]:
    """Depth (m) seen from ``pose`` of a world made of a floor (z = 0) and ``boxes``."""
    xd, yd = pixel_rays(intr)
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)
    # Ray per unit of depth: forward 1, left -x/d, up y/d.
    dx = c - s * (-xd)
    dy = s + c * (-xd)
    dz = yd
    origin = np.array([pose.x, pose.y, camera_height])
    t = np.full(xd.shape, np.inf)
    if floor:
        with np.errstate(divide="ignore"):
            tf = np.where(dz < 0, -camera_height / dz, np.inf)
        t = np.minimum(t, tf)
    dirs = (dx, dy, dz)
    for box in boxes:
        lo = np.array(box[:3])
        hi = np.array(box[3:])
        t_near = np.zeros(xd.shape)
        t_far = np.full(xd.shape, np.inf)
        for k in range(3):
            dk = dirs[k]
            with np.errstate(divide="ignore", invalid="ignore"):
                t1 = (lo[k] - origin[k]) / dk
                t2 = (hi[k] - origin[k]) / dk
            parallel = dk == 0
            inside = (origin[k] >= lo[k]) & (origin[k] <= hi[k])
            a = np.where(parallel, np.where(inside, -np.inf, np.inf), np.minimum(t1, t2))
            b = np.where(parallel, np.where(inside, np.inf, -np.inf), np.maximum(t1, t2))
            t_near = np.maximum(t_near, a)
            t_far = np.minimum(t_far, b)
        hit = (t_near <= t_far) & (t_far > 0)
        t = np.where(hit & (t_near < t), t_near, t)
    depth = np.where(np.isfinite(t), np.minimum(t, max_depth), 0.0)
    return depth.astype(np.float32)


def room_boxes(x0: float, y0: float, x1: float, y1: float, thickness: float = 0.1) -> list[Box]:
    """Four walls 2.5 m high enclosing the rectangle [x0, x1] x [y0, y1] (inner faces)."""
    t, h = thickness, 2.5
    return [
        (x0 - t, y0 - t, 0.0, x0, y1 + t, h),
        (x1, y0 - t, 0.0, x1 + t, y1 + t, h),
        (x0 - t, y0 - t, 0.0, x1 + t, y0, h),
        (x0 - t, y1, 0.0, x1 + t, y1 + t, h),
    ]
