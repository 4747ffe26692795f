"""Pictures: ``sernav render`` (what the simulator shows of one episode) and ``sernav viz``
(agents' internals on the map)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from sernav.cli.choices import DATASET_HELP, NOISE_HELP, RELATIONS_HELP, SPLIT_HELP, VARIANT_HELP
from sernav.cli.helptext import register
from sernav.cli.options import (
    BenchmarkVersionOption,
    DatasetSeedOption,
    EpisodeOption,
    SeedOption,
    check_episode,
    console,
    fail,
    notice,
)
from sernav.config import apply_overrides, asked_benchmark_version
from sernav.episode.loop import AgentEnv, EpisodeHooks
from sernav.errors import SernavError
from sernav.experiments.config import EvalConfig
from sernav.experiments.harness.runner import EpisodeRunner
from sernav.experiments.preflight import check_setup, check_writable
from sernav.policy.core.agent import Agent
from sernav.sim.catalog import load_catalog
from sernav.sim.env import ObjectNavEnv
from sernav.sim.factory import resolve_dataset
from sernav.types import Observations
from sernav.viz.episode import start_frame
from sernav.viz.fields import has_fields, parse_steps, save_fields
from sernav.viz.house_map import save_house_map
from sernav.viz.images import save_observation_images

app = typer.Typer(help="Pictures of agents' internals.", no_args_is_help=True)


def render(
    dataset: Annotated[str, typer.Option(help=DATASET_HELP)] = ("hm3d-like"),
    split: Annotated[str, typer.Option(help=SPLIT_HELP)] = "val-mini",
    episode: EpisodeOption = 0,
    out: Annotated[Path, typer.Option(help="Output folder.")] = Path("out/render"),
    dataset_seed: DatasetSeedOption = None,
    benchmark_version: BenchmarkVersionOption = None,
) -> None:
    """Write the start view (rgb, depth, semantic) and a top-down map of one episode."""
    try:
        check_writable(out)
        data = resolve_dataset(
            dataset,
            split,
            seed=dataset_seed,
            benchmark_version=asked_benchmark_version(benchmark_version),
        )
        check_episode(episode, data, f"{dataset} {split}")
        env = ObjectNavEnv(data, notify=notice)
        obs = env.reset(episode_index=episode)
        ep = env.current_episode
        out.mkdir(parents=True, exist_ok=True)
        cfg = env.config
        depth_range = (cfg.min_depth, cfg.max_depth) if cfg.normalize_depth else None
        save_observation_images(out, obs, depth_range=depth_range)
        state = env.agent_state
        save_house_map(
            out / "topdown.png",
            env.scene,
            load_catalog(),
            goals=env.goals,
            start=(state.position[0], state.position[2], state.yaw),
            title=f"{ep.episode_id}: find {ep.object_category} "
            f"(geodesic {env.get_metrics()['distance_to_goal']:.1f} m)",
        )
        env.close()
        console.print(f"wrote rgb.png depth.png semantic.png topdown.png to {out}", highlight=False)
    except SernavError as exc:
        fail(exc)


def viz_fields(
    dataset: Annotated[str, typer.Option(help=DATASET_HELP)] = ("hm3d-like"),
    split: Annotated[str, typer.Option(help=SPLIT_HELP)] = "val-mini",
    episode: EpisodeOption = 0,
    steps: Annotated[str, typer.Option(help="Steps to draw, e.g. 20,60,120.")] = "20,60,120",
    variant: Annotated[str, typer.Option(help=VARIANT_HELP)] = "full",
    relations: Annotated[str, typer.Option(help=RELATIONS_HELP)] = "default",
    noise: Annotated[str, typer.Option(help=NOISE_HELP)] = "gdino",
    out: Annotated[Path, typer.Option(help="Output folder.")] = Path("out/fields"),
    dataset_seed: DatasetSeedOption = None,
    benchmark_version: BenchmarkVersionOption = None,
    seed: SeedOption = None,
) -> None:
    """Activation, inhibition and frontier scores of SER-Nav on the map at chosen steps."""
    try:
        wanted = set(parse_steps(steps))
        cfg = apply_overrides(
            EvalConfig(),
            {
                "dataset": dataset,
                "split": split,
                "agent.name": "sernav",
                "agent.sernav.variant": variant,
                "agent.sernav.relations": relations,
                "perception.noise": noise,
                "dataset_seed": dataset_seed,
                "benchmark_version": benchmark_version,
                "seed": seed,
            },
        )
        check_writable(out)
        data = resolve_dataset(
            cfg.dataset, cfg.split, seed=cfg.dataset_seed, benchmark_version=cfg.benchmark_version
        )
        check_episode(episode, data, f"{dataset} {split}")
        check_setup(cfg, data.vocabulary)
        written: list[Path] = []

        class DrawFields(EpisodeHooks):
            def on_act(
                self, step: int, agent: Agent, env: AgentEnv, observations: Observations
            ) -> None:
                telemetry = agent.telemetry() if step in wanted else None
                if telemetry is not None and has_fields(telemetry):
                    ep = env.current_episode
                    title = (
                        f"{ep.episode_id}: find {ep.object_category}, step {step} "
                        f"({telemetry.phase})"
                    )
                    # The whole house at every step: the same extent and scale in each.
                    x0, z0, x1, z1 = env.unwrapped.scene.house.bounds()
                    bounds = (x0 - 0.5, z0 - 0.5, x1 + 0.5, z1 + 0.5)
                    frame = start_frame(env.unwrapped)
                    written.append(save_fields(out, agent, step, title, frame, bounds))

        runner = EpisodeRunner(cfg, data, notify=notice)
        record = runner.run(episode, hooks=[DrawFields()])
        runner.close()
        if record.error:
            raise SernavError(f"episode {episode} failed: {record.error}")
        names = ", ".join(p.name for p in written) or "nothing (the episode ended earlier)"
        console.print(f"wrote {names} to {out}", highlight=False)
    except ValueError as exc:
        console.print(f"[red]error:[/red] {exc}", highlight=False)
        raise typer.Exit(code=2) from None
    except SernavError as exc:
        fail(exc)


register(app, "fields", viz_fields)
