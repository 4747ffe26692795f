"""The robot commands: ``sernav perception serve``, ``sernav robot run|sim|eval``.

One module so that the wiring moves as a whole into the ``sernav.cli`` package.
"""

from __future__ import annotations

import signal
import threading
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, cast

import typer

from sernav.cli.choices import VOCABULARY_HELP
from sernav.cli.helptext import register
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
)
from sernav.errors import SernavError

if TYPE_CHECKING:
    from sernav.experiments.config import EvalConfig
    from sernav.robot.config import RobotParams
    from sernav.ros2.transport import TransportConfig

robot_app = typer.Typer(help="SER-Nav on a ROS 2 robot (docs/robot.md).", no_args_is_help=True)
perception_app = typer.Typer(help="Perception as a ROS 2 service.", no_args_is_help=True)

ConfigArg = Annotated[Path | None, typer.Option(help="Eval YAML (agent, perception, env).")]
EndpointArg = Annotated[
    str | None,
    typer.Option(help="Zenoh router (rmw_zenohd) endpoint [default: tcp/127.0.0.1:7447]."),
]
ParamsArg = Annotated[Path | None, typer.Option(help="Robot YAML (node: / sim: sections).")]
DriveArg = Annotated[
    str | None,
    typer.Option(
        help="What the simulator executes: action (default, as sernav eval), waypoint, "
        "cmd_vel (default: sim.drive)."
    ),
]
CompressArg = Annotated[
    str | None,
    typer.Option(
        help="Images as CompressedImage: jpeg or png colour, compressedDepth png depth; "
        "none: raw (default: the --params transports). jpeg is lossy: records then differ "
        "from sernav eval's."
    ),
]


def _wire_params(path: Path | None, drive: str | None, compress: str | None) -> RobotParams:
    from sernav.errors import ConfigError
    from sernav.robot.config import Compression, Drive, load_robot_params, with_wire_options

    if drive not in (None, "action", "waypoint", "cmd_vel"):
        raise ConfigError(f"--drive must be action, waypoint or cmd_vel, got {drive!r}")
    if compress not in (None, "none", "jpeg", "png"):
        raise ConfigError(f"--compress must be none, jpeg or png, got {compress!r}")
    return with_wire_options(
        load_robot_params(path), cast("Drive | None", drive), cast("Compression | None", compress)
    )


def _fail(exc: SernavError) -> None:
    typer.echo(f"error: {exc}", err=True)
    raise typer.Exit(code=2)


def _eval_config(path: Path | None) -> EvalConfig:
    from sernav.experiments.config import EvalConfig, load_eval_config

    return load_eval_config(path) if path is not None else EvalConfig()


def _transport(endpoint: str | None) -> TransportConfig:
    """Peers listen on loopback only; the router at ``endpoint`` (rmw_zenoh's default)."""
    from sernav.ros2.transport import DEFAULT_ROUTER_ENDPOINT, TransportConfig

    return TransportConfig(
        endpoint=endpoint or DEFAULT_ROUTER_ENDPOINT, listen=("tcp/127.0.0.1:0",)
    )


def _serve_forever() -> None:
    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    signal.signal(signal.SIGINT, lambda *_: stop.set())
    stop.wait()


def perception_serve(config: ConfigArg = None, endpoint: EndpointArg = None) -> None:
    """Serve the configured perception (simulated, or the models of --perception YAML in the
    config) as sernav_msgs/srv/Perceive on perception/perceive."""
    from sernav.experiments.perception_setup import PerceptionSetup
    from sernav.robot.config import Topics
    from sernav.robot.messages import robot_types
    from sernav.robot.perception_server import PerceptionServer, ServerTopics
    from sernav.ros2.backend import open_node

    try:
        cfg = _eval_config(config)
        setup = PerceptionSetup(
            cfg.perception,
            cfg.seed,
            models=cfg.perception.models,
            benchmark_version=cfg.benchmark_version,
        )
        node = open_node("sernav_perception", "/", _transport(endpoint), robot_types())
        t = Topics()
        server = PerceptionServer(
            node,
            setup.bundle,
            setup.feed if setup.simulated else None,
            ServerTopics(t.perceive, t.ground_truth),
        )
        typer.echo(f"perception serving on {t.perceive}", err=True)
        _serve_forever()
        server.close()
        node.close()
    except SernavError as exc:
        _fail(exc)


def robot_run(
    config: ConfigArg = None,
    params: ParamsArg = None,
    endpoint: EndpointArg = None,
    vocabulary: Annotated[str, typer.Option(help=VOCABULARY_HELP)] = "hm3d",
) -> None:
    """The onboard node: camera and odometry in, waypoints, cmd_vel and status out."""
    from sernav.robot.config import load_robot_params
    from sernav.robot.messages import robot_types
    from sernav.robot.node import RobotNode
    from sernav.ros2.backend import open_node

    try:
        cfg = _eval_config(config)
        p = load_robot_params(params)
        node = open_node("sernav_robot", "/", _transport(endpoint), robot_types())
        robot = RobotNode(node, p.node, cfg.agent, vocabulary)
        typer.echo(f"robot node up; goal on {p.node.topics.goal}", err=True)
        _serve_forever()
        robot.close()
        typer.echo(robot.timing_line(), err=True)
        node.close()
    except SernavError as exc:
        _fail(exc)


def robot_sim(
    config: ConfigArg = None,
    params: ParamsArg = None,
    endpoint: EndpointArg = None,
    episodes: Annotated[int, typer.Option(help="Episodes to drive, from the first.")] = 1,
    realtime: Annotated[bool, typer.Option("--realtime", help="Fixed camera rate.")] = False,
    drive: DriveArg = None,
    compress: CompressArg = None,
) -> None:
    """The simulator as the robot: camera, depth, CameraInfo, odometry and TF out; the
    node's actions, waypoints or cmd_vel in."""
    from sernav.robot.messages import robot_types
    from sernav.robot_sim.sim import SimRobot
    from sernav.ros2.backend import open_node
    from sernav.sim.env import ObjectNavEnv
    from sernav.sim.factory import resolve_dataset

    try:
        cfg = _eval_config(config)
        p = _wire_params(params, drive, compress)
        data = resolve_dataset(
            cfg.dataset, cfg.split, seed=cfg.dataset_seed, benchmark_version=cfg.benchmark_version
        )
        env = ObjectNavEnv(data, config=cfg.env.model_copy(update={"normalize_depth": False}))
        node = open_node("sernav_sim", "/", _transport(endpoint), robot_types())
        sim = SimRobot(node, env, p.sim)
        for index in range(min(episodes, len(env.episodes))):
            result = sim.run(index, realtime=realtime)
            metrics = env.get_metrics()
            typer.echo(f"episode {index}: {result.steps} steps, success {metrics.get('success')}")
        sim.close()
        env.close()
        node.close()
    except SernavError as exc:
        _fail(exc)


def robot_eval(
    dataset: DatasetOption = None,
    split: SplitOption = None,
    agent: AgentOption = None,
    variant: VariantOption = None,
    relations: RelationsOption = None,
    noise: NoiseOption = None,
    perception: PerceptionOption = None,
    episodes: Annotated[int | None, typer.Option(help="Only N episodes (see --pick).")] = None,
    pick: PickOption = None,
    out: Annotated[Path | None, typer.Option(help="Results folder (resumes if present).")] = None,
    config: ConfigOption = None,
    dataset_seed: DatasetSeedOption = None,
    benchmark_version: BenchmarkVersionOption = None,
    seed: SeedOption = None,
    params: ParamsArg = None,
    realtime: Annotated[
        bool, typer.Option("--realtime", help="Real time: a fixed camera rate (sim.rate_hz).")
    ] = False,
    drive: DriveArg = None,
    compress: CompressArg = None,
    endpoint: EndpointArg = None,
) -> None:
    """sernav eval with the agent in a ROS 2 node, perception in a server and the simulator
    as the robot, three processes on loopback (lockstep by default); writes the same
    episodes.jsonl and summary.json as sernav eval.

    Uses the router at --endpoint when one answers there, else starts one in this process.
    """
    from sernav.config import apply_overrides
    from sernav.experiments.preflight import default_out_dir
    from sernav.robot_sim.evaluate import robot_evaluate

    overrides = {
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
    }
    try:
        cfg = apply_overrides(_eval_config(config), overrides)
        out_dir = out or default_out_dir(cfg).with_name(default_out_dir(cfg).name + "-robot")
        result = robot_evaluate(
            cfg,
            out_dir,
            _wire_params(params, drive, compress),
            realtime=realtime,
            endpoint=_transport(endpoint).endpoint,
            notify=lambda m: typer.echo(m, err=True),
        )
        s = result.summary
        typer.echo(
            f"SR {s.get('success')} SPL {s.get('spl')} over {s.get('num_episodes')} episodes"
        )
        typer.echo(f"results: {out_dir}/summary.json, {out_dir}/episodes.jsonl")
        if result.errors:
            typer.echo(
                f"error: {len(result.errors)} episodes failed: {result.errors[0].error}", err=True
            )
            raise typer.Exit(code=1)
    except SernavError as exc:
        _fail(exc)


register(perception_app, "serve", perception_serve)
register(robot_app, "run", robot_run)
register(robot_app, "sim", robot_sim)
register(robot_app, "eval", robot_eval)
