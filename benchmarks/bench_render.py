"""Renderer benchmark: median milliseconds per frame (rgb + depth + ids) for each backend.

Goal (issue 2): GL at 640x480 <= 15 ms median on one core. Run, for one core::

    LP_NUM_THREADS=1 taskset -c 0 python benchmarks/bench_render.py

and without ``taskset`` / with ``LP_NUM_THREADS=2`` for two cores. (``LP_NUM_THREADS`` is
Mesa llvmpipe's rasteriser thread count; it is set on the command line only.)

The scene is a generated house when ``sernav.sim.generator.generate_house`` is available,
else the synthetic house of :mod:`sernav.sim.render.demo_scene`; the scene used is printed.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from sernav.geometry import CameraIntrinsics
from sernav.sim.render import RendererUnavailableError, make_renderer
from sernav.sim.render.demo_scene import demo_house
from sernav.sim.scene import RenderGeometry

Pose = tuple[tuple[float, float, float], float, float]


def generated_geometry(seed: int) -> tuple[str, RenderGeometry, tuple[float, float, float, float]]:
    from sernav.sim.catalog import load_catalog
    from sernav.sim.generator import HouseGenConfig, generate_house
    from sernav.sim.scene import Scene

    house = generate_house(HouseGenConfig(), seed, f"bench_{seed}")
    scene = Scene(house, load_catalog())
    return f"generated house {house.id}", scene.geometry, house.bounds()


def demo_geometry(seed: int) -> tuple[str, RenderGeometry, tuple[float, float, float, float]]:
    from sernav.sim.render.demo_scene import demo_geometry as build

    return f"demo house (seed {seed})", build(seed=seed), demo_house(seed=seed).bounds()


def scene(seed: int) -> tuple[str, RenderGeometry, tuple[float, float, float, float]]:
    try:
        return generated_geometry(seed)
    except (ImportError, AttributeError, TypeError) as exc:
        name, geometry, bounds = demo_geometry(seed)
        return f"{name}; generator not usable ({type(exc).__name__}: {exc})", geometry, bounds


def poses(bounds: tuple[float, float, float, float], count: int, seed: int) -> list[Pose]:
    """Eye-height poses spread over the house, turning through every heading."""
    x0, z0, x1, z1 = bounds
    rng = np.random.default_rng(seed)
    return [
        (
            (float(rng.uniform(x0 + 0.5, x1 - 0.5)), 0.88, float(rng.uniform(z0 + 0.5, z1 - 0.5))),
            float(i * 2.0 * math.pi / count),
            0.0,
        )
        for i in range(count)
    ]


def bench(
    backend: str, geometry: RenderGeometry, intr: CameraIntrinsics, frames: list[Pose]
) -> tuple[float, float] | str:
    try:
        renderer = make_renderer(geometry, intr, backend=backend)  # type: ignore[arg-type]
    except RendererUnavailableError as exc:
        return f"unavailable: {exc}"
    with renderer:
        for pose in frames[:3]:  # warm-up: shader compilation, first-touch allocations
            renderer.render(*pose)
        times = []
        for pose in frames:
            t0 = time.perf_counter()
            renderer.render(*pose)
            times.append(time.perf_counter() - t0)
    ms = 1000.0 * np.asarray(times)
    return float(np.median(ms)), float(np.percentile(ms, 90))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--gl-frames", type=int, default=200)
    parser.add_argument("--raster-frames", type=int, default=20)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    name, geometry, bounds = scene(args.seed)
    print(f"scene: {name}, {len(geometry)} boxes")
    for width, height in ((640, 480), (320, 240)):
        intr = CameraIntrinsics(width, height, 79.0)
        for backend, count in (("gl", args.gl_frames), ("raster", args.raster_frames)):
            result = bench(backend, geometry, intr, poses(bounds, count, args.seed))
            if isinstance(result, str):
                print(f"{backend:6s} {width}x{height}: {result}")
            else:
                median, p90 = result
                print(f"{backend:6s} {width}x{height}: median {median:7.2f} ms  p90 {p90:7.2f} ms")


if __name__ == "__main__":
    main()
