"""The scale kappa of sigma (Eq. 5) from the detector, not from results
(``sernav kappa-precision``; the rule is in docs/method.md, "Rules fixed before the next
measurements").

SER-Nav commits to a cluster when ``h^c = sigma(rho(l*)) [l* is a target label] >= theta``
with ``sigma(x) = 1 - exp(-x / kappa)``, i.e. when the dominant label is a target label and
its reliability ``rho`` reaches ``-kappa ln(1 - theta)``. So for one set of clusters the
precision at every kappa follows from each cluster's largest target-dominant ``rho`` over
its episode, with no rerun. The clusters are the ones the calibration agents
(nearest-frontier and VLFM-style: the cluster store is shared by every agent) build on the
calibration houses; a cluster is a *true target* when its position lies within
``goal.radius + TRUE_TARGET_MARGIN_M`` of a goal instance's centre (ground truth, read by
this tool only). The rule: the smallest kappa on the grid 0.50, 0.55, ..., 3.00 whose
precision is at least 0.9. SER-Nav is never run here.
"""

from __future__ import annotations

import functools
import json
import math
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from sernav.episode.loop import AgentEnv, EpisodeHooks, run_episode
from sernav.experiments.config import EvalConfig, PerceptionConfig
from sernav.experiments.harness.bootstrap import cluster_bootstrap_mean
from sernav.experiments.perception_setup import PerceptionSetup
from sernav.experiments.preflight import check_setup
from sernav.experiments.selection import pick_episodes
from sernav.experiments.store import write_text_atomic
from sernav.geometry import episode_to_plan
from sernav.policy.config import AgentConfig
from sernav.policy.core.agent import Agent
from sernav.policy.registry import build_agent
from sernav.sim.dataset import ObjectNavDataset
from sernav.sim.env import ObjectNavEnv
from sernav.sim.factory import resolve_dataset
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

    def finish(self, env: AgentEnv) -> None:
        """Classify the episode's clusters (call after the episode, before the next)."""
        sim = env.unwrapped
        start = sim.start_state
        start_xz = (float(start.position[0]), float(start.position[2]))
        goals = [(g.position[0], g.position[2], g.radius) for g in sim.goals]
        episode = env.current_episode
        for cid, rho in sorted(self._rho.items()):
            x, z = episode_to_plan(self._xy[cid], start_xz, start.yaw)
            true = any(
                math.hypot(x - gx, z - gz) <= r + TRUE_TARGET_MARGIN_M for gx, gz, r in goals
            )
            self.traces.append(
                ClusterTrace(self.agent_name, episode.episode_id, episode.scene_id, cid, rho, true)
            )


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


def measure_kappa(
    dataset: str,
    *,
    split: str = "val",
    dataset_seed: int | None = 0,
    noise: str = "yolo+gdino",
    episodes: int | None = None,
    base: EvalConfig | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> KappaReport:
    """Run the calibration agents on ``episodes`` spread episodes (all: None) in this
    process, trace their clusters and apply the rule. The world (benchmark version, context
    strength) and the run seed are ``base``'s."""
    base = base if base is not None else EvalConfig()
    traces: list[ClusterTrace] = []
    chosen_count = 0
    total = len(KAPPA_AGENTS)
    for n, agent_name in enumerate(KAPPA_AGENTS):
        cfg = base.model_copy(
            update={
                "dataset": dataset,
                "split": split,
                "dataset_seed": dataset_seed,
                "episodes": episodes,
                "agent": base.agent.model_copy(update={"name": agent_name})
                if base.agent.name == agent_name
                else AgentConfig(name=agent_name),
                "perception": PerceptionConfig(noise=noise),
            }
        )
        data = resolve_dataset(
            cfg.dataset,
            cfg.split,
            seed=cfg.dataset_seed,
            context_strength=cfg.context_strength,
            benchmark_version=cfg.benchmark_version,
        )
        split_data = ObjectNavDataset.load(data.root / data.split / f"{data.split}.json.gz")
        check_setup(cfg, split_data.vocabulary)
        relations = load_relations("default", split_data.vocabulary)
        accepted = functools.partial(_accepted_labels, relations)

        chosen = pick_episodes([e.scene_id for e in split_data.episodes], episodes, "spread")
        chosen_count = len(chosen)
        perception = PerceptionSetup(
            cfg.perception,
            cfg.seed,
            models=cfg.perception.models,
            benchmark_version=cfg.benchmark_version,
        )
        env = AgentEnv(ObjectNavEnv(split_data, config=cfg.env), perception)
        hook = ClusterTraceHook(agent_name, accepted)
        try:
            for done, index in enumerate(chosen):
                if progress is not None:
                    progress(n * len(chosen) + done, total * len(chosen))
                agent = build_agent(
                    cfg.agent, perception.bundle, cfg.env.sensor_spec(), split_data.vocabulary
                )
                run_episode(env, agent, index, [hook])
                hook.finish(env)
        finally:
            env.close()
        traces.extend(hook.traces)
    if progress is not None:
        progress(total * chosen_count, total * chosen_count)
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
        dataset=dataset,
        split=split,
        dataset_seed=dataset_seed,
        noise=noise,
        benchmark_version=base.benchmark_version,
        theta=THETA,
        episodes=chosen_count,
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
    "KappaReport",
    "PrecisionPoint",
    "chosen_kappa",
    "measure_kappa",
    "precision_curve",
    "rho_threshold",
    "write_kappa_report",
]
