"""Radius-outlier removal of one lifted detection: median ms, voxel-decided against searched.

``remove_radius_outliers`` (``sernav.mapping.object_map``) decides most points of a dense
cloud by the count of their voxel (side ``radius / sqrt 3``) and searches a KD-tree only
for the rest; the reference here searches for every point (the code before, identical
output). The clouds are what a detection mask lifts to: ``n`` points on a 0.6 x 0.6 m
patch of a surface with 1 cm of depth noise (``max_points`` is 2000), plus 1% scattered
points. Run::

    taskset -c 0 python benchmarks/bench_outliers.py
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from sernav.mapping.config import ObjectMapConfig
from sernav.mapping.object_map import remove_radius_outliers


def searched(points: NDArray[np.float64], radius: float, k: int) -> NDArray[np.float64]:
    dist, _ = cKDTree(points).query(points, k=k + 1, distance_upper_bound=radius)
    return points[np.asarray(dist)[:, -1] <= radius]


def cloud(n: int, rng: np.random.Generator) -> NDArray[np.float64]:
    patch = rng.uniform(0.0, 0.6, size=(n, 2))
    surface = np.column_stack([patch[:, 0] + 2.0, patch[:, 1] + 0.3, rng.normal(3.0, 0.01, n)])
    scattered = rng.uniform(-1.0, 1.0, size=(max(n // 100, 1), 3)) + surface.mean(axis=0)
    return np.vstack([surface, scattered])


def median_ms(fn: object, points: NDArray[np.float64], repeats: int) -> float:
    config = ObjectMapConfig()
    times = []
    for _ in range(repeats):
        start = time.process_time()
        fn(points, config.outlier_radius_m, config.outlier_min_neighbors)  # type: ignore[operator]
        times.append(time.process_time() - start)
    return 1e3 * statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=50)
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    config = ObjectMapConfig()
    print("| points | searched (ms) | voxel-decided (ms) |")
    print("|---:|---:|---:|")
    for n in (250, 500, 1000, 2000):
        points = cloud(n, rng)
        r, k = config.outlier_radius_m, config.outlier_min_neighbors
        assert np.array_equal(remove_radius_outliers(points, r, k), searched(points, r, k))
        before = median_ms(searched, points, args.repeats)
        after = median_ms(remove_radius_outliers, points, args.repeats)
        print(f"| {points.shape[0]} | {before:.2f} | {after:.2f} |")


if __name__ == "__main__":
    main()
