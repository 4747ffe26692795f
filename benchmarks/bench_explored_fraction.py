"""Explored fraction around a SER-Nav hypothesis node: median us per call, cached disc
against the disc built on every call.

``explored_fraction`` (``sernav.policy.sernav.agent``) is called for every hypothesis node
on every step (the falsification test of ``decision.py``), with the same radius each time;
it slices a disc built once per radius. The reference builds the disc on every call (the
code before, identical output). The map is the default 0.05 m grid of a 40 x 40 m house,
half explored; centres inside the map and near its border. Run::

    taskset -c 0 python benchmarks/bench_explored_fraction.py
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from sernav.geometry import GridSpec
from sernav.policy.sernav.agent import explored_fraction

Fraction = Callable[[NDArray[np.uint8], GridSpec, tuple[float, float], float], float]


def built_per_call(
    explored: NDArray[np.uint8], spec: GridSpec, center: tuple[float, float], radius: float
) -> float:
    r_cells = int(np.ceil(radius / spec.resolution))
    c = spec.to_cell(np.asarray(center, dtype=np.float64))[0]
    r0, r1 = max(int(c[0]) - r_cells, 0), min(int(c[0]) + r_cells + 1, spec.shape[0])
    c0, c1 = max(int(c[1]) - r_cells, 0), min(int(c[1]) + r_cells + 1, spec.shape[1])
    if r0 >= r1 or c0 >= c1:
        return 0.0
    rows = np.arange(r0, r1)[:, None] - int(c[0])
    cols = np.arange(c0, c1)[None, :] - int(c[1])
    disc = rows**2 + cols**2 <= r_cells**2
    total = int(disc.sum())
    if total == 0:
        return 0.0
    return float((explored[r0:r1, c0:c1][disc] > 0).sum()) / total


def median_us(
    fn: Fraction,
    explored: NDArray[np.uint8],
    spec: GridSpec,
    centres: list[tuple[float, float]],
    radius: float,
    repeats: int,
) -> float:
    times = []
    for _ in range(repeats):
        start = time.process_time()
        for centre in centres:
            fn(explored, spec, centre, radius)
        times.append((time.process_time() - start) / len(centres))
    return 1e6 * statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=50)
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    spec = GridSpec(origin=(-20.0, -20.0), resolution=0.05, shape=(800, 800))
    explored = (rng.random(spec.shape) < 0.5).astype(np.uint8)
    inside = [(float(x), float(y)) for x, y in rng.uniform(-15.0, 15.0, size=(50, 2))]
    border = [(float(x), -19.5) for x in rng.uniform(-15.0, 15.0, size=50)]
    print("| radius (m) | centres | built per call (us) | cached disc (us) |")
    print("|---:|---|---:|---:|")
    for radius in (1.5, 2.3):
        for name, centres in (("inside", inside), ("at the border", border)):
            for centre in centres:
                got = explored_fraction(explored, spec, centre, radius)
                assert got == built_per_call(explored, spec, centre, radius)
            before = median_us(built_per_call, explored, spec, centres, radius, args.repeats)
            after = median_us(explored_fraction, explored, spec, centres, radius, args.repeats)
            print(f"| {radius} | {name} | {before:.1f} | {after:.1f} |")


if __name__ == "__main__":
    main()
