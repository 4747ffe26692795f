"""Env step benchmark: median milliseconds per ``env.step`` at 640x480, rendering included.

Each step applies a random action (forward, left, right) and returns the full observation
dict (rgb, normalized depth, semantic ids, gps, compass) with the metrics updated. Run, for
one core::

    LP_NUM_THREADS=1 taskset -c 1 python benchmarks/bench_env.py

Episodes come from the hm3d-like val-mini split (built into the user cache on first use).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from sernav.sim import make_env
from sernav.sim.env import EnvConfig
from sernav.sim.render import RendererUnavailableError


def bench(backend: str, steps: int, width: int, height: int, seed: int) -> tuple[float, float]:
    config = EnvConfig(width=width, height=height, renderer=backend)  # type: ignore[arg-type]
    env = make_env("hm3d-like", "val-mini", config=config)
    rng = np.random.default_rng(seed)
    times: list[float] = []
    episode = 0
    try:
        env.reset(episode_index=episode)
        for _ in range(3):  # warm-up: shader compilation, first-touch allocations
            env.step(int(rng.choice([1, 2, 3])))
        while len(times) < steps:
            if env.episode_over:
                episode = (episode + 1) % len(env.episodes)
                env.reset(episode_index=episode)
            action = int(rng.choice([1, 1, 2, 3]))
            t0 = time.perf_counter()
            env.step(action)
            times.append(time.perf_counter() - t0)
    finally:
        env.close()
    ms = 1000.0 * np.asarray(times)
    return float(np.median(ms)), float(np.percentile(ms, 90))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--gl-steps", type=int, default=300)
    parser.add_argument("--raster-steps", type=int, default=40)
    parser.add_argument("--width", type=int, default=640)
    parser.add_argument("--height", type=int, default=480)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    for backend, steps in (("gl", args.gl_steps), ("raster", args.raster_steps)):
        try:
            median, p90 = bench(backend, steps, args.width, args.height, args.seed)
        except RendererUnavailableError as exc:
            print(f"{backend:6s} {args.width}x{args.height}: unavailable: {exc}")
            continue
        print(
            f"{backend:6s} {args.width}x{args.height}: env.step median {median:7.2f} ms  "
            f"p90 {p90:7.2f} ms  ({steps} steps)"
        )


if __name__ == "__main__":
    main()
