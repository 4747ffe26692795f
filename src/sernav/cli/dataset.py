"""``sernav dataset``: build embedded ObjectNav datasets and measure their splits."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.progress import Progress

from sernav.cli.choices import DATASET_HELP, RELATIONS_HELP, SPLIT_HELP
from sernav.cli.helptext import register
from sernav.cli.options import (
    BenchmarkVersionOption,
    ContextStrengthOption,
    DatasetSeedOption,
    console,
    context_strength_value,
    fail,
)
from sernav.config import asked_benchmark_version
from sernav.config import benchmark_version as checked_version
from sernav.errors import ConfigError, SernavError
from sernav.experiments.preflight import check_writable
from sernav.experiments.selection import (
    check_targets,
    parse_targets,
    select_episodes,
)
from sernav.sim import factory
from sernav.sim.context_stats import episode_contexts, format_context_summary, summarize_context
from sernav.sim.dataset import (
    ObjectNavDataset,
    build_split,
    cached_split,
    load_dataset_config,
    with_context_strength,
    with_seed,
)
from sernav.sim.factory import resolve_dataset
from sernav.sim.generator.context import context_level_name
from sernav.sim.ovon import (
    build_ovon_split,
    cached_ovon_split,
    is_ovon_dataset,
    load_ovon_config,
    load_ovon_split,
    ovon_version_problem,
)
from sernav.sim.stats import format_summary, split_stats
from sernav.vocabulary.relations import load_relations

app = typer.Typer(help="Build embedded ObjectNav datasets.", no_args_is_help=True)


def dataset_build(
    dataset: Annotated[str, typer.Argument(help=DATASET_HELP)],
    split: Annotated[str, typer.Option(help=SPLIT_HELP)] = "val-mini",
    out: Annotated[Path | None, typer.Option(help="Output folder (default: the cache).")] = None,
    dataset_seed: DatasetSeedOption = None,
    context_strength: ContextStrengthOption = None,
    benchmark_version: BenchmarkVersionOption = None,
    force: Annotated[
        bool,
        typer.Option("--force", help="Build again even if the cache has it (a damaged copy)."),
    ] = False,
) -> None:
    """Generate houses and episodes of one split (ObjectNav-v1 json.gz + house files)."""
    try:
        strength = context_strength_value(context_strength)
        version = checked_version(benchmark_version)
        if is_ovon_dataset(dataset):
            if strength is not None:
                raise ConfigError(f"{dataset}: --context-strength needs generated houses")
            problem = ovon_version_problem(dataset, version)
            if benchmark_version is not None and problem is not None:
                raise ConfigError(problem)
            build_ovon(dataset, split, out, force, dataset_seed)
            return
        source = with_context_strength(
            with_seed(load_dataset_config(dataset, version), dataset_seed), strength
        )
        if out is not None:
            check_writable(out)
        with Progress(console=console, transient=True) as bar:
            task = bar.add_task(f"building {source.config.name} {split}", total=None)

            def progress(done: int, total: int) -> None:
                bar.update(task, completed=done, total=total)

            if out is None:
                # Looked up through its module when the command runs, so that a test that
                # points the cache at a private copy rebuilds that copy, not the user's.
                split_file = cached_split(
                    source, split, factory.default_cache_dir(), progress=progress, force=force
                )
            else:
                split_file = build_split(source, split, out, progress=progress)
        data = ObjectNavDataset.load(split_file)
        data.check_manifest()
        data.check_house_files()
        houses = len({e.scene_id for e in data.episodes})
        console.print(
            f"{source.config.name} {split}: {len(data.episodes)} episodes in {houses} houses "
            f"-> {split_file}",
            highlight=False,
        )
        print(split_file)
    except SernavError as exc:
        fail(exc)


def build_ovon(
    dataset: str, split: str, out: Path | None, force: bool, seed: int | None = None
) -> None:
    """``sernav dataset build ovon-like``: an open-vocabulary split in OVON-v1's schema
    (``seed`` replaces its houses' dataset seed)."""
    if out is not None:
        check_writable(out)
        split_file = build_ovon_split(load_ovon_config(dataset), split, out, seed=seed)
    else:
        split_file = cached_ovon_split(
            dataset, split, factory.default_cache_dir(), force=force, seed=seed
        )
    data = load_ovon_split(split_file)
    data.check_manifest()
    data.check_house_files()
    houses = len({e.scene_id for e in data.episodes})
    phrases = len(data.category_to_task_category_id)
    console.print(
        f"{dataset} {split}: {len(data.episodes)} episodes, {phrases} goal phrases, in "
        f"{houses} houses -> {split_file}",
        highlight=False,
    )
    print(split_file)


def dataset_stats(
    dataset: Annotated[str, typer.Argument(help=DATASET_HELP)],
    split: Annotated[str, typer.Option(help=SPLIT_HELP)] = "val-mini",
    dataset_seed: DatasetSeedOption = None,
    context_strength: ContextStrengthOption = None,
    benchmark_version: BenchmarkVersionOption = None,
) -> None:
    """Scene and episode statistics of a split (to set beside HM3D / MP3D's)."""
    try:
        strength = context_strength_value(context_strength)
        data = resolve_dataset(
            dataset,
            split,
            seed=dataset_seed,
            check=True,
            context_strength=strength,
            benchmark_version=asked_benchmark_version(benchmark_version),
        )
        print(format_summary(f"{dataset} {split}", split_stats(data).summary()))
    except SernavError as exc:
        fail(exc)


def dataset_context_stats(
    dataset: Annotated[str, typer.Argument(help=DATASET_HELP)],
    split: Annotated[str, typer.Option(help=SPLIT_HELP)] = "val",
    levels: Annotated[
        str,
        typer.Option(help="Comma-separated context strengths (names or numbers) to measure."),
    ] = "none,default,positive",
    relations: Annotated[
        str,
        typer.Option(
            help=f"{RELATIONS_HELP[:-1]}: the set whose context categories count (default)."
        ),
    ] = "default",
    episodes: Annotated[
        int | None,
        typer.Option(help="Measure N episodes spread over the houses (default: all)."),
    ] = None,
    targets: Annotated[
        str | None,
        typer.Option(help="Comma-separated goal categories: only their episodes (pooled)."),
    ] = None,
    dataset_seed: DatasetSeedOption = None,
    benchmark_version: BenchmarkVersionOption = None,
) -> None:
    """How much each context-strength level's world tells about the goal (ground truth):
    the lift of context near goals and the share of episodes where informative context is
    in view at least 2 m of path before the goal (issue 31; docs/datasets.md)."""
    try:
        if episodes is not None and episodes < 1:
            raise ConfigError(f"--episodes must be at least 1, got {episodes}")
        values = [context_strength_value(text) for text in levels.split(",") if text.strip()]
        if not values:
            raise ConfigError("--levels: name at least one context strength")
        version = checked_version(benchmark_version)
        chosen_targets = parse_targets(targets)
        for value in values:
            assert value is not None
            data = resolve_dataset(
                dataset,
                split,
                seed=dataset_seed,
                check=True,
                context_strength=value,
                benchmark_version=version,
            )
            rel = load_relations(relations, data.vocabulary)
            categories = [e.object_category for e in data.episodes]
            try:
                check_targets(chosen_targets, categories, f"{dataset} {split}")
            except ValueError as exc:
                raise ConfigError(f"--{exc}") from exc
            scenes = [e.scene_id for e in data.episodes]
            chosen = select_episodes(scenes, categories, episodes, "spread", chosen_targets)
            rows = episode_contexts(data, rel, indices=chosen)
            title = f"{dataset} {split} v{version} context {context_level_name(value)} ({value:g})"
            if chosen_targets is not None:
                title += f", episodes of {', '.join(chosen_targets)}"
            print(format_context_summary(title, summarize_context(rows)))
    except SernavError as exc:
        fail(exc)


register(app, "build", dataset_build)
register(app, "stats", dataset_stats)
register(app, "context-stats", dataset_context_stats)
