"""Command-line options that several ``sernav`` commands share, each defined once, and the
one-line error and notice printers.

An option here is an ``Annotated`` type; a command declares a parameter with it and a
default (``dataset: DatasetOption = None``). The value None means "not given": the
command's config (or its defaults) keeps its value. Its help lists the option's choices
(:mod:`sernav.cli.choices`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, NoReturn

import typer
from rich.console import Console
from rich.markup import escape

from sernav.cli.choices import (
    AGENT_HELP,
    DATASET_HELP,
    NOISE_HELP,
    PICK_HELP,
    RELATIONS_HELP,
    SPLIT_HELP,
    VARIANT_HELP,
)
from sernav.config import BENCHMARK_VERSIONS, DEFAULT_BENCHMARK_VERSION
from sernav.errors import ConfigError, SernavError
from sernav.sim.dataset import ObjectNavDataset
from sernav.sim.generator.context import MAX_CONTEXT_STRENGTH, parse_context_strength
from sernav.sim.ovon import OVON_BENCHMARK_VERSION

#: Messages go to stderr, soft-wrapped so that one-line errors stay one line.
console = Console(stderr=True, soft_wrap=True)

DatasetOption = Annotated[
    str | None, typer.Option(help=f"{DATASET_HELP[:-1]} (default hm3d-like).")
]
SplitOption = Annotated[str | None, typer.Option(help=f"{SPLIT_HELP[:-1]} (default val-mini).")]
AgentOption = Annotated[str | None, typer.Option(help=f"{AGENT_HELP[:-1]} (default sernav).")]
VariantOption = Annotated[str | None, typer.Option(help=f"{VARIANT_HELP[:-1]} (default full).")]
RelationsOption = Annotated[
    str | None, typer.Option(help=f"{RELATIONS_HELP[:-1]} (default: default).")
]
NoiseOption = Annotated[str | None, typer.Option(help=f"{NOISE_HELP[:-1]} (default gdino).")]
PerceptionOption = Annotated[
    Path | None, typer.Option(help="Real models: a perception YAML (docs/real-models.md).")
]
PickOption = Annotated[str | None, typer.Option(help=f"{PICK_HELP[:-1]} (default first).")]
ConfigOption = Annotated[Path | None, typer.Option(help="Evaluation config YAML.")]
# Two seeds, each with one name in every command: --dataset-seed makes other houses and
# episodes, --seed other perception noise (and every other random choice of a run).
DatasetSeedOption = Annotated[
    int | None,
    typer.Option(help="Dataset seed: other houses and episodes (default: the dataset's own)."),
]
#: The world's context strength (issue 31, sernav.sim.generator.context).
ContextStrengthOption = Annotated[
    str | None,
    typer.Option(
        "--context-strength",
        help="How strongly placement follows the co-occurrence table: none, default, "
        "positive or a number in [0, 10] (default: the dataset's own, 'default').",
    ),
]
BenchmarkVersionOption = Annotated[
    int | None,
    typer.Option(
        help="Benchmark version of the named datasets and noise profiles: "
        f"{' or '.join(str(v) for v in BENCHMARK_VERSIONS)} (default "
        f"{DEFAULT_BENCHMARK_VERSION}; ovon-like exists at {OVON_BENCHMARK_VERSION} only; "
        "docs/datasets.md)."
    ),
]
SeedOption = Annotated[
    int | None, typer.Option(help="Run seed: perception noise of the episodes (default 0).")
]
EpisodeOption = Annotated[int, typer.Option(help="Episode index in the split (0 = first).")]


def agent_overrides(
    agent: str | None,
    variant: str | None = None,
    relations: str | None = None,
) -> dict[str, object]:
    """The eval-config paths the agent options set."""
    return {
        "agent.name": agent,
        "agent.sernav.variant": variant,
        "agent.sernav.relations": relations,
    }


def check_episode(index: int, data: ObjectNavDataset, name: str) -> None:
    """A ConfigError naming ``--episode`` when ``index`` is not an episode of ``data``."""
    n = len(data.episodes)
    if not 0 <= index < n:
        raise ConfigError(f"--episode {index}: {name} has {n} episodes (0 to {n - 1})")


def fail(exc: SernavError) -> NoReturn:
    """Print ``error: ...`` on one line and exit with status 2."""
    console.print(f"[red]error:[/red] {escape(str(exc))}", highlight=False)
    raise typer.Exit(code=2)


def notice(message: str) -> None:
    """One-line notices from the library (renderer selection ...)."""
    console.print(f"[dim]{escape(message)}[/dim]", highlight=False)


def context_strength_value(text: str | None) -> float | None:
    """``--context-strength``: a level name or a number, as a float (None: not given)."""
    if text is None:
        return None
    try:
        value = parse_context_strength(text)
    except ValueError as exc:
        raise ConfigError(f"--context-strength: {exc}") from None
    assert isinstance(value, float)
    if not 0.0 <= value <= MAX_CONTEXT_STRENGTH:
        raise ConfigError(f"--context-strength {text}: must be in [0, {MAX_CONTEXT_STRENGTH:g}]")
    return value
