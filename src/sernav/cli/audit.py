"""``sernav activation-audit``: does activation move SER-Nav's frontier choice toward the
goal? ``sernav kappa-precision``: the scale kappa of sigma from the detector."""

from __future__ import annotations

from contextlib import AbstractContextManager
from pathlib import Path
from typing import Annotated

import typer
from rich.markup import escape

from sernav.cli.choices import DATASET_HELP, NOISE_HELP, PICK_HELP, RELATIONS_HELP, SPLIT_HELP
from sernav.cli.interrupt import command_outcome
from sernav.cli.options import (
    BenchmarkVersionOption,
    ContextStrengthOption,
    DatasetSeedOption,
    SeedOption,
    console,
    context_strength_value,
    notice,
)
from sernav.cli.progress import EpisodeProgress
from sernav.config import benchmark_version as checked_version
from sernav.errors import ConfigError
from sernav.experiments.activation_audit import run_audit, write_audit
from sernav.experiments.config import EvalConfig, load_eval_config
from sernav.experiments.kappa import measure_kappa, write_kappa_report
from sernav.policy.config import AgentConfig

#: ``--store`` of the measuring tools (sernav.experiments.tool_store).
StoreOption = Annotated[
    Path | None,
    typer.Option(
        help="Keep every episode's records in this folder as it finishes: a stopped run "
        "resumes there, and a larger --episodes adds only the missing episodes."
    ),
]


def _outcome(store: Path | None) -> AbstractContextManager[None]:
    """How a measuring tool ends: with a store, an interrupted run says it resumes."""
    return command_outcome(
        "interrupted: rerun the same command to resume"
        if store is not None
        else "interrupted (nothing kept: --store keeps each episode's records)",
        saved="every episode finished before is kept in the store",
    )


def activation_audit_command(
    json_path: Annotated[
        Path, typer.Option("--json", help="Write the summary and every decision (JSON) here.")
    ],
    dataset: Annotated[str, typer.Option(help=DATASET_HELP)] = "hm3d-like",
    split: Annotated[str, typer.Option(help=SPLIT_HELP)] = "val",
    noise: Annotated[str, typer.Option(help=NOISE_HELP)] = "yolo+gdino",
    relations: Annotated[str, typer.Option(help=RELATIONS_HELP)] = "default",
    episodes: Annotated[int, typer.Option(help="Number of episodes.")] = 30,
    pick: Annotated[str, typer.Option(help=PICK_HELP)] = "spread",
    config: Annotated[
        Path | None,
        typer.Option(help="Evaluation config YAML for the other settings (camera, agent)."),
    ] = None,
    dataset_seed: DatasetSeedOption = None,
    context_strength: ContextStrengthOption = None,
    benchmark_version: BenchmarkVersionOption = None,
    seed: SeedOption = None,
    store: StoreOption = None,
) -> None:
    """Does activation move SER-Nav's frontier choice toward the goal?

    Runs SER-Nav and compares, at every frontier decision, its pick with the pick without
    the activation term; prints the share of decisions activation changed and, of those,
    the share that moved toward the goal (geodesic, ground truth), with a house-level
    interval; then that share against two nulls (a random other reachable frontier, a
    shuffled-activation pick) and the paired excess over each, for all changed decisions
    and split by whether most of the pick's activation came from context within R of a
    goal (docs/experiments.md)."""
    with _outcome(store):
        if pick not in ("first", "spread"):
            raise ConfigError(f"--pick must be 'first' or 'spread', got {pick!r}")
        if episodes < 1:
            raise ConfigError(f"--episodes must be at least 1, got {episodes}")
        base = load_eval_config(config) if config is not None else EvalConfig()
        agent = base.agent if base.agent.name == "sernav" else AgentConfig(name="sernav")
        agent = agent.model_copy(
            update={"sernav": agent.sernav.model_copy(update={"relations": relations})}
        )
        update: dict[str, object] = {
            "dataset": dataset,
            "split": split,
            "episodes": episodes,
            "agent": agent,
            "perception": base.perception.model_copy(update={"noise": noise}),
        }
        if dataset_seed is not None:
            update["dataset_seed"] = dataset_seed
        strength = context_strength_value(context_strength)
        if strength is not None:
            update["context_strength"] = strength
        if benchmark_version is not None:
            update["benchmark_version"] = checked_version(benchmark_version)
        if seed is not None:
            update["seed"] = seed
        cfg = base.model_copy(update=update)
        title = f"activation audit {dataset} {split} {noise} relations {relations}"
        with EpisodeProgress(console, title) as bar:
            summary, decisions = run_audit(
                cfg,
                "first" if pick == "first" else "spread",
                progress=bar.episodes,
                store=store,
                notify=notice,
            )
        write_audit(json_path, cfg, summary, decisions)

        def share(x: float | None) -> str:
            return "-" if x is None else f"{x:.3f}"

        console.print(f"decisions {summary.decisions}", highlight=False)
        for name, part in (
            ("activation", summary.activation),
            ("target evidence alone", summary.target_evidence),
            ("context hypotheses alone", summary.context),
        ):
            console.print(
                f"{name}: changed {part.changed} ({share(part.changed_share)}), of those "
                f"toward the goal {part.toward_goal} ({share(part.toward_goal_share)} "
                f"[{share(part.toward_goal_low)}, {share(part.toward_goal_high)}])",
                highlight=False,
            )
        for comparison in summary.against_null:
            for n in comparison.nulls:
                console.print(
                    f"{comparison.group} ({n.changed} changed): toward {share(n.pick_toward_share)}"
                    f" against {n.null} null {share(n.null_toward_share)}, excess "
                    f"{share(n.excess)} [{share(n.excess_low)}, {share(n.excess_high)}]",
                    highlight=False,
                )
        console.print(f"wrote {escape(str(json_path))}", highlight=False)


def kappa_precision_command(
    json_path: Annotated[
        Path, typer.Option("--json", help="Write the curve, the chosen kappa and every cluster.")
    ],
    dataset: Annotated[str, typer.Option(help=DATASET_HELP)] = "hm3d-like",
    split: Annotated[str, typer.Option(help=SPLIT_HELP)] = "val",
    noise: Annotated[str, typer.Option(help=NOISE_HELP)] = "yolo+gdino",
    episodes: Annotated[
        int | None, typer.Option(help="Episodes per agent, spread over the houses (all).")
    ] = None,
    config: Annotated[
        Path | None,
        typer.Option(help="Evaluation config YAML for the other settings (camera, agents)."),
    ] = None,
    dataset_seed: DatasetSeedOption = None,
    benchmark_version: BenchmarkVersionOption = None,
    store: StoreOption = None,
    results: Annotated[
        Path | None,
        typer.Option(
            help="Also keep every episode run as its cell's record in this experiment "
            "results folder (sernav experiment --out DIR then finds those episodes done)."
        ),
    ] = None,
) -> None:
    """The scale kappa of sigma from the detector (docs/method.md, the rule fixed before
    the runs): runs nearest-frontier and VLFM-style, follows every object cluster they
    build, and prints the precision (share of true targets, ground truth) of the clusters
    whose h^c reaches theta = 0.45 for kappa = 0.50, 0.55, ..., 3.00, and the smallest kappa
    with precision >= 0.9. SER-Nav is never run."""
    with _outcome(store):
        if episodes is not None and episodes < 1:
            raise ConfigError(f"--episodes must be at least 1, got {episodes}")
        base = load_eval_config(config) if config is not None else EvalConfig()
        if benchmark_version is not None:
            base = base.model_copy(update={"benchmark_version": checked_version(benchmark_version)})
        title = f"kappa precision {dataset} {split} {noise} v{base.benchmark_version}"
        with EpisodeProgress(console, title) as bar:
            report = measure_kappa(
                dataset,
                split=split,
                dataset_seed=dataset_seed,
                noise=noise,
                episodes=episodes,
                base=base,
                store=store,
                results=results,
                notify=notice,
                progress=bar.episodes,
            )
        write_kappa_report(json_path, report)
        console.print(
            f"{len(report.clusters)} clusters over {report.episodes} episodes per agent",
            highlight=False,
        )
        for p in report.curve:
            text = "-" if p.precision is None else f"{p.precision:.3f}"
            console.print(
                f"kappa {p.kappa:.2f}  rho >= {p.rho_threshold:.3f}  selected {p.selected:4d}  "
                f"true {p.true_targets:4d}  precision {text}",
                highlight=False,
            )
        if report.chosen_kappa is None:
            console.print("no kappa on the grid reaches precision 0.9", highlight=False)
        else:
            console.print(
                f"chosen kappa {report.chosen_kappa:.2f}: precision "
                f"{report.chosen_precision:.3f} [{report.chosen_low:.3f}, "
                f"{report.chosen_high:.3f}]",
                highlight=False,
            )
        console.print(f"wrote {escape(str(json_path))}", highlight=False)
