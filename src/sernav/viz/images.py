"""Observation images as PNG files: rgb, depth (grey) and instance ids (stable colours)."""

from __future__ import annotations

from pathlib import Path

import imageio.v3 as iio
import numpy as np
from numpy.typing import NDArray

from sernav.types import DEPTH, RGB, SEMANTIC, Observations


def colorize_ids(ids: NDArray[np.integer]) -> NDArray[np.uint8]:
    """Distinct, stable colours per instance id (0 -> black)."""
    v = np.asarray(ids, dtype=np.uint32)
    # A multiplicative hash spreads neighbouring ids over the colour cube.
    h = (v * np.uint32(2654435761)) & np.uint32(0xFFFFFF)
    rgb = np.stack([(h >> 16) & 255, (h >> 8) & 255, h & 255], axis=-1).astype(np.uint8)
    rgb[v == 0] = 0
    return rgb


def depth_to_gray(depth: NDArray[np.floating]) -> NDArray[np.uint8]:
    """Normalised depth in [0, 1] -> 8-bit grey (near dark, far bright)."""
    d = np.clip(np.asarray(depth, dtype=np.float64), 0.0, 1.0)
    return np.asarray(np.round(d * 255.0), dtype=np.uint8)


def save_observation_images(out_dir: Path, obs: Observations) -> None:
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    iio.imwrite(out_dir / "rgb.png", np.asarray(obs[RGB], dtype=np.uint8))
    iio.imwrite(
        out_dir / "depth.png", depth_to_gray(np.asarray(obs[DEPTH][..., 0], dtype=np.float32))
    )
    if SEMANTIC in obs:
        iio.imwrite(
            out_dir / "semantic.png",
            colorize_ids(np.asarray(obs[SEMANTIC][..., 0], dtype=np.int64)),
        )
