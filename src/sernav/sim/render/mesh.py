"""Oriented boxes -> faces (quads) and triangles, in one fixed order both backends use.

Box ``b`` owns faces ``6 b .. 6 b + 5`` (+x, -x, +y, -y, +z, -z); each face's corners run
counter-clockwise seen from outside, and its triangles are ``(0, 1, 2)`` and ``(0, 2, 3)``.
A box is rotated by its yaw about ``+y`` exactly as :meth:`sernav.sim.house.Box.footprint`
rotates it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from sernav.sim.scene import RenderGeometry

# Per face: outward axis and sign, then two tangent axes (t1, t2) with t1 x t2 = normal, so
# corners (-,-), (+,-), (+,+), (-,+) in (t1, t2) run counter-clockwise seen from outside.
_FACE_AXES: tuple[tuple[int, float, int, int], ...] = (
    (0, +1.0, 1, 2),  # +x: y cross z = +x
    (0, -1.0, 2, 1),  # -x: z cross y = -x
    (1, +1.0, 2, 0),  # +y: z cross x = +y
    (1, -1.0, 0, 2),  # -y: x cross z = -y
    (2, +1.0, 0, 1),  # +z: x cross y = +z
    (2, -1.0, 1, 0),  # -z: y cross x = -z
)
_QUAD = ((-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0))


def _unit_faces() -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Corners ``(6, 4, 3)`` of the cube ``[-1, 1]^3`` and outward normals ``(6, 3)``."""
    corners = np.zeros((6, 4, 3), dtype=np.float64)
    normals = np.zeros((6, 3), dtype=np.float64)
    for f, (axis, sign, t1, t2) in enumerate(_FACE_AXES):
        normals[f, axis] = sign
        for c, (a, b) in enumerate(_QUAD):
            corners[f, c, axis] = sign
            corners[f, c, t1] = a
            corners[f, c, t2] = b
    return corners, normals


_UNIT_CORNERS, _UNIT_NORMALS = _unit_faces()


@dataclass(frozen=True)
class BoxFaces:
    """All box faces as flat arrays: ``corners`` ``(F, 4, 3)`` world metres, ``normals``
    ``(F, 3)`` unit outward, ``offsets`` ``(F,)`` plane offsets (``normal . x = offset``),
    ``colors`` ``(F, 3)`` linear RGB, ``ids`` ``(F,)`` int32 instance ids."""

    corners: NDArray[np.float64]
    normals: NDArray[np.float64]
    offsets: NDArray[np.float64]
    colors: NDArray[np.float64]
    ids: NDArray[np.int32]

    def __len__(self) -> int:
        return int(self.ids.shape[0])


def _yaw_rotations(yaws: NDArray[np.float64]) -> NDArray[np.float64]:
    """``(N, 3, 3)`` rotations about ``+y`` (x' = c x + s z, z' = -s x + c z)."""
    c, s = np.cos(yaws), np.sin(yaws)
    rot = np.zeros((yaws.shape[0], 3, 3), dtype=np.float64)
    rot[:, 0, 0] = c
    rot[:, 0, 2] = s
    rot[:, 1, 1] = 1.0
    rot[:, 2, 0] = -s
    rot[:, 2, 2] = c
    return rot


def validate_geometry(geometry: RenderGeometry) -> None:
    """Raise ``ValueError`` unless the geometry arrays have consistent shapes and sane values."""
    n = len(geometry)
    shapes = {
        "centers": (geometry.centers.shape, (n, 3)),
        "sizes": (geometry.sizes.shape, (n, 3)),
        "yaws": (geometry.yaws.shape, (n,)),
        "colors": (geometry.colors.shape, (n, 3)),
        "ids": (geometry.ids.shape, (n,)),
    }
    for name, (got, want) in shapes.items():
        if got != want:
            raise ValueError(f"RenderGeometry.{name}: shape {got}, expected {want}")
    if n and (np.any(geometry.sizes <= 0.0) or np.any(geometry.ids <= 0)):
        raise ValueError("RenderGeometry: sizes must be positive and ids >= 1")


def box_faces(geometry: RenderGeometry) -> BoxFaces:
    """The six faces of every box, in box order."""
    validate_geometry(geometry)
    centers = np.asarray(geometry.centers, dtype=np.float64)
    half = 0.5 * np.asarray(geometry.sizes, dtype=np.float64)
    rot = _yaw_rotations(np.asarray(geometry.yaws, dtype=np.float64))
    local = _UNIT_CORNERS[None, :, :, :] * half[:, None, None, :]  # (N, 6, 4, 3)
    corners = np.einsum("nij,nfcj->nfci", rot, local) + centers[:, None, None, :]
    normals = np.einsum("nij,fj->nfi", rot, _UNIT_NORMALS)
    n = len(geometry)
    corners = corners.reshape(6 * n, 4, 3)
    normals = normals.reshape(6 * n, 3)
    return BoxFaces(
        corners=corners,
        normals=normals,
        offsets=np.einsum("fi,fi->f", normals, corners[:, 0, :]),
        colors=np.repeat(np.asarray(geometry.colors, dtype=np.float64), 6, axis=0),
        ids=np.repeat(np.asarray(geometry.ids, dtype=np.int32), 6),
    )


def face_triangles(faces: BoxFaces) -> NDArray[np.float64]:
    """``(2 F, 3, 3)`` triangle vertices, two per face, counter-clockwise seen from outside."""
    c = faces.corners
    tris = np.stack([c[:, [0, 1, 2], :], c[:, [0, 2, 3], :]], axis=1)
    return np.asarray(tris.reshape(-1, 3, 3))
