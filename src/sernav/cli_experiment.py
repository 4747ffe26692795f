"""``sernav experiment``: regenerate one table or figure of the paper from a config.

The command is a plain function; the main CLI registers it with
``app.command("experiment")(experiment_command)``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.markup import escape

from sernav.errors import SernavError

_console = Console(stderr=True)


def experiment_command(
    config: Annotated[
        Path, typer.Argument(help="Experiment YAML (e.g. configs/table1_main.yaml).")
    ],
    out: Annotated[
        Path,
        typer.Option(
            help="Results folder: one store shared by all experiments run there; resumes."
        ),
    ],
    episodes: Annotated[
        int | None, typer.Option(help="Only the first N episodes of each cell's split.")
    ] = None,
    workers: Annotated[int, typer.Option(help="Worker processes (or Ray actors).")] = 1,
    backend: Annotated[str, typer.Option(help="local (process pool) or ray.")] = "local",
    ray_address: Annotated[
        str | None,
        typer.Option(help="Ray cluster to join (e.g. auto); default: a local Ray instance."),
    ] = None,
    report_only: Annotated[
        bool,
        typer.Option("--report-only", help="Run nothing; write the report from the store."),
    ] = False,
    pin: Annotated[
        list[str] | None,
        typer.Option(
            "--set",
            help="Fix an axis or config path in every cell (repeatable), e.g. "
            "--set split=val-mini --set env.max_episode_steps=100.",
        ),
    ] = None,
) -> None:
    """Run every cell of an experiment (resuming), then write its report: report.md (tables
    laid out like the paper's, 95% bootstrap intervals, failure taxonomy), summary.csv,
    summary.json, episodes.csv and plots/."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeElapsedColumn

    from sernav.experiments.harness.run import STORE_FILE, run_experiment
    from sernav.experiments.harness.spec import Experiment, parse_pin
    from sernav.experiments.harness.tables import main_table

    try:
        if episodes is not None and episodes < 1:
            raise _usage(f"--episodes {episodes}: need at least one episode")
        experiment = Experiment.load(config)
        spec = experiment.spec
        pins = dict(_cwd_relative(parse_pin(p)) for p in pin or [])
        with Progress(
            "[progress.description]{task.description}",
            BarColumn(),
            MofNCompleteColumn(),
            TimeElapsedColumn(),
            console=_console,
            transient=True,
        ) as bar:
            task = bar.add_task(spec.name, total=None)

            def progress(done: int, total: int) -> None:
                bar.update(task, completed=done, total=total)

            def notify(message: str) -> None:
                bar.console.print(f"[dim]{escape(message)}[/dim]", highlight=False)

            try:
                outcome = run_experiment(
                    experiment,
                    out,
                    episodes=episodes,
                    workers=workers,
                    backend=backend,
                    ray_address=ray_address,
                    pins=pins,
                    progress=progress,
                    notify=notify,
                    report_only=report_only,
                )
            except KeyboardInterrupt:
                _console.print(
                    f"interrupted: finished episodes are in {out / STORE_FILE}; "
                    "run the same command again to resume",
                    highlight=False,
                )
                raise typer.Exit(code=130) from None
        print("\n".join(main_table(spec, outcome.summaries)))
        _console.print(
            f"{outcome.new_episodes} new episodes in {outcome.wall_seconds:.1f} s; "
            f"report: {outcome.report_dir / 'report.md'}",
            highlight=False,
        )
    except SernavError as exc:
        _console.print(f"[red]error:[/red] {escape(str(exc))}", highlight=False, soft_wrap=True)
        raise typer.Exit(code=2) from None


def _cwd_relative(pin: tuple[str, object]) -> tuple[str, object]:
    """A file named on the command line is relative to the current folder (in the config
    file, relative paths point from the config's folder)."""
    from sernav.experiments.harness.axes import FILE_AXES, looks_like_file

    name, value = pin
    if name in FILE_AXES and isinstance(value, str) and looks_like_file(value):
        return name, str(Path(value).resolve())
    return pin


def _usage(message: str) -> SernavError:
    from sernav.errors import ConfigError

    return ConfigError(message)
