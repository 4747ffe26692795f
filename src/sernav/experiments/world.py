"""The split of an evaluation config's world, for the tools that run episodes in their
own process (``kappa-precision``, ``activation-audit``, ``bench``)."""

from __future__ import annotations

from sernav.experiments.config import EvalConfig
from sernav.sim.dataset import ObjectNavDataset
from sernav.sim.factory import resolve_dataset


def config_split(config: EvalConfig) -> ObjectNavDataset:
    """``config``'s split in its world (dataset, split, dataset seed, context strength,
    benchmark version), built into the cache on first use."""
    return resolve_dataset(
        config.dataset,
        config.split,
        seed=config.dataset_seed,
        context_strength=config.context_strength,
        benchmark_version=config.benchmark_version,
    )
