"""Render settings and the flat shading both backends share.

The light is a fixed world-space direction, so the shade of a face depends only on its
normal: it is computed once per face here and both backends draw the same sRGB bytes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True)
class RenderSettings:
    """Clip range, lighting and background of a renderer.

    ``light_direction`` points from the scene towards the light (world frame, need not be
    unit length). Shading is half-Lambert, ``ambient + (1 - ambient) * (1 + n.l) / 2``, so
    every face orientation gets a distinct shade and walls meeting at a corner read apart.
    """

    near: float = 0.01
    far: float = 100.0
    light_direction: tuple[float, float, float] = (0.3, 0.8, 0.52)
    ambient: float = 0.35
    background_srgb: tuple[int, int, int] = (0, 0, 0)

    def __post_init__(self) -> None:
        if not 0.0 < self.near < self.far:
            raise ValueError(f"RenderSettings: need 0 < near < far, got {self.near}, {self.far}")
        if not 0.0 <= self.ambient <= 1.0:
            raise ValueError(f"RenderSettings: ambient must lie in [0, 1], got {self.ambient}")
        if float(np.linalg.norm(self.light_direction)) == 0.0:
            raise ValueError("RenderSettings: light_direction must be non-zero")


def linear_to_srgb(linear: NDArray[np.floating]) -> NDArray[np.float64]:
    """The sRGB transfer function on values in [0, 1] (clipped)."""
    x = np.clip(np.asarray(linear, dtype=np.float64), 0.0, 1.0)
    return np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1.0 / 2.4) - 0.055)


def shade_faces(
    normals: NDArray[np.floating], colors_linear: NDArray[np.floating], settings: RenderSettings
) -> NDArray[np.uint8]:
    """``(F, 3)`` unit normals and linear colours -> ``(F, 3)`` shaded sRGB bytes."""
    light = np.asarray(settings.light_direction, dtype=np.float64)
    light = light / np.linalg.norm(light)
    half_lambert = 0.5 * (1.0 + np.asarray(normals, dtype=np.float64) @ light)
    shade = settings.ambient + (1.0 - settings.ambient) * half_lambert
    srgb = linear_to_srgb(np.asarray(colors_linear, dtype=np.float64) * shade[:, None])
    return np.asarray(np.rint(srgb * 255.0), dtype=np.uint8)
