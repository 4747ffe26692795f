"""The episode runner: evaluates an agent over a split, in parallel, resumably.

The runner is the only place where the simulator and the agent meet. Per step it hands the
agent the agent-visible observations and publishes the ground-truth frame to the simulated
perception's feed; the agent object never receives the environment.

Results: ``DIR/run.json`` (the run's identity), ``DIR/episodes.jsonl`` (one line per
finished episode, see :mod:`sernav.experiments.store`), ``DIR/summary.json``. Rerunning on
the same ``DIR`` resumes: finished episodes are skipped. Every random choice is seeded from
``(config.seed, episode_id)``, so results are identical for any number of workers.
"""

from __future__ import annotations

import json
import math
import multiprocessing
import os
import threading
import time
import traceback
from collections.abc import Callable, Iterable
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from sernav.errors import ConfigError
from sernav.experiments.config import EvalConfig
from sernav.experiments.perception_setup import PerceptionSetup
from sernav.experiments.store import ResultsStore
from sernav.experiments.summary import summarize
from sernav.experiments.taxonomy import classify_outcome
from sernav.policy.base import Agent
from sernav.policy.navigation import NavigationAgent
from sernav.policy.registry import SensorSpec, build_agent
from sernav.sim.dataset import ObjectNavDataset
from sernav.sim.env import ObjectNavEnv
from sernav.sim.factory import resolve_dataset
from sernav.types import AGENT_OBSERVATION_KEYS, Observations

ProgressFn = Callable[[int, int], None]
#: ``on_step(step, agent, env)``: called after the agent chose its action for ``step``
#: (for pictures and tools such as ``sernav viz fields``; it must not change anything).
StepHook = Callable[[int, Agent, ObjectNavEnv], None]


def agent_view(obs: Observations) -> Observations:
    """The observations an agent may read (no ``semantic``: that is simulator state)."""
    return {k: obs[k] for k in AGENT_OBSERVATION_KEYS if k in obs}


@dataclass
class EpisodeRunner:
    """Runs single episodes in one process (one env, perception feed and renderer)."""

    config: EvalConfig
    dataset: ObjectNavDataset
    viz_dir: Path | None = None
    notify: Callable[[str], None] | None = None

    def __post_init__(self) -> None:
        self._env = ObjectNavEnv(self.dataset, config=self.config.env, notify=self.notify)
        self._perception = PerceptionSetup(
            self.config.perception, self.config.seed, models=self.config.perception.models
        )
        env_cfg = self.config.env
        self._sensors = SensorSpec(
            intrinsics=env_cfg.intrinsics,
            min_depth=env_cfg.min_depth,
            max_depth=env_cfg.max_depth,
            camera_height=env_cfg.camera_height,
        )

    def close(self) -> None:
        self._env.close()

    def run(self, index: int, on_step: StepHook | None = None) -> dict[str, Any]:
        ep = self.dataset.episodes[index]
        record: dict[str, Any] = {
            "key": ep.episode_id,
            "episode_index": index,
            "episode_id": ep.episode_id,
            "scene_id": ep.scene_id,
            "object_category": ep.object_category,
            "agent": self.config.agent.name,
            "variant": self.config.agent.variant,
        }
        t0 = time.perf_counter()
        env = self._env
        trajectory: list[tuple[float, float, float]] = []
        try:
            obs = env.reset(episode_index=index)
            perception = self._perception
            agent = build_agent(
                self.config.agent, perception.bundle, self._sensors, self.dataset.vocabulary
            )
            perception.publish(obs, env)
            agent.reset(ep.object_category)
            trajectory.append(_pose(env))
            frames: list[Any] | None = (
                [] if self.viz_dir is not None and self.config.video else None
            )
            while not env.episode_over:
                rgb = obs["rgb"]
                action = agent.act(agent_view(obs))
                if on_step is not None:
                    on_step(env.elapsed_steps, agent, env)
                if frames is not None:
                    from sernav.viz.episode import video_frame

                    if isinstance(agent, NavigationAgent):  # pictures need the shared maps
                        frames.append(video_frame(agent, env, np.asarray(rgb, dtype=np.uint8)))
                obs = env.step(action)
                perception.publish(obs, env)
                trajectory.append(_pose(env))
            metrics = env.get_metrics()
            debug = agent.debug_state()
            record.update(
                metrics={k: _finite(v) for k, v in metrics.items()},
                steps=env.elapsed_steps,
                error=None,
                stop_reason=debug.stop_reason,
                final_phase=debug.phase,
                decision_ms=debug.extras.get("decision_ms_mean"),
                llm_calls=int(debug.extras.get("llm_calls", 0)),
            )
            record["failure_reason"] = classify_outcome(record, env, debug, trajectory)
            if self.viz_dir is not None:
                from sernav.viz.episode import save_episode_pictures

                save_episode_pictures(self.viz_dir, env, agent, trajectory, record, frames)
        except Exception as exc:  # one failing episode never stops a run
            record.update(
                metrics=None,
                steps=env.elapsed_steps if env.episode_over or trajectory else 0,
                error=f"{type(exc).__name__}: {exc}",
                traceback=traceback.format_exc(limit=8),
                failure_reason="error",
            )
        record["seconds"] = round(time.perf_counter() - t0, 4)
        return record


def _pose(env: ObjectNavEnv) -> tuple[float, float, float]:
    s = env.agent_state
    return (s.position[0], s.position[2], s.yaw)


def _finite(v: float) -> float | None:
    return float(v) if math.isfinite(v) else None


# ---------------------------------------------------------------------- process pool

_WORKER: EpisodeRunner | None = None  # one runner per worker process, set by the initializer


def _exit_with_parent(parent_pid: int) -> None:
    """Exit this worker once its parent is gone: a run killed with SIGKILL would otherwise
    leave its pool processes (and their renderers) waiting forever."""

    def watch() -> None:
        while os.getppid() == parent_pid:
            time.sleep(1.0)
        os._exit(1)

    threading.Thread(target=watch, name="sernav-parent-watch", daemon=True).start()


def _init_worker(config_json: str, split_file: str, viz_dir: str | None, parent_pid: int) -> None:
    global _WORKER
    _exit_with_parent(parent_pid)
    cfg = EvalConfig.model_validate_json(config_json)
    data = ObjectNavDataset.load(Path(split_file))
    _WORKER = EpisodeRunner(cfg, data, Path(viz_dir) if viz_dir else None)


def _run_in_worker(index: int) -> dict[str, Any]:
    assert _WORKER is not None, "worker not initialised"
    return _WORKER.run(index)


# ------------------------------------------------------------------------- evaluate


@dataclass(frozen=True)
class EvalResult:
    summary: dict[str, Any]
    out_dir: Path
    new_episodes: int


def prepare_run(config: EvalConfig, out_dir: Path, progress: ProgressFn | None = None) -> Path:
    """Build/locate the dataset and check ``out_dir`` belongs to this run; return split file."""
    out_dir.mkdir(parents=True, exist_ok=True)
    identity = config.run_identity()
    run_file = out_dir / "run.json"
    if run_file.exists():
        previous = json.loads(run_file.read_text(encoding="utf-8"))
        if previous.get("identity") != identity:
            raise ConfigError(
                f"{out_dir}: holds results of a different run configuration "
                "(use another --out folder, or the same options as before to resume)"
            )
    data = resolve_dataset(
        config.dataset, config.split, seed=config.dataset_seed, progress=progress
    )
    split_file = data.root / data.split / f"{data.split}.json.gz"
    tmp = run_file.with_suffix(".tmp")
    tmp.write_text(
        json.dumps({"identity": identity, "split_file": str(split_file)}, indent=2),
        encoding="utf-8",
    )
    tmp.replace(run_file)
    return split_file


def evaluate(
    config: EvalConfig,
    out_dir: Path,
    progress: ProgressFn | None = None,
    notify: Callable[[str], None] | None = None,
    dataset_progress: ProgressFn | None = None,
) -> EvalResult:
    """Evaluate ``config`` into ``out_dir`` (resuming what is there) and summarise."""
    out_dir = Path(out_dir)
    split_file = prepare_run(config, out_dir, dataset_progress)
    data = ObjectNavDataset.load(split_file)
    count = (
        len(data.episodes) if config.episodes is None else min(config.episodes, len(data.episodes))
    )
    store = ResultsStore(out_dir / "episodes.jsonl")
    pending = [i for i in range(count) if data.episodes[i].episode_id not in store]
    viz_dir = out_dir / "viz" if config.save_viz or config.video else None
    done = count - len(pending)
    if progress is not None:
        progress(done, count)
    if pending:
        for record in _run_all(config, data, split_file, pending, viz_dir, notify):
            store.append(record)
            done += 1
            if progress is not None:
                progress(done, count)
    wanted = {data.episodes[i].episode_id for i in range(count)}
    records = [r for r in store.records() if r["key"] in wanted]
    summary = summarize(records)
    tmp = out_dir / "summary.json.tmp"
    tmp.write_text(json.dumps(summary, indent=2, sort_keys=True), encoding="utf-8")
    tmp.replace(out_dir / "summary.json")
    return EvalResult(summary=summary, out_dir=out_dir, new_episodes=len(pending))


def _run_all(
    config: EvalConfig,
    data: ObjectNavDataset,
    split_file: Path,
    pending: list[int],
    viz_dir: Path | None,
    notify: Callable[[str], None] | None,
) -> Iterable[dict[str, Any]]:
    if config.workers == 1 or len(pending) == 1:
        runner = EpisodeRunner(config, data, viz_dir, notify=notify)
        try:
            for i in pending:
                yield runner.run(i)
        finally:
            runner.close()
        return
    ctx = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(
        max_workers=min(config.workers, len(pending)),
        mp_context=ctx,
        initializer=_init_worker,
        initargs=(
            config.model_dump_json(),
            str(split_file),
            str(viz_dir) if viz_dir else None,
            os.getpid(),
        ),
    ) as pool:
        # Keep a bounded number of tasks in flight so an interrupted run loses little.
        queue = list(pending)
        futures: set[Future[dict[str, Any]]] = set()
        while queue or futures:
            while queue and len(futures) < 2 * config.workers:
                futures.add(pool.submit(_run_in_worker, queue.pop(0)))
            finished, futures = wait(futures, return_when=FIRST_COMPLETED)
            for fut in finished:
                yield fut.result()
