"""Fast image pre-processing shared by the adapters (OpenCV, float32 NCHW out).

The transformers image processors resize with PIL or scipy and normalise in several numpy
passes (about 50 ms per 640x480 frame for GroundingDINO's 800x1066 input). These functions
do the same resize (bilinear, half-pixel centres) and normalisation with a few OpenCV calls
(``cv2.resize``, ``cv2.split``, ``cv2.addWeighted`` into the output planes);
tests compare them with the transformers processors on the same images.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float32]
UInt8Image = NDArray[np.uint8]

_INTERPOLATION = {
    "nearest": cv2.INTER_NEAREST,
    "bilinear": cv2.INTER_LINEAR,
    "bicubic": cv2.INTER_CUBIC,
    "area": cv2.INTER_AREA,
}


@dataclass(frozen=True)
class Normalization:
    """``(x / 255 - mean) / std`` per RGB channel."""

    mean: tuple[float, float, float]
    std: tuple[float, float, float]

    @staticmethod
    def of(mean: Sequence[float], std: Sequence[float]) -> Normalization:
        m = tuple(float(v) for v in mean)
        s = tuple(float(v) for v in std)
        if len(m) != 3 or len(s) != 3:
            raise ValueError(f"image mean/std must have 3 values, got {m} / {s}")
        return Normalization((m[0], m[1], m[2]), (s[0], s[1], s[2]))


def resize(rgb: UInt8Image, height: int, width: int, interpolation: str = "bilinear") -> UInt8Image:
    """Resize an ``(H, W, 3)`` uint8 image; a downscale with ``bilinear``/``bicubic`` uses
    OpenCV's area filter (PIL filters with antialiasing when it shrinks)."""
    h, w = rgb.shape[:2]
    if (h, w) == (height, width):
        return rgb
    mode = interpolation
    if (height < h or width < w) and mode in ("bilinear", "bicubic"):
        mode = "area"
    return np.asarray(
        cv2.resize(rgb, (width, height), interpolation=_INTERPOLATION[mode]), dtype=np.uint8
    )


def to_blob(rgb: UInt8Image, norm: Normalization, out: FloatArray | None = None) -> FloatArray:
    """Normalised float32 ``(3, H, W)`` of an ``(H, W, 3)`` uint8 RGB image.

    ``out`` may be a ``(3, H', W')`` buffer with ``H' >= H, W' >= W``: the image goes to its
    top-left corner, the rest is left alone (padding the caller prepared). One
    ``cv2.split`` and one ``cv2.addWeighted`` per channel (``x * a + b`` straight into the
    output plane), about four times faster than ``cv2.dnn.blobFromImage`` on one thread.
    """
    h, w = rgb.shape[:2]
    if out is None:
        out = np.empty((3, h, w), dtype=np.float32)
    planes = cv2.split(np.ascontiguousarray(rgb))
    for c in range(3):
        scale = 1.0 / (255.0 * norm.std[c])
        shift = -norm.mean[c] / norm.std[c]
        plane = out[c, :h, :w]
        res = cv2.addWeighted(planes[c], scale, planes[c], 0.0, shift, dst=plane, dtype=cv2.CV_32F)
        if not np.shares_memory(res, plane):  # an OpenCV that cannot write into the view
            plane[...] = res
    return out


def padding_value(norm: Normalization, raw: float) -> tuple[float, float, float]:
    """The normalised value of a padding pixel whose raw value (in [0, 1]) is ``raw``."""
    return (
        (raw - norm.mean[0]) / norm.std[0],
        (raw - norm.mean[1]) / norm.std[1],
        (raw - norm.mean[2]) / norm.std[2],
    )


def padded_blob(
    rgb: UInt8Image, norm: Normalization, height: int, width: int, raw_pad: float = 0.0
) -> FloatArray:
    """``to_blob`` of ``rgb`` in the top-left of a ``(3, height, width)`` padded canvas."""
    h, w = rgb.shape[:2]
    out = np.empty((3, height, width), dtype=np.float32)
    pad = padding_value(norm, raw_pad)
    for c in range(3):
        out[c, h:, :] = pad[c]
        out[c, :h, w:] = pad[c]
    return to_blob(rgb, norm, out)
