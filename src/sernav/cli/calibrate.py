"""``sernav calibrate``: the simulated perception measured against real anchors."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.markup import escape

from sernav.cli.choices import DATASET_HELP, NOISE_HELP, PICK_HELP, SPLIT_HELP
from sernav.cli.interrupt import command_outcome
from sernav.cli.options import (
    BenchmarkVersionOption,
    ContextStrengthOption,
    DatasetSeedOption,
    SeedOption,
    console,
    context_strength_value,
)
from sernav.cli.progress import EpisodeProgress
from sernav.config import benchmark_version as checked_version
from sernav.errors import ConfigError
from sernav.experiments.calibrate import CalibrationRequest, calibrate, key_lines, write_json
from sernav.experiments.calibrate import plot as draw
from sernav.experiments.config import load_eval_config


def calibrate_command(
    json_path: Annotated[Path, typer.Option("--json", help="Write the metrics (JSON) here.")],
    dataset: Annotated[str, typer.Option(help=DATASET_HELP)] = "hm3d-like",
    split: Annotated[str, typer.Option(help=SPLIT_HELP)] = "val",
    noise: Annotated[str, typer.Option(help=NOISE_HELP)] = "yolo+gdino",
    episodes: Annotated[
        int | None, typer.Option(help="Only N episodes (default: the whole split).")
    ] = None,
    pick: Annotated[str, typer.Option(help=PICK_HELP)] = "spread",
    workers: Annotated[int, typer.Option(help="Worker processes for the episodes.")] = 1,
    probe_episodes: Annotated[
        int | None,
        typer.Option(help="Frame probes on at most N of the episodes (default: all)."),
    ] = None,
    out: Annotated[
        Path | None,
        typer.Option(help="Folder of the agents' runs (default: next to --json; resumes)."),
    ] = None,
    store: Annotated[
        Path | None,
        typer.Option(
            help="Run the agents as cells of the results store DIR instead (the harness of "
            "sernav experiment: shared, locked, resumable); for whole splits."
        ),
    ] = None,
    plot: Annotated[
        Path | None, typer.Option(help="Also a PNG: ITM histograms by case, recall by distance.")
    ] = None,
    config: Annotated[
        Path | None,
        typer.Option(help="Evaluation config YAML for the other settings (camera, agents)."),
    ] = None,
    dataset_seed: DatasetSeedOption = None,
    context_strength: ContextStrengthOption = None,
    benchmark_version: BenchmarkVersionOption = None,
    seed: SeedOption = None,
) -> None:
    """Measure the simulated perception against its real anchors (docs/perception.md).

    Runs nearest-frontier and VLFM-style on the same episodes and probes the perception
    frame by frame; writes itm_auroc, itm_context_lift_ratio, itm_median, vlfm_sr,
    frontier_sr, vlfm_minus_frontier_sr, vlfm_false_positive_stop_rate and the detector's
    precision / recall (fractions), each with its house-level 95% interval and band; a key
    is in band when its point estimate is. Only these two agents are ever run
    (docs/perception.md).
    """
    with command_outcome(
        "interrupted: rerun the same command to resume",
        saved="every episode finished before is saved",
    ):
        if pick not in ("first", "spread"):
            raise ConfigError(f"--pick must be 'first' or 'spread', got {pick!r}")
        if workers < 1:
            raise ConfigError(f"--workers must be at least 1, got {workers}")
        if store is not None and out is not None:
            raise ConfigError("--out and --store: give one (folders per agent, or a store)")
        request = CalibrationRequest(
            dataset=dataset,
            split=split,
            noise=noise,
            dataset_seed=dataset_seed,
            context_strength=context_strength_value(context_strength),
            episodes=episodes,
            workers=workers,
            seed=seed or 0,
            pick="first" if pick == "first" else "spread",
            probe_episodes=probe_episodes,
            base=load_eval_config(config) if config is not None else None,
            benchmark_version=checked_version(benchmark_version),
        )
        runs = store or out or json_path.with_name(json_path.stem + "-runs")
        title = f"calibrate {dataset} {split} {noise}"
        bars: list[tuple[str, EpisodeProgress]] = []

        def step(stage: str, done: int, total: int) -> None:
            if not bars or bars[-1][0] != stage:  # a new stage: a fresh bar and estimate
                if bars:
                    bars[-1][1].__exit__(None, None, None)
                bar = EpisodeProgress(console, f"{title}: {stage}")
                bars.append((stage, bar.__enter__()))
            bars[-1][1].episodes(done, total)

        try:
            result = calibrate(
                request,
                runs,
                notify=lambda m: console.print(escape(m)),
                progress=step,
                store=store is not None,
            )
        finally:
            if bars:
                bars[-1][1].__exit__(None, None, None)
        write_json(result, json_path)
        if plot is not None:
            draw([result], plot)
        for line in key_lines(result):
            console.print(line, highlight=False)
        console.print(f"wrote {escape(str(json_path))}", highlight=False)
