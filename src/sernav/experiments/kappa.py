"""The scale kappa of sigma (Eq. 5) from the detector, not from results
(``sernav kappa-precision``; the rule is in docs/method.md, "Rules fixed before the next
measurements").

SER-Nav commits to a cluster when ``h^c = sigma(rho(l*)) [l* is a target label] >= theta``
with ``sigma(x) = 1 - exp(-x / kappa)``, i.e. when the dominant label is a target label and
its reliability ``rho`` reaches ``-kappa ln(1 - theta)``. So for one set of clusters the
precision at every kappa follows from each cluster's largest target-dominant ``rho`` over
its episode, with no rerun. The clusters are the ones the calibration agents
(nearest-frontier and VLFM-style: the cluster store is shared by every agent) build on the
calibration houses (the dataset's own seed: the default); a cluster is a *true target*
when its position lies within ``goal.radius + TRUE_TARGET_MARGIN_M`` of a goal instance's
centre (ground truth, read by this tool only). The rule: the smallest kappa on the grid
0.50, 0.55, ..., 3.00 whose precision is at least 0.9. SER-Nav is never run here.
"""

from __future__ import annotations

import contextlib
import functools
import json
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from sernav.episode.loop import AgentEnv, EpisodeHooks
from sernav.errors import ConfigError
from sernav.experiments.config import EvalConfig, PerceptionConfig
from sernav.experiments.harness.bootstrap import cluster_bootstrap_mean
from sernav.experiments.harness.runner import EpisodeRunner
from sernav.experiments.harness.shared import SharedResults, shared_results
from sernav.experiments.preflight import check_setup
from sernav.experiments.selection import pick_episodes
from sernav.experiments.store import JsonlStore, run_missing, write_text_atomic
from sernav.experiments.tool_store import owned_store
from sernav.experiments.world import config_split
from sernav.geometry import episode_to_plan
from sernav.policy.config import AgentConfig
from sernav.policy.core.agent import Agent
from sernav.sim.dataset import ObjectNavDataset
from sernav.types import Observations
from sernav.vocabulary.relations import RelationSet, load_relations

#: The calibration agents (docs/perception.md): the only agents this tool runs.
KAPPA_AGENTS = ("frontier", "vlfm")
#: The grid of the rule: 0.50, 0.55, ..., 3.00.
KAPPA_GRID = tuple(round(0.5 + 0.05 * i, 2) for i in range(51))
PRECISION_TARGET = 0.9
#: The paper's commitment threshold.
THETA = 0.45
#: A cluster within a goal's half-diagonal plus this (m) of the goal's centre is the goal.
TRUE_TARGET_MARGIN_M = 0.3


@dataclass(frozen=True)
class ClusterTrace:
    """One cluster of one episode: its largest target-dominant reliability and whether it
    is a true target."""

    agent: str
    episode_id: str
    scene_id: str
    cluster_id: int
    #: Largest rho(l*) over the episode's steps at which l* was a target label.
    max_target_rho: float
    true_target: bool


@dataclass(frozen=True)
class PrecisionPoint:
    kappa: float
    #: rho needed for h^c >= theta at this kappa.
    rho_threshold: float
    selected: int
    true_targets: int
    #: true_targets / selected (None when no cluster reaches theta).
    precision: float | None


def rho_threshold(kappa: float, theta: float = THETA) -> float:
    """The reliability at which ``sigma(rho) = theta``."""
    return -kappa * math.log(1.0 - theta)


def precision_curve(
    traces: Sequence[ClusterTrace],
    grid: Sequence[float] = KAPPA_GRID,
    theta: float = THETA,
) -> list[PrecisionPoint]:
    """Precision of the clusters reaching ``theta`` at every kappa of ``grid``."""
    rho = np.array([t.max_target_rho for t in traces], dtype=np.float64)
    true = np.array([t.true_target for t in traces], dtype=bool)
    out: list[PrecisionPoint] = []
    for kappa in grid:
        thr = rho_threshold(kappa, theta)
        chosen = rho >= thr
        n, k = int(chosen.sum()), int((chosen & true).sum())
        out.append(PrecisionPoint(float(kappa), thr, n, k, k / n if n else None))
    return out


def chosen_kappa(curve: Sequence[PrecisionPoint], target: float = PRECISION_TARGET) -> float | None:
    """The rule: the smallest kappa whose precision reaches ``target`` (None: none does)."""
    return next((p.kappa for p in curve if p.precision is not None and p.precision >= target), None)


def _accepted_labels(relations: RelationSet, target: str) -> frozenset[str]:
    """The labels SER-Nav counts as ``target``: it and its synonyms."""
    return frozenset({target, *relations.for_target(target).synonyms})


class ClusterTraceHook(EpisodeHooks):
    """Follows every cluster of the agent's store (through :meth:`Agent.view`) over an
    episode; :meth:`finish`, called after it, classifies each against the episode's goals."""

    def __init__(self, agent_name: str, accepted: Callable[[str], frozenset[str]]) -> None:
        """``accepted(target)``: the labels SER-Nav counts as the target (with synonyms)."""
        self.agent_name = agent_name
        self.accepted = accepted
        self.traces: list[ClusterTrace] = []
        self._rho: dict[int, float] = {}
        self._xy: dict[int, tuple[float, float]] = {}
        self._labels: frozenset[str] = frozenset()

    def on_start(self, env: AgentEnv, agent: Agent) -> None:
        self._rho, self._xy = {}, {}
        self._labels = self.accepted(env.current_episode.object_category)

    def on_act(self, step: int, agent: Agent, env: AgentEnv, observations: Observations) -> None:
        view = agent.view()
        if view is None:
            return
        for cluster in view.clusters:
            # l* as the shared store reads it (multilabel): the most reliable label.
            best_label, best = None, 0.0
            for label in sorted(cluster.labels):
                rho = cluster.label_reliability(label)
                if rho > best:
                    best_label, best = label, rho
            cid = cluster.cluster_id
            self._xy[cid] = cluster.position
            if best_label in self._labels:
                self._rho[cid] = max(self._rho.get(cid, 0.0), best)

    def finish(self, env: AgentEnv) -> tuple[ClusterTrace, ...]:
        """Classify the episode's clusters (call after the episode, before the next); they
        are added to :attr:`traces` and returned."""
        sim = env.unwrapped
        start = sim.start_state
        start_xz = (float(start.position[0]), float(start.position[2]))
        goals = [(g.position[0], g.position[2], g.radius) for g in sim.goals]
        episode = env.current_episode
        found: list[ClusterTrace] = []
        for cid, rho in sorted(self._rho.items()):
            x, z = episode_to_plan(self._xy[cid], start_xz, start.yaw)
            true = any(
                math.hypot(x - gx, z - gz) <= r + TRUE_TARGET_MARGIN_M for gx, gz, r in goals
            )
            found.append(
                ClusterTrace(self.agent_name, episode.episode_id, episode.scene_id, cid, rho, true)
            )
        self.traces.extend(found)
        return tuple(found)


@dataclass(frozen=True)
class KappaReport:
    """What ``sernav kappa-precision --json`` writes."""

    dataset: str
    split: str
    dataset_seed: int | None
    noise: str
    benchmark_version: int
    theta: float
    episodes: int
    agents: tuple[str, ...]
    curve: tuple[PrecisionPoint, ...]
    chosen_kappa: float | None
    #: Precision at the chosen kappa with its house-level 95% interval.
    chosen_precision: float | None
    chosen_low: float | None
    chosen_high: float | None
    clusters: tuple[ClusterTrace, ...]

    def to_json(self) -> dict[str, object]:
        return asdict(self)


#: The store's file of per-episode cluster traces (``--store DIR``).
KAPPA_EPISODES_FILE = "clusters.jsonl"


@dataclass(frozen=True)
class KappaEpisode:
    """One episode of one calibration agent with its clusters' traces: a line of the
    store, so that a stopped measurement resumes where it stopped."""

    agent: str
    episode_id: str
    scene_id: str
    clusters: tuple[ClusterTrace, ...]

    @property
    def key(self) -> str:
        return f"{self.agent}/{self.episode_id}"

    @property
    def ok(self) -> bool:
        return True  # an episode that raised is never written

    def to_json(self) -> dict[str, object]:
        return {
            "key": self.key,
            "agent": self.agent,
            "episode_id": self.episode_id,
            "scene_id": self.scene_id,
            "clusters": [[c.cluster_id, c.max_target_rho, c.true_target] for c in self.clusters],
        }

    @classmethod
    def from_json(cls, data: Mapping[str, object]) -> KappaEpisode:
        """ValueError saying what is wrong with a line that is not one."""
        agent, episode_id, scene_id = (
            data.get("agent"),
            data.get("episode_id"),
            data.get("scene_id"),
        )
        rows = data.get("clusters")
        if not (
            isinstance(agent, str) and isinstance(episode_id, str) and isinstance(scene_id, str)
        ):
            raise ValueError("agent, episode_id and scene_id must be strings")
        if not isinstance(rows, list):
            raise ValueError("clusters must be a list")
        clusters: list[ClusterTrace] = []
        for row in rows:
            if not (
                isinstance(row, list)
                and len(row) == 3
                and isinstance(row[0], int)
                and isinstance(row[1], int | float)
                and isinstance(row[2], bool)
            ):
                raise ValueError(f"a cluster must be [id, rho, true_target], got {row!r}")
            clusters.append(
                ClusterTrace(agent, episode_id, scene_id, row[0], float(row[1]), row[2])
            )
        episode = cls(agent, episode_id, scene_id, tuple(clusters))
        if data.get("key") != episode.key:
            raise ValueError(f"key must be {episode.key!r}")
        return episode


def measure_kappa(
    dataset: str,
    *,
    split: str = "val",
    dataset_seed: int | None = None,
    noise: str = "yolo+gdino",
    episodes: int | None = None,
    base: EvalConfig | None = None,
    store: Path | None = None,
    results: Path | None = None,
    notify: Callable[[str], None] | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> KappaReport:
    """Run the calibration agents on ``episodes`` spread episodes (all: None) in this
    process, trace their clusters and apply the rule. The world (benchmark version, context
    strength) and the run seed are ``base``'s.

    ``store``: a folder that keeps every episode's traces as it finishes (one owner at a
    time, its settings checked against this run's), so that a stopped run resumes and a
    larger ``episodes`` adds only the missing episodes; ``notify`` hears of lines it had to
    drop. ``results``: a harness results folder that also keeps every episode run here as
    the record of its cell, so that an experiment with the same settings (Table 1's
    nearest-frontier and VLFM-style cells) finds those episodes done
    (:mod:`sernav.experiments.harness.shared`)."""
    if results is not None and store is not None and results.resolve() == store.resolve():
        raise ConfigError(f"{results}: --results and --store must be different folders")
    base = base if base is not None else EvalConfig()
    configs = [
        base.model_copy(
            update={
                "dataset": dataset,
                "split": split,
                "dataset_seed": dataset_seed,
                "episodes": episodes,
                "agent": base.agent.model_copy(update={"name": name})
                if base.agent.name == name
                else AgentConfig(name=name),
                "perception": PerceptionConfig(noise=noise),
            }
        )
        for name in KAPPA_AGENTS
    ]
    with contextlib.ExitStack() as held:
        shared = None if results is None else held.enter_context(shared_results(results, notify))
        kept = None
        if store is not None:
            identity = {
                "tool": "sernav kappa-precision",
                "agents": {cfg.agent.name: cfg.run_identity() for cfg in configs},
            }
            kept = held.enter_context(
                owned_store(store, identity, KAPPA_EPISODES_FILE, KappaEpisode.from_json, notify)
            )
        traces, count = _trace_clusters(configs, kept, shared, progress)
    return _report(configs[0], traces, count)


def _trace_clusters(
    configs: Sequence[EvalConfig],
    kept: JsonlStore[KappaEpisode] | None,
    shared: SharedResults | None,
    progress: Callable[[int, int], None] | None,
) -> tuple[list[ClusterTrace], int]:
    """Every cluster trace of each config's agent on its spread episodes (from ``kept``
    where it holds them), in episode order, and the number of episodes per agent; each
    episode run is also kept in ``shared`` (None: nowhere)."""
    traces: list[ClusterTrace] = []
    count = 0
    for n, cfg in enumerate(configs):
        split_data = config_split(cfg)
        check_setup(cfg, split_data.vocabulary)
        chosen = pick_episodes([e.scene_id for e in split_data.episodes], cfg.episodes, "spread")
        count = len(chosen)
        episodes = _agent_episodes(
            cfg,
            split_data,
            chosen,
            kept,
            shared,
            _offset(progress, n * count, len(configs) * count),
        )
        traces.extend(c for episode in episodes for c in episode.clusters)
    if progress is not None:
        progress(len(configs) * count, len(configs) * count)
    return traces, count


def _offset(
    progress: Callable[[int, int], None] | None, start: int, total: int
) -> Callable[[int], None] | None:
    """``progress`` for one agent's part of the run (None stays None)."""
    if progress is None:
        return None
    return lambda done: progress(start + done, total)


def _agent_episodes(
    cfg: EvalConfig,
    split_data: ObjectNavDataset,
    chosen: Sequence[int],
    kept: JsonlStore[KappaEpisode] | None,
    shared: SharedResults | None,
    progress: Callable[[int], None] | None,
) -> list[KappaEpisode]:
    """One agent's traced episodes, run where ``kept`` does not hold them (the runner,
    its simulator and perception, made only then); a run episode's record also goes to
    ``shared``."""
    relations = load_relations("default", split_data.vocabulary)
    hook = ClusterTraceHook(cfg.agent.name, functools.partial(_accepted_labels, relations))
    runner: EpisodeRunner | None = None
    cell = None if shared is None else shared.cell(cfg, split_data)

    def trace(index: int) -> KappaEpisode:
        nonlocal runner
        if runner is None:
            runner = EpisodeRunner(cfg, split_data)
        episode = split_data.episodes[index]
        record = runner.run(index, [hook])
        if not record.ok:  # the rule needs every episode: a failing one stops the run
            raise RuntimeError(f"{cfg.agent.name} episode {episode.episode_id}: {record.error}")
        if shared is not None and cell is not None:
            shared.keep(cell, record)
        return KappaEpisode(
            cfg.agent.name, episode.episode_id, episode.scene_id, hook.finish(runner.env)
        )

    def key(index: int) -> str:
        return f"{cfg.agent.name}/{split_data.episodes[index].episode_id}"

    try:
        return run_missing(chosen, key, kept, trace, progress)
    finally:
        if runner is not None:
            runner.close()


def _report(cfg: EvalConfig, traces: list[ClusterTrace], count: int) -> KappaReport:
    """The rule applied to ``traces``: the curve, the chosen kappa and its precision with
    a house-level interval."""
    curve = precision_curve(traces)
    kappa = chosen_kappa(curve)
    precision = low = high = None
    if kappa is not None:
        thr = rho_threshold(kappa)
        picked = [t for t in traces if t.max_target_rho >= thr]
        est = cluster_bootstrap_mean(
            [float(t.true_target) for t in picked], [t.scene_id for t in picked], seed=0
        )
        precision, low, high = est.mean, est.low, est.high
    return KappaReport(
        dataset=cfg.dataset,
        split=cfg.split,
        dataset_seed=cfg.dataset_seed,
        noise=cfg.perception.noise,
        benchmark_version=cfg.benchmark_version,
        theta=THETA,
        episodes=count,
        agents=KAPPA_AGENTS,
        curve=tuple(curve),
        chosen_kappa=kappa,
        chosen_precision=precision,
        chosen_low=low,
        chosen_high=high,
        clusters=tuple(traces),
    )


def write_kappa_report(path: Path, report: KappaReport) -> None:
    write_text_atomic(path, json.dumps(report.to_json(), indent=1) + "\n", parents=True)


__all__ = [
    "KAPPA_AGENTS",
    "KAPPA_GRID",
    "ClusterTrace",
    "ClusterTraceHook",
    "KappaEpisode",
    "KappaReport",
    "PrecisionPoint",
    "chosen_kappa",
    "measure_kappa",
    "precision_curve",
    "rho_threshold",
    "write_kappa_report",
]
