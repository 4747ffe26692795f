"""Object points from mask x depth: on the object, background dropped, accumulated per label."""

from __future__ import annotations

import math

import numpy as np
import pytest
from tests.mapping.synthetic import HABITAT, render_depth

from sernav.geometry import Pose2D
from sernav.mapping import NavigationMap, ObjectMapConfig, ObjectPointMap
from sernav.mapping.object_map import largest_cluster, remove_radius_outliers, voxel_unique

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
