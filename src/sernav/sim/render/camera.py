"""Camera matrices for the renderers, built on :mod:`sernav.geometry`'s conventions."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from sernav.geometry import CameraIntrinsics, camera_to_world_rotation


def view_matrix(eye: tuple[float, float, float], yaw: float, pitch: float) -> NDArray[np.float64]:
    """``(4, 4)`` world -> camera transform (column vectors)."""
    rot = camera_to_world_rotation(yaw, pitch)
    view = np.eye(4, dtype=np.float64)
    view[:3, :3] = rot.T
    view[:3, 3] = -rot.T @ np.asarray(eye, dtype=np.float64)
    return view


def projection_rows_top_first(
    intrinsics: CameraIntrinsics, near: float, far: float
) -> NDArray[np.float64]:
    """OpenGL projection whose window row ``j`` is image row ``v = j`` (top row first).

    GL's window ``y`` grows upwards; negating the ``y`` row makes framebuffer row 0 the top
    image row, so a read-back needs no flip. It also mirrors the winding of every triangle,
    which the GL backend accounts for by culling with clockwise front faces.
    """
    proj = np.asarray(intrinsics.projection_matrix(near, far), dtype=np.float64)
    proj[1, :] *= -1.0
    return proj
