"""Generation benchmark: seconds per house for house generation and for its episodes.

Per house: ``generate_house`` (program, floorplan, doors, furniture, reachability check),
then what a dataset build adds: the navmesh, goals with view points and the episodes
(``episodes_per_house`` of the dataset's ``val`` split). Goal (issue 2): <= 2 s per house.
Run pinned to one core::

    taskset -c 1 python benchmarks/bench_generation.py --houses 12
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from sernav.sim.catalog import load_catalog
from sernav.sim.dataset import load_dataset_config
from sernav.sim.episodes import build_goals, sample_episodes
from sernav.sim.generator import generate_house
from sernav.sim.navmesh import NavGrid
from sernav.sim.scene import Scene


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dataset", default="hm3d-like")
    parser.add_argument("--houses", type=int, default=12)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    cfg = load_dataset_config(args.dataset).config
    catalog = load_catalog()
    categories = sorted(catalog.vocabulary(cfg.vocabulary))
    per_house = cfg.splits["val"].episodes_per_house
    generate_house(cfg.houses, args.seed + 10_000, "warmup", catalog)  # imports, caches
    house_s: list[float] = []
    episode_s: list[float] = []
    stats: list[tuple[int, int, float]] = []
    for i in range(args.houses):
        t0 = time.perf_counter()
        house = generate_house(cfg.houses, args.seed + i, f"bench_{i}", catalog)
        t1 = time.perf_counter()
        scene = Scene(house, catalog)
        grid = NavGrid.from_scene(scene)
        goals = build_goals(scene, grid, categories, cfg.episodes)
        episodes = sample_episodes(
            scene,
            f"houses/{house.id}.json.gz",
            grid,
            goals,
            per_house,
            np.random.default_rng(i),
            cfg.episodes,
            id_prefix=f"{house.id}_",
        )
        t2 = time.perf_counter()
        house_s.append(t1 - t0)
        episode_s.append(t2 - t1)
        stats.append((len(house.rooms), len(house.objects), float(house.metadata["area_m2"])))
        print(
            f"house {i:2d}: {len(house.rooms):2d} rooms {stats[-1][2]:6.1f} m^2 "
            f"{len(house.objects):3d} objects {len(episodes):2d} episodes  "
            f"house {t1 - t0:5.2f} s  episodes {t2 - t1:5.2f} s"
        )
    total = np.asarray(house_s) + np.asarray(episode_s)
    print(
        f"{args.dataset}, {args.houses} houses: median house {np.median(house_s):.2f} s, "
        f"episodes {np.median(episode_s):.2f} s, total {np.median(total):.2f} s/house "
        f"(max {total.max():.2f} s); mean {np.mean([s[0] for s in stats]):.1f} rooms, "
        f"{np.mean([s[2] for s in stats]):.0f} m^2, {np.mean([s[1] for s in stats]):.0f} objects"
    )


if __name__ == "__main__":
    main()
