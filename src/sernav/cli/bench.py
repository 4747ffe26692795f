"""``sernav bench``: per-stage median milliseconds per step on a fixed set of episodes.

The command is a plain function; :mod:`sernav.cli.app` registers it as ``bench``.
"""

from __future__ import annotations

import json
from typing import Annotated, Any

import typer
from rich.console import Console
from rich.table import Table

from sernav.cli.options import (
    AgentOption,
    BenchmarkVersionOption,
    ConfigOption,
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
    fail,
    notice,
)
from sernav.config import apply_overrides
from sernav.errors import SernavError
from sernav.experiments.bench import run_bench
from sernav.experiments.config import EvalConfig, load_eval_config

_LABELS = {"map_plan": "mapping+objects+frontiers+planning", "total": "total (whole step)"}


def bench_command(
    dataset: DatasetOption = None,
    split: SplitOption = None,
    agent: AgentOption = None,
    variant: VariantOption = None,
    relations: RelationsOption = None,
    noise: NoiseOption = None,
    perception: PerceptionOption = None,
    episodes: Annotated[
        int, typer.Option(min=1, help="Time N episodes of the split (see --pick).")
    ] = 3,
    pick: PickOption = None,
    config: ConfigOption = None,
    dataset_seed: DatasetSeedOption = None,
    benchmark_version: BenchmarkVersionOption = None,
    seed: SeedOption = None,
    as_json: Annotated[
        bool, typer.Option("--json", help="Print the figures as JSON on stdout.")
    ] = False,
) -> None:
    """Time each stage of the navigation loop per step; prints median / mean / p90 ms.

    The stages: render, perception, mapping, objects, frontiers, planning and decision,
    timed in this process."""
    try:
        base = load_eval_config(config) if config is not None else EvalConfig()
        cfg = apply_overrides(
            base,
            {
                "dataset": dataset,
                "split": split,
                "episodes": episodes,
                "pick": pick,
                "dataset_seed": dataset_seed,
                "benchmark_version": benchmark_version,
                "seed": seed,
                **agent_overrides(agent, variant, relations),
                "perception.noise": noise,
                "perception.models": perception,
            },
        )
        result = run_bench(cfg, notify=notice)
        if as_json:
            print(json.dumps(result.to_json(), indent=2, sort_keys=True))
        else:
            _print_table(result.to_json())
    except SernavError as exc:
        fail(exc)


def _print_table(report: dict[str, Any]) -> None:
    setup = report["setup"]
    width, height = setup["image"]
    seen_by = f"models {setup['models']}" if setup.get("models") else f"noise {setup['noise']}"
    table = Table(
        title=f"{setup['agent']} | {setup['dataset']} {setup['split']} | {seen_by}"
        f" | {width}x{height} {setup['renderer']} | {setup['episodes']} episodes"
        f" ({setup['pick']}), "
        f"{report['steps']} steps"
    )
    table.add_column("stage")
    for name in ("median", "mean", "p90"):
        table.add_column(f"{name} ms/step", justify="right")
    for stage, stats in report["stages_ms"].items():
        table.add_row(
            _LABELS.get(stage, stage),
            f"{stats['median_ms']:.2f}",
            f"{stats['mean_ms']:.2f}",
            f"{stats['p90_ms']:.2f}",
        )
    Console().print(table)
