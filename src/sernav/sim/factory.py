"""``make_env``: a dataset name or file -> a ready :class:`~sernav.sim.env.ObjectNavEnv`."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import platformdirs

from sernav.config import BenchmarkVersion
from sernav.errors import ConfigError
from sernav.sim.dataset import (
    ObjectNavDataset,
    cached_split,
    load_dataset_config,
    with_context_strength,
    with_seed,
)
from sernav.sim.env import EnvConfig, ObjectNavEnv
from sernav.sim.manifest import adopt_cached
from sernav.sim.ovon import (
    cached_ovon_split,
    default_benchmark_version,
    is_ovon_dataset,
    is_ovon_split_file,
    load_ovon_split,
    ovon_version_problem,
)


def default_cache_dir() -> Path:
    """The per-user cache folder where named datasets are built on first use."""
    return Path(platformdirs.user_cache_dir("sernav"))


def resolve_dataset(
    dataset: str | Path,
    split: str = "val",
    *,
    seed: int | None = None,
    cache_dir: Path | None = None,
    progress: Callable[[int, int], None] | None = None,
    check: bool = False,
    context_strength: float | None = None,
    benchmark_version: BenchmarkVersion | None = None,
) -> ObjectNavDataset:
    """Load a split: from a split ``.json.gz`` directly, else from a named dataset (at
    ``benchmark_version``; None: the dataset's default, ovon-like's own for ovon-like) or a
    dataset YAML (built into the cache on first use; ``seed``
    overrides the dataset seed).

    ``check``: also read every house file the episodes use and compare the split with its
    manifest (:mod:`sernav.sim.manifest`; a cached split built before manifests gets one).
    ``context_strength`` overrides the houses' context strength (None: the dataset's own;
    :mod:`sernav.sim.generator.context`).
    A damaged file of a cached dataset is a ConfigError that says how to rebuild it
    (``sernav dataset build --force``).
    """
    text = str(dataset)
    if context_strength is not None and (
        is_ovon_dataset(text) or text.endswith((".json.gz", ".json"))
    ):
        raise ConfigError(f"{text}: --context-strength needs a dataset that generates houses")
    if benchmark_version is None:
        benchmark_version = default_benchmark_version(text)
    problem = ovon_version_problem(text, benchmark_version)
    if problem is not None:
        raise ConfigError(problem)
    if is_ovon_dataset(text) or (text.endswith(".json.gz") and is_ovon_split_file(Path(text))):
        return _resolve_ovon(text, split, seed, cache_dir, progress, check)
    if text.endswith(".json.gz") or text.endswith(".json"):
        data = ObjectNavDataset.load(Path(text))
        if check:
            data.check_manifest()
            data.check_house_files()
        return data
    source = with_context_strength(
        with_seed(load_dataset_config(text, benchmark_version), seed), context_strength
    )
    split_file = cached_split(source, split, cache_dir or default_cache_dir(), progress=progress)
    try:
        data = ObjectNavDataset.load(split_file, success_distance=source.config.success_distance)
        if check:
            data.check_house_files()
            # After the house files are read: a damaged file must not be adopted.
            scene_ids = {e.scene_id for e in data.episodes}
            adopt_cached(data.root, data.split, len(data.episodes), scene_ids)
            data.check_manifest()
    except ConfigError as exc:
        rebuild = rebuild_command(
            text,
            split,
            seed,
            context_strength=context_strength,
            benchmark_version=benchmark_version,
        )
        raise ConfigError(f"{exc}; rebuild the cached dataset: {rebuild}") from exc
    return data


def load_split_file(path: Path) -> ObjectNavDataset:
    """A built split file: an ovon-like one (:mod:`sernav.sim.ovon`) or an ObjectNav one."""
    if is_ovon_split_file(path):
        return load_ovon_split(path)
    return ObjectNavDataset.load(path)


def _resolve_ovon(
    text: str,
    split: str,
    seed: int | None,
    cache_dir: Path | None,
    progress: Callable[[int, int], None] | None,
    check: bool,
) -> ObjectNavDataset:
    """An ovon-like split (:mod:`sernav.sim.ovon`): by name, built on first use (``seed``
    replaces its houses' dataset seed), or a file; with ``check`` as any other split: its
    house files read and the split compared with its manifest."""
    if not is_ovon_dataset(text):
        if seed is not None:
            raise ConfigError(f"{text}: --dataset-seed applies to a named dataset, not a file")
        data = load_ovon_split(Path(text))
        if check:
            data.check_manifest()
            data.check_house_files()
        return data
    split_file = cached_ovon_split(
        text, split, cache_dir or default_cache_dir(), progress, seed=seed
    )
    try:
        data = load_ovon_split(split_file)
        if check:
            data.check_house_files()
            # After the house files are read: a damaged file must not be adopted.
            scene_ids = {e.scene_id for e in data.episodes}
            adopt_cached(data.root, data.split, len(data.episodes), scene_ids)
            data.check_manifest()
    except ConfigError as exc:
        raise ConfigError(
            f"{exc}; rebuild the cached dataset: {rebuild_command(text, split, seed)}"
        ) from exc
    return data


def rebuild_command(
    dataset: str,
    split: str,
    seed: int | None = None,
    *,
    context_strength: float | None = None,
    benchmark_version: BenchmarkVersion | None = None,
) -> str:
    """The command that builds a cached split again (the two world settings by keyword:
    both are numbers, and a positional one would be taken for the other). A version given
    is spelt out, so the command stays right when the default moves; ovon-like has one."""
    seed_option = "" if seed is None else f" --dataset-seed {seed}"
    if context_strength is not None:
        seed_option += f" --context-strength {context_strength:g}"
    if benchmark_version is not None and not is_ovon_dataset(dataset):
        seed_option += f" --benchmark-version {benchmark_version}"
    return f"sernav dataset build {dataset} --split {split}{seed_option} --force"


def make_env(
    dataset: str | Path,
    split: str = "val",
    *,
    seed: int | None = None,
    config: EnvConfig | None = None,
    cache_dir: Path | None = None,
    notify: Callable[[str], None] | None = None,
    progress: Callable[[int, int], None] | None = None,
    benchmark_version: BenchmarkVersion | None = None,
) -> ObjectNavEnv:
    """An environment over ``dataset`` / ``split``, e.g. ``make_env("hm3d-like", "val-mini")``."""
    data = resolve_dataset(
        dataset,
        split,
        seed=seed,
        cache_dir=cache_dir,
        progress=progress,
        benchmark_version=benchmark_version,
    )
    return ObjectNavEnv(data, config=config, notify=notify)
