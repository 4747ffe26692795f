"""``sernav eval``: evaluate an agent on the embedded benchmark, print SR / SPL / SoftSPL."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from sernav.cli.choices import RECORD_CHOICES
from sernav.cli.interrupt import StopSignals, write_failed
from sernav.cli.options import (
    AgentOption,
    BenchmarkVersionOption,
    ConfigOption,
    ContextStrengthOption,
    DatasetOption,
    DatasetSeedOption,
    NoiseOption,
    PerceptionOption,
    PickOption,
    RelationsOption,
    SeedOption,
    SplitOption,
    VariantOption,
    agent_overrides,
    console,
    context_strength_value,
    fail,
)
from sernav.cli.progress import EpisodeProgress
from sernav.config import apply_overrides
from sernav.errors import SernavError
from sernav.experiments.config import EvalConfig, load_eval_config
from sernav.experiments.harness.evaluate import evaluate
from sernav.experiments.harness.steps import StepBoard
from sernav.experiments.preflight import check_out_option, default_out_dir
from sernav.experiments.selection import parse_targets
from sernav.experiments.store import ResultsWriteError
from sernav.experiments.summary import format_table


def eval_command(
    dataset: DatasetOption = None,
    split: SplitOption = None,
    agent: AgentOption = None,
    variant: VariantOption = None,
    relations: RelationsOption = None,
    noise: NoiseOption = None,
    noise_scale: Annotated[
        float | None, typer.Option(help="Global noise scale (0 = oracle).")
    ] = None,
    perception: PerceptionOption = None,
    episodes: Annotated[int | None, typer.Option(help="Only N episodes (see --pick).")] = None,
    pick: PickOption = None,
    workers: Annotated[
        int | None, typer.Option(help="Worker processes (default: one per CPU core).")
    ] = None,
    out: Annotated[Path | None, typer.Option(help="Results folder (resumes if present).")] = None,
    config: ConfigOption = None,
    dataset_seed: DatasetSeedOption = None,
    context_strength: ContextStrengthOption = None,
    benchmark_version: BenchmarkVersionOption = None,
    seed: SeedOption = None,
    goal: Annotated[
        str | None,
        typer.Option(help='A goal phrase ("couch"): the episodes of the category it names.'),
    ] = None,
    targets: Annotated[
        str | None,
        typer.Option(
            help="Comma-separated goal categories (bed,toilet): only their episodes, then "
            "--episodes / --pick among them."
        ),
    ] = None,
    save_viz: Annotated[
        bool, typer.Option("--save-viz/--no-save-viz", help="Top-down PNG per episode.")
    ] = True,
    video: Annotated[bool, typer.Option("--video", help="Also an episode GIF/MP4.")] = False,
    record: Annotated[
        list[str] | None,
        typer.Option(
            "--record",
            help=f"Record each episode in OUT/recordings/: {RECORD_CHOICES}, repeatable; rerun "
            "writes an .rrd (extra viz), mcap a ROS 2 bag (extra ros). See docs/viewers.md.",
        ),
    ] = None,
) -> None:
    """Evaluate an agent on the embedded benchmark; prints SR / SPL / SoftSPL.

    Exit status: 0 when every episode ran, 1 when some episode errored (the first error is
    printed; rerunning the same command runs them again), 2 for a setup problem found
    before any episode started, 130 when interrupted (143 on SIGTERM; rerun to resume).
    """
    try:
        base = load_eval_config(config) if config is not None else EvalConfig()
        cfg = apply_overrides(
            base,
            {
                "dataset": dataset,
                "split": split,
                "episodes": episodes,
                "pick": pick,
                # Results do not depend on the number of workers, so use every core.
                "workers": workers if workers is not None or config else os.cpu_count() or 1,
                "dataset_seed": dataset_seed,
                "context_strength": context_strength_value(context_strength),
                "benchmark_version": benchmark_version,
                "seed": seed,
                "goal": goal,
                "targets": parse_targets(targets),
                "save_viz": save_viz,
                "video": video or None,
                "record.formats": tuple(record) if record else None,
                **agent_overrides(agent, variant, relations),
                "perception.noise": noise,
                "perception.noise_scale": noise_scale,
                "perception.models": perception,
            },
        )
        if cfg.video and not cfg.save_viz:
            cfg = cfg.model_copy(update={"save_viz": True})
        out_dir = out or default_out_dir(cfg)
        check_out_option(out)
        board = StepBoard(cfg.workers)
        progress = EpisodeProgress(
            console,
            f"{cfg.agent.name} on {cfg.dataset} {cfg.split}",
            running=lambda: board.total() / cfg.env.max_episode_steps,
        )
        stop = StopSignals()
        try:
            with stop, progress:
                result = evaluate(
                    cfg,
                    out_dir,
                    progress=progress.episodes,
                    notify=progress.notice,
                    dataset_progress=progress.dataset,
                    steps=board,
                )
        except KeyboardInterrupt:
            if progress.total is None:
                console.print("interrupted before any episode started", highlight=False)
            else:
                console.print(
                    f"interrupted: {progress.done} of {progress.total} episodes are saved in "
                    f"{out_dir / 'episodes.jsonl'}; run the same command again to resume",
                    highlight=False,
                )
            raise typer.Exit(code=stop.exit_code) from None
        except ResultsWriteError as exc:
            saved = f"{progress.done} of {progress.total or '?'} episodes are saved"
            write_failed(str(exc), saved)
        title = (
            f"{cfg.agent.name} | {cfg.dataset} {cfg.split} | noise {cfg.perception.noise}"
            f" x{cfg.perception.noise_scale:g}"
        )
        # The title on a line of its own: as a table title it would wrap to the table's width.
        table = Table()
        table.add_column("metric")
        table.add_column("value", justify="right")
        for name, value in format_table(result.summary):
            table.add_row(name, value)
        stdout = Console(soft_wrap=True)
        stdout.print(escape(title), style="bold", highlight=False)
        stdout.print(table)
        console.print(f"results: {out_dir}/summary.json, {out_dir}/episodes.jsonl", highlight=False)
        if result.errors:
            first = result.errors[0]
            console.print(
                f"[red]error:[/red] {len(result.errors)} of {result.summary['num_episodes']} "
                f"episodes failed; the first, {escape(first.episode_id)}: "
                f"{escape(first.error or 'no metrics')} (traceback in "
                f"{escape(str(out_dir / 'episodes.jsonl'))}); run the same command again to "
                "rerun them",
                highlight=False,
            )
            raise typer.Exit(code=1)
    except SernavError as exc:
        fail(exc)
    except OSError as exc:
        fail(SernavError(f"{exc.filename or 'results'}: {exc.strerror or exc}"))
