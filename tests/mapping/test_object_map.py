"""Object points from mask x depth: on the object, background dropped, accumulated per label."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree
from tests.mapping.synthetic import CAMERA_HEIGHT, HABITAT, render_depth

from sernav.geometry import Pose2D, camera_to_episode, depth_to_camera_points
from sernav.mapping import DepthConfig, NavigationMap, ObjectMapConfig, ObjectPointMap
from sernav.mapping.object_map import (
    largest_cluster,
    object_points,
    remove_radius_outliers,
    voxel_unique,
)

BOX = (2.0, -0.3, 0.0, 2.5, 0.3, 0.8)
WALL = (4.0, -10.0, 0.0, 4.1, 10.0, 2.5)


def box_mask(pose: Pose2D) -> tuple[np.ndarray, np.ndarray]:
    with_box = render_depth(pose, [BOX, WALL])
    without = render_depth(pose, [WALL])
    return with_box < without - 1e-4, with_box


def inside_box(points: np.ndarray, tol: float = 0.02) -> np.ndarray:
    lo = np.array(BOX[:3]) - tol
    hi = np.array(BOX[3:]) + tol
    return np.asarray(np.all((points >= lo) & (points <= hi), axis=1))


def test_points_lie_on_the_object() -> None:
    nav = NavigationMap(HABITAT)
    pose = Pose2D(0.0, 0.2, 0.1)
    mask, depth = box_mask(pose)
    pts = nav.add_object("chair", mask, depth, pose)
    assert pts.shape[0] >= 100
    assert bool(inside_box(pts).all())
    assert nav.objects.labels() == ["chair"]


def test_sloppy_mask_background_is_removed() -> None:
    nav = NavigationMap(HABITAT)
    pose = Pose2D(0.0, 0.0, 0.0)
    mask, depth = box_mask(pose)
    # The mask bleeds 6 px around the box (onto the wall behind) and has a blob on the wall.
    import cv2

    sloppy = cv2.dilate(mask.astype(np.uint8), np.ones((13, 13), np.uint8)) > 0
    sloppy[100:120, 20:60] = True
    pts = nav.add_object("chair", sloppy, depth, pose)
    assert pts.shape[0] > 0
    assert bool(inside_box(pts).all())


def test_empty_or_far_masks_give_nothing() -> None:
    nav = NavigationMap(HABITAT)
    pose = Pose2D(0.0, 0.0, 0.0)
    depth = np.full((480, 640), 5.0, dtype=np.float32)  # all at max range
    mask = np.ones((480, 640), dtype=bool)
    assert nav.add_object("sofa", mask, depth, pose).shape == (0, 3)
    assert nav.add_object("sofa", np.zeros_like(mask), depth, pose).shape == (0, 3)
    assert nav.objects.labels() == []
    assert nav.objects.nearest("sofa", np.zeros(2)) is None


def test_object_point_map_accumulates_per_label() -> None:
    opm = ObjectPointMap(ObjectMapConfig(voxel_m=0.1))
    a = np.array([[1.0, 0.0, 0.5], [1.01, 0.0, 0.5], [2.0, 1.0, 0.5]])
    opm.add("tv", a)
    assert opm.points("tv").shape == (2, 3)  # two points share a voxel
    opm.add("tv", np.array([[3.0, 0.0, 0.2]]))
    opm.add("bed", np.array([[0.0, -2.0, 0.4]]))
    assert opm.labels() == ["bed", "tv"]
    found = opm.nearest("tv", np.array([2.9, 0.1]))
    assert found is not None
    point, dist = found
    np.testing.assert_allclose(point, [3.0, 0.0, 0.2])
    assert dist == pytest.approx(math.hypot(0.1, 0.1))
    opm.remove("tv")
    assert opm.labels() == ["bed"]
    opm.clear()
    assert opm.labels() == []


def test_cluster_helpers() -> None:
    rng = np.random.default_rng(0)
    blob = rng.normal(0.0, 0.03, size=(50, 3))
    far = np.array([[5.0, 5.0, 5.0]])
    pts = np.vstack([blob, far, blob[:5] + 2.0])
    np.testing.assert_array_equal(largest_cluster(pts, 0.2), blob)
    kept = remove_radius_outliers(pts, 0.1, 3)
    assert not bool((np.abs(kept - far) < 1e-9).all(axis=1).any())
    assert voxel_unique(np.zeros((0, 3)), 0.05).shape == (0, 3)


# ------------------------------------------------ same points as the whole-image lifting


def _searched_radius_outliers(points: np.ndarray, radius: float, min_neighbors: int) -> np.ndarray:
    """The outlier test as first written: a k-nearest search for every point."""
    if points.shape[0] == 0 or min_neighbors <= 0:
        return points
    if points.shape[0] <= min_neighbors:
        return points[:0]
    dist, _ = cKDTree(points).query(points, k=min_neighbors + 1, distance_upper_bound=radius)
    return points[np.asarray(dist)[:, -1] <= radius]


def _whole_image_object_points(
    mask: np.ndarray, depth: np.ndarray, pose: Pose2D, config: ObjectMapConfig
) -> np.ndarray:
    """The lifting as first written: erode, sample and lift on the whole image, voxels by
    ``np.unique(axis=0)``. The faster code must give the same points, bit for bit."""
    intr, dc = HABITAT, DepthConfig()
    m = cv2.erode(mask.astype(np.uint8), np.ones((3, 3), np.uint8), iterations=5)
    d = depth.astype(np.float64)
    usable = (m > 0) & (d > 0.0) & (d < dc.max_depth - dc.max_range_tolerance)
    flat = np.flatnonzero(usable)
    if flat.size == 0:
        return np.zeros((0, 3))
    if flat.size > config.max_points:
        flat = flat[np.linspace(0, flat.size - 1, config.max_points).astype(np.int64)]
    sample = np.zeros(usable.size, dtype=bool)
    sample[flat] = True
    cam = depth_to_camera_points(d, intr, sample.reshape(usable.shape))
    points = camera_to_episode(cam, pose, CAMERA_HEIGHT)
    points = _searched_radius_outliers(
        points, config.outlier_radius_m, config.outlier_min_neighbors
    )
    if points.shape[0] <= 1:
        cluster = points
    else:
        side = 0.5 * config.cluster_eps_m
        uniq, inverse = np.unique(
            np.floor(points / side).astype(np.int64), axis=0, return_inverse=True
        )
        inverse = inverse.reshape(-1)
        pairs = cKDTree((uniq + 0.5) * side).query_pairs(
            config.cluster_eps_m, output_type="ndarray"
        )
        n = uniq.shape[0]
        graph = coo_matrix((np.ones(pairs.shape[0]), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
        labels = connected_components(graph, directed=False)[1][inverse]
        counts = np.bincount(labels)
        best = labels[np.flatnonzero(counts[labels] == counts.max())[0]]
        cluster = points[labels == best]
    if cluster.shape[0] < config.min_cluster_points:
        return np.zeros((0, 3))
    return cluster


@settings(max_examples=40)
@given(
    rect=st.tuples(
        st.integers(-40, 640), st.integers(-40, 480), st.integers(1, 400), st.integers(1, 300)
    ),
    seed=st.integers(0, 2**31 - 1),
    far=st.floats(0.0, 0.5),
)
def test_lifting_a_box_of_the_image_gives_the_whole_images_points(
    rect: tuple[int, int, int, int], seed: int, far: float
) -> None:
    rng = np.random.default_rng(seed)
    intr = HABITAT
    x, y, w, h = rect
    mask = np.zeros((intr.height, intr.width), dtype=bool)
    mask[max(y, 0) : max(y + h, 0), max(x, 0) : max(x + w, 0)] = True  # may touch the border
    mask &= rng.random(mask.shape) > 0.05  # holes, as real masks have
    depth = rng.uniform(0.6, 4.0, size=mask.shape).astype(np.float32)
    depth[rng.random(mask.shape) < 0.05] = 0.0  # no hit
    depth[rng.random(mask.shape) < far] = DepthConfig().max_depth  # max range
    pose = Pose2D(float(rng.uniform(-3, 3)), float(rng.uniform(-3, 3)), float(rng.uniform(-3, 3)))
    config = ObjectMapConfig()
    got = object_points(mask, depth, pose, intr, CAMERA_HEIGHT, DepthConfig(), config)
    np.testing.assert_array_equal(got, _whole_image_object_points(mask, depth, pose, config))


@given(
    points=st.lists(
        st.tuples(*(st.floats(-50.0, 50.0, allow_nan=False),) * 3), min_size=1, max_size=60
    ),
    voxel=st.sampled_from([0.05, 0.1, 0.37]),
)
def test_voxel_unique_keeps_the_first_point_of_each_voxel(
    points: list[tuple[float, float, float]], voxel: float
) -> None:
    pts = np.asarray(points, dtype=np.float64)
    _, first = np.unique(np.floor(pts / voxel).astype(np.int64), axis=0, return_index=True)
    np.testing.assert_array_equal(voxel_unique(pts, voxel), pts[np.sort(first)])


@settings(max_examples=80)
@given(
    seed=st.integers(0, 2**31 - 1),
    dense=st.integers(0, 1500),
    sparse=st.integers(0, 60),
    spread=st.sampled_from([0.01, 0.05, 0.2, 1.0]),
    radius=st.sampled_from([0.05, 0.1, 0.25]),
    min_neighbors=st.integers(0, 6),
)
def test_radius_outliers_decided_by_voxels_are_those_of_the_search(
    seed: int, dense: int, sparse: int, spread: float, radius: float, min_neighbors: int
) -> None:
    rng = np.random.default_rng(seed)
    surface = rng.uniform(0.0, 0.6, size=(dense, 2))
    cloud = np.column_stack([surface, rng.normal(0.0, spread * 0.05, dense)])
    lonely = rng.uniform(-2.0, 2.0, size=(sparse, 3)) * spread * 5.0
    # Duplicates and points on voxel faces, where floor() and the distance test meet.
    side = radius / math.sqrt(3.0)
    lattice = np.round(rng.uniform(-3, 3, size=(sparse, 3))) * side
    # Clumps of a few points, narrower and wider than a voxel: where a voxel's count and
    # the search can disagree (too few points, or a voxel too large).
    size = int(rng.integers(1, min_neighbors + 3))
    centres = np.repeat(rng.uniform(-30, 30, size=(sparse, 1, 3)), size, axis=1)
    width = rng.choice([0.5, 1.0, 1.5, 2.0], size=(sparse, 1, 1))
    clumps = (centres + width * rng.uniform(0, 1, size=centres.shape)).reshape(-1, 3) * side
    pts = np.vstack([cloud, lonely, cloud[: sparse // 2], lattice, clumps])
    pts = pts + rng.uniform(-50, 50, 3)
    pts = pts[rng.permutation(pts.shape[0])]
    np.testing.assert_array_equal(
        remove_radius_outliers(pts, radius, min_neighbors),
        _searched_radius_outliers(pts, radius, min_neighbors),
    )
