"""Object point clouds from detection masks, per label (what the VLFM-style baselines use).

:func:`object_points` lifts one mask to episode-frame 3D points: the mask is eroded (its
edge often covers background), max-range and no-hit pixels are dropped, at most
``max_points`` pixels are sampled, radius outliers are removed and the largest cluster of
points linked closer than ``cluster_eps_m`` is kept. :class:`ObjectPointMap` accumulates
such clouds per label, one point per voxel.
"""

from __future__ import annotations

import math

import cv2
import numpy as np
from numpy.typing import NDArray
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from sernav.geometry import (
    CameraIntrinsics,
    Pose2D,
    camera_to_episode,
    pixels_to_camera_points,
)
from sernav.mapping.config import DepthConfig, ObjectMapConfig

FloatArray = NDArray[np.float64]

_SQUARE = np.ones((3, 3), dtype=np.uint8)


def object_points(
    mask: NDArray[np.bool_],
    depth_m: NDArray[np.floating],
    pose: Pose2D,
    intrinsics: CameraIntrinsics,
    camera_height: float,
    depth_config: DepthConfig,
    config: ObjectMapConfig,
) -> FloatArray:
    """Episode-frame points ``(N, 3)`` of the object under ``mask``; empty when unreliable.

    Works on the mask's bounding box (padded by the erosion), not the whole image: the
    erosion of the box equals the box of the erosion, and pixels are visited in the same
    row-major order, so the sampled pixels and points are exactly those of the whole image.
    """
    h, w = intrinsics.height, intrinsics.width
    full = np.asarray(mask, dtype=bool).reshape(h, w)
    rows = np.flatnonzero(full.any(axis=1))
    if rows.size == 0:
        return np.zeros((0, 3), dtype=np.float64)
    cols = np.flatnonzero(full.any(axis=0))
    # One pixel beyond the erosion's reach, so that every eroded pixel of the box sees the
    # same neighbourhood as in the whole image (cv2 never erodes from the image border).
    pad = config.mask_erosion_iterations + 1
    r0, r1 = max(int(rows[0]) - pad, 0), min(int(rows[-1]) + pad + 1, h)
    c0, c1 = max(int(cols[0]) - pad, 0), min(int(cols[-1]) + pad + 1, w)
    m: NDArray[np.uint8] = full[r0:r1, c0:c1].view(np.uint8)
    if config.mask_erosion_iterations > 0:
        m = np.asarray(cv2.erode(m, _SQUARE, iterations=config.mask_erosion_iterations))
    d = np.asarray(depth_m).reshape(h, w)[r0:r1, c0:c1].astype(np.float64)
    usable = (m > 0) & (d > 0.0) & (d < depth_config.max_depth - depth_config.max_range_tolerance)
    vs, us = np.nonzero(usable)
    if vs.size == 0:
        return np.zeros((0, 3), dtype=np.float64)
    if vs.size > config.max_points:
        keep = np.linspace(0, vs.size - 1, config.max_points).astype(np.int64)
        vs, us = vs[keep], us[keep]
    cam = pixels_to_camera_points(vs + r0, us + c0, d[vs, us], intrinsics)
    points = camera_to_episode(cam, pose, camera_height)
    points = remove_radius_outliers(points, config.outlier_radius_m, config.outlier_min_neighbors)
    cluster = largest_cluster(points, config.cluster_eps_m)
    if cluster.shape[0] < config.min_cluster_points:
        return np.zeros((0, 3), dtype=np.float64)
    return cluster


def packed_keys(keys: NDArray[np.int64]) -> NDArray[np.int64]:
    """One int64 per row of integer voxel indices ``(N, 3)``, ordered as the (x, y, z)
    triples are lexicographically (so ``np.unique`` on them orders voxels as
    ``np.unique(..., axis=0)`` on the triples would, at a fraction of the cost)."""
    lo = keys.min(axis=0)
    span = keys.max(axis=0) - lo + 1
    k = keys - lo
    packed: NDArray[np.int64] = (k[:, 0] * span[1] + k[:, 1]) * span[2] + k[:, 2]
    return packed


def remove_radius_outliers(points: FloatArray, radius: float, min_neighbors: int) -> FloatArray:
    """Drop points with fewer than ``min_neighbors`` other points within ``radius``.

    A point whose voxel of side ``radius / sqrt(3)`` (shrunk by a relative 1e-6, so that
    any two points of one voxel are strictly closer than ``radius`` after rounding) holds
    at least ``min_neighbors`` other points keeps without a search; only the others are
    looked up in a KD-tree of all points. A lifted mask is dense, so most points are
    decided by their voxel, and the result is the same as searching for every point.
    """
    if points.shape[0] == 0 or min_neighbors <= 0:
        return points
    if points.shape[0] <= min_neighbors:
        return points[:0]
    side = radius / math.sqrt(3.0) * (1.0 - 1e-6)
    keys = packed_keys(np.floor(points / side).astype(np.int64))
    _, inverse, counts = np.unique(keys, return_inverse=True, return_counts=True)
    keep = counts[inverse.reshape(-1)] > min_neighbors
    undecided = np.flatnonzero(~keep)
    if undecided.size:
        # A point keeps when its min_neighbors-th nearest other point lies within the
        # radius: a k-nearest query stops there instead of counting every neighbour.
        dist, _ = cKDTree(points).query(
            points[undecided], k=min_neighbors + 1, distance_upper_bound=radius
        )
        keep[undecided] = np.asarray(dist)[:, -1] <= radius
    return points[keep]


def largest_cluster(points: FloatArray, eps: float) -> FloatArray:
    """Points of the largest single-linkage cluster (links shorter than ``eps``).

    Linking runs on occupied voxels of side ``eps / 2`` rather than on the points: any two
    points of one voxel are closer than ``eps`` (its diagonal is 0.87 ``eps``), so they are
    linked anyway, and two voxels are linked when their centres are within ``eps``. A dense
    mask of 2000 points becomes a few hundred voxels, which keeps the pair search small.
    Ties go to the cluster holding the earliest point, so the result is deterministic.
    """
    n = points.shape[0]
    if n <= 1:
        return points
    side = 0.5 * eps
    keys = np.floor(points / side).astype(np.int64)
    _, first, inverse = np.unique(packed_keys(keys), return_index=True, return_inverse=True)
    inverse = inverse.reshape(-1)
    m = first.shape[0]
    if m == 1:
        return points
    centres = (keys[first].astype(np.float64) + 0.5) * side
    pairs = cKDTree(centres).query_pairs(eps, output_type="ndarray")
    graph = coo_matrix((np.ones(pairs.shape[0]), (pairs[:, 0], pairs[:, 1])), shape=(m, m))
    _, voxel_labels = connected_components(graph, directed=False)
    labels = voxel_labels[inverse]
    counts = np.bincount(labels)
    top = counts.max()
    # Among the largest clusters, the one holding the earliest point.
    best = int(labels[np.flatnonzero(counts[labels] == top)[0]])
    return np.asarray(points[labels == best])


def voxel_unique(points: FloatArray, voxel: float) -> FloatArray:
    """One point per ``voxel``-sized cube (the first in input order)."""
    if points.shape[0] == 0:
        return points
    keys = np.floor(points / voxel).astype(np.int64)
    _, first = np.unique(packed_keys(keys), return_index=True)
    return points[np.sort(first)]


class ObjectPointMap:
    """Episode-frame point clouds keyed by label."""

    def __init__(self, config: ObjectMapConfig) -> None:
        self.config = config
        self._clouds: dict[str, FloatArray] = {}

    def add(self, label: str, points: FloatArray) -> None:
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        if pts.shape[0] == 0:
            return
        old = self._clouds.get(label)
        merged = pts if old is None else np.vstack([old, pts])
        self._clouds[label] = voxel_unique(merged, self.config.voxel_m)

    def labels(self) -> list[str]:
        return sorted(self._clouds)

    def points(self, label: str) -> FloatArray:
        """The cloud of ``label`` ``(N, 3)``; empty if never seen."""
        return self._clouds.get(label, np.zeros((0, 3), dtype=np.float64)).copy()

    def nearest(self, label: str, xy: FloatArray) -> tuple[FloatArray, float] | None:
        """Point of ``label``'s cloud nearest ``xy`` on the floor plan and its 2D distance."""
        cloud = self._clouds.get(label)
        if cloud is None:
            return None
        d = np.linalg.norm(cloud[:, :2] - np.asarray(xy, dtype=np.float64).reshape(1, 2), axis=1)
        k = int(np.argmin(d))
        return cloud[k].copy(), float(d[k])

    def remove(self, label: str) -> None:
        self._clouds.pop(label, None)

    def clear(self) -> None:
        self._clouds.clear()
