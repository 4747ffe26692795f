"""Does activation move SER-Nav's frontier choice toward the goal? (``sernav activation-audit``)

At every frontier decision of a SER-Nav episode, the frontier that the bias-conditioned
score picks, ``argmax (S0 + A) / (1 + I + C)`` over the reachable frontiers (Eq. 11), is
compared with the frontier the same score picks without the activation term (``A = 0``,
every other term as it was). Where the two differ, activation *changed* the decision; it
moved it *toward the goal* when the geodesic distance from the activated pick's waypoint
to the episode's nearest goal view point is smaller than from the other pick's. The
geodesic distance is ground truth that this tool reads from the simulator; the agent never
sees it and nothing here changes what the agent does (the episode runs as in ``sernav
eval``). Hysteresis is left out of both picks: the question is what the bias does to the
ranking, not how long the agent keeps a choice.

Activation has two sources (Eq. 9): the target evidence ``h^c`` of object clusters (true
targets, and look-alikes or false boxes below the commitment gate) and the context
hypotheses placed near detected related objects. Each decision is also scored with each
source alone (``A`` from the clusters only, from the hypotheses only), so the audit says
which of them moves the choice which way.

**The null.** "Toward" is a strictly smaller geodesic distance, so ties and unreachable
pairs count as not toward and chance is *not* 50% (issue 31 measured about 46-47%). Every
decision is therefore also scored with two nulls: a *random other reachable frontier* in
place of the activated pick (seeded by episode and step), and the pick of a *shuffled
activation* (the same activation values permuted over the reachable frontiers). The audit
reports, over the changed decisions, the toward share of the pick and of each null and
the paired excess (pick minus null, per decision) with a house-level bootstrap interval.

**Informative context.** Each decision also records which share of the activation at the
activated pick comes from context hypotheses lying within R of a goal instance (ground
truth, read by this tool only): the summary splits the comparison into decisions where
that share is above one half ("informative") and the rest.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from sernav.episode.loop import AgentEnv, EpisodeHooks
from sernav.experiments.config import EvalConfig
from sernav.experiments.harness.bootstrap import (
    cluster_bootstrap_mean,
    paired_difference,
    stable_seed,
)
from sernav.experiments.harness.runner import EpisodeRunner
from sernav.experiments.preflight import check_setup
from sernav.experiments.selection import Pick, pick_episodes
from sernav.experiments.store import JsonlStore, run_missing, write_text_atomic
from sernav.experiments.tool_store import owned_store
from sernav.experiments.world import config_split
from sernav.geometry import episode_to_plan
from sernav.policy.core.agent import Agent
from sernav.policy.core.telemetry import FieldSource, FrontierScores, ScoredFrontiers
from sernav.policy.sernav.propagation import bias_conditioned_score, spatial_kernel
from sernav.types import Observations

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class ActivationDecision:
    """One frontier decision: the picks with activation, without it, and with each of its
    two sources alone, and their goal distances (m)."""

    episode_id: str
    scene_id: str
    step: int
    frontiers: int
    with_activation: int
    without_activation: int
    with_goal_m: float
    without_goal_m: float
    #: The pick with activation from the object clusters' target evidence alone.
    target_only: int
    target_only_goal_m: float
    #: The pick with activation from the context hypotheses alone.
    context_only: int
    context_only_goal_m: float
    #: Null 1: a random reachable frontier other than the pick without activation (-1:
    #: there is none), and its goal distance.
    random_other: int = -1
    random_other_goal_m: float = math.inf
    #: Null 2: the pick with the activation values permuted over the reachable frontiers.
    shuffled: int = -1
    shuffled_goal_m: float = math.inf
    #: Share of the activation at the activated pick that comes from context hypotheses
    #: within R of a goal instance (ground truth; 0 without activation there).
    informative_share: float = 0.0

    @property
    def informative(self) -> bool:
        """Most of the activated pick's activation comes from context near a goal."""
        return self.informative_share > 0.5

    def null_toward(self, null: Null) -> bool:
        """The null's pick is nearer the goal than the pick without activation."""
        pick, goal_m = (
            (self.random_other, self.random_other_goal_m)
            if null == "random"
            else (self.shuffled, self.shuffled_goal_m)
        )
        return pick >= 0 and pick != self.without_activation and goal_m < self.without_goal_m

    @property
    def changed(self) -> bool:
        return self.with_activation != self.without_activation

    @property
    def toward_goal(self) -> bool:
        """Activation's pick is nearer the goal than the pick without it."""
        return self.changed and self.with_goal_m < self.without_goal_m

    def source_changed(self, source: Source) -> bool:
        return self._pick(source)[0] != self.without_activation

    def source_toward_goal(self, source: Source) -> bool:
        pick, goal_m = self._pick(source)
        return pick != self.without_activation and goal_m < self.without_goal_m

    def _pick(self, source: Source) -> tuple[int, float]:
        if source == "target":
            return self.target_only, self.target_only_goal_m
        return self.context_only, self.context_only_goal_m


#: The two sources of activation: target evidence of clusters, context hypotheses.
Source = Literal["target", "context"]
#: The two nulls: a random other reachable frontier, a shuffled-activation pick.
Null = Literal["random", "shuffled"]
NULLS: tuple[Null, ...] = ("random", "shuffled")


def pick_with(
    scores: FrontierScores, act: NDArray[np.floating], reachable: NDArray[np.bool_]
) -> int:
    """The frontier S~ picks with activation ``act`` in place of the scored one, among the
    reachable frontiers when any is reachable (as the agent ranks them)."""
    s = bias_conditioned_score(scores.base, act, scores.inhibition, scores.cost)
    ok = np.asarray(reachable, dtype=bool)
    return int(np.argmax(np.where(ok, s, -np.inf))) if ok.any() else int(np.argmax(s))


def null_picks(
    scores: FrontierScores, reachable: NDArray[np.bool_], without: int, rng: np.random.Generator
) -> tuple[int, int]:
    """The two nulls' picks: a random reachable frontier other than ``without`` (-1 when
    there is none) and the pick with the activation permuted over the reachable ones."""
    ok = np.flatnonzero(np.asarray(reachable, dtype=bool))
    others = ok[ok != without]
    random_other = int(rng.choice(others)) if others.size else -1
    act = np.asarray(scores.activation, dtype=np.float64).copy()
    act[ok] = act[ok][rng.permutation(ok.size)]
    return random_other, pick_with(scores, act, reachable)


def informative_share(
    pick_xy: FloatArray,
    hypotheses: FieldSource | None,
    goals_xy: FloatArray,
    total: float,
    radius: float,
) -> float:
    """Share of activation ``total`` at ``pick_xy`` that comes from hypotheses within
    ``radius`` of a goal point (all points in one frame)."""
    if hypotheses is None or total <= 0.0 or hypotheses.xy.shape[0] == 0 or not goals_xy.size:
        return 0.0
    q = np.asarray(hypotheses.xy, dtype=np.float64).reshape(-1, 2)
    part = np.asarray(hypotheses.strength, dtype=np.float64) * spatial_kernel(
        np.linalg.norm(q - pick_xy, axis=1), radius
    )
    near = np.linalg.norm(q[:, None, :] - goals_xy[None, :, :], axis=2).min(axis=1) <= radius
    return float(min(1.0, part[near].sum() / total))


def picks(scores: FrontierScores, reachable: NDArray[np.bool_]) -> tuple[int, int]:
    """The frontier S~ picks with and without the activation term."""
    return (
        pick_with(scores, scores.activation, reachable),
        pick_with(scores, np.zeros_like(scores.activation), reachable),
    )


class ActivationAuditHook(EpisodeHooks):
    """Collects an :class:`ActivationDecision` for every frontier decision of an agent with
    frontier scores and an activation field (a step whose telemetry shows a new frontier
    decision). Reads only; changes nothing."""

    def __init__(self, radius: float = 2.3) -> None:
        """``radius``: the agent's R (hypotheses within it of a goal are informative)."""
        self.decisions: list[ActivationDecision] = []
        self.radius = radius
        self._seen: ScoredFrontiers | None = None

    def on_start(self, env: AgentEnv, agent: Agent) -> None:
        self._seen = None

    def on_act(self, step: int, agent: Agent, env: AgentEnv, observations: Observations) -> None:
        telemetry = agent.telemetry()
        scored = telemetry.frontier_scores
        field = telemetry.field("activation")
        if scored is None or field is None or scored is self._seen:
            return
        self._seen = scored
        scores, reachable, fronts = scored.scores, scored.reachable, scored.frontiers
        with_a, without_a = picks(scores, reachable)
        # The agent has not changed since it scored this step's frontiers (scoring is the
        # step's last decision), so the field's sources split the scored activation exactly.
        waypoints = np.stack([np.asarray(f.waypoint, dtype=np.float64) for f in fronts])
        from_targets = field.sample(waypoints, "target")
        from_context = field.sample(waypoints, "context hypothesis")
        if not np.allclose(from_targets + from_context, scores.activation, rtol=0, atol=1e-12):
            raise RuntimeError("activation audit: the layer's sources changed after scoring")
        target_only = pick_with(scores, from_targets, reachable)
        context_only = pick_with(scores, from_context, reachable)
        sim = env.unwrapped
        start = sim.start_state
        start_xz = (float(start.position[0]), float(start.position[2]))

        def to_plan(xy: FloatArray) -> FloatArray:
            return np.array(
                [episode_to_plan((float(p[0]), float(p[1])), start_xz, start.yaw) for p in xy]
            ).reshape(-1, 2)

        def goal_m(index: int) -> float:
            if index < 0:
                return math.inf
            w = fronts[index].waypoint
            x, z = episode_to_plan((float(w[0]), float(w[1])), start_xz, start.yaw)
            return sim.geodesic_distance_to_goal(x, z)

        episode = env.current_episode
        rng = np.random.default_rng(stable_seed(f"{episode.episode_id}:{step}"))
        random_other, shuffled = null_picks(scores, reachable, without_a, rng)
        hyp = next((src for src in field.sources if src.name == "context hypothesis"), None)
        if hyp is not None:
            hyp = FieldSource(hyp.name, to_plan(hyp.xy), hyp.strength)
        goals_xy = np.array([(g.position[0], g.position[2]) for g in sim.goals]).reshape(-1, 2)
        share = informative_share(
            to_plan(waypoints[with_a : with_a + 1])[0],
            hyp,
            goals_xy,
            float(scores.activation[with_a]),
            self.radius,
        )
        self.decisions.append(
            ActivationDecision(
                episode_id=episode.episode_id,
                scene_id=episode.scene_id,
                step=step,
                frontiers=len(fronts),
                with_activation=with_a,
                without_activation=without_a,
                with_goal_m=goal_m(with_a),
                without_goal_m=goal_m(without_a),
                target_only=target_only,
                target_only_goal_m=goal_m(target_only),
                context_only=context_only,
                context_only_goal_m=goal_m(context_only),
                random_other=random_other,
                random_other_goal_m=goal_m(random_other),
                shuffled=shuffled,
                shuffled_goal_m=goal_m(shuffled),
                informative_share=share,
            )
        )


@dataclass(frozen=True)
class ShareOfChanged:
    """How often one activation (all of it, or one source) changed the pick, and how often
    the changed pick was nearer the goal, with its house-level 95% interval."""

    changed: int
    toward_goal: int
    #: Changed decisions / all decisions.
    changed_share: float | None
    #: Toward-goal decisions / changed decisions.
    toward_goal_share: float | None
    toward_goal_low: float | None
    toward_goal_high: float | None


@dataclass(frozen=True)
class NullExcess:
    """Over the changed decisions of one group: the toward share of the activated pick and
    of a null, and the paired excess (pick minus null) with its house-level interval."""

    null: Null
    changed: int
    pick_toward_share: float | None
    null_toward_share: float | None
    excess: float | None
    excess_low: float | None
    excess_high: float | None


@dataclass(frozen=True)
class NullComparison:
    """The activated pick against both nulls, over one group of changed decisions."""

    #: "all", "informative" (most of the pick's activation from context within R of a
    #: goal) or "uninformative".
    group: str
    nulls: tuple[NullExcess, ...]


@dataclass(frozen=True)
class AuditSummary:
    """Shares over the decisions of one run (fractions)."""

    episodes: int
    decisions: int
    activation: ShareOfChanged
    #: Activation from the clusters' target evidence alone.
    target_evidence: ShareOfChanged
    #: Activation from the context hypotheses alone.
    context: ShareOfChanged
    #: The pick against the nulls: all changed decisions, then split by informative context.
    against_null: tuple[NullComparison, ...] = ()


def null_excess(decisions: Sequence[ActivationDecision], null: Null, seed: int) -> NullExcess:
    """The pick against ``null`` over the changed ``decisions``."""
    changed = [d for d in decisions if d.changed]
    if not changed:
        return NullExcess(null, 0, None, None, None, None, None)
    pick = [float(d.toward_goal) for d in changed]
    base = [float(d.null_toward(null)) for d in changed]
    diff = paired_difference(pick, base, [d.scene_id for d in changed], seed=seed)
    return NullExcess(
        null=null,
        changed=len(changed),
        pick_toward_share=float(np.mean(pick)),
        null_toward_share=float(np.mean(base)),
        excess=diff.mean,
        excess_low=diff.low,
        excess_high=diff.high,
    )


def against_null(decisions: Sequence[ActivationDecision], seed: int) -> tuple[NullComparison, ...]:
    """The comparison with both nulls over all changed decisions and by informative context."""
    groups = (
        ("all", list(decisions)),
        ("informative", [d for d in decisions if d.informative]),
        ("uninformative", [d for d in decisions if not d.informative]),
    )
    return tuple(
        NullComparison(name, tuple(null_excess(ds, n, seed) for n in NULLS)) for name, ds in groups
    )


def share_of_changed(
    changed: Sequence[bool],
    toward: Sequence[bool],
    houses: Sequence[str],
    seed: int,
) -> ShareOfChanged:
    """Counts and shares over decisions; the toward-goal share is over the changed ones,
    its interval resamples houses, then decisions (changed decisions whose picks are equally
    far, or both unreachable, count as not toward)."""
    kept = [(t, h) for c, t, h in zip(changed, toward, houses, strict=True) if c]
    low = high = share = None
    if kept:
        estimate = cluster_bootstrap_mean(
            [float(t) for t, _ in kept], [h for _, h in kept], seed=seed
        )
        share, low, high = estimate.mean, estimate.low, estimate.high
    return ShareOfChanged(
        changed=len(kept),
        toward_goal=sum(t for t, _ in kept),
        changed_share=len(kept) / len(changed) if changed else None,
        toward_goal_share=share,
        toward_goal_low=low,
        toward_goal_high=high,
    )


def summarize(decisions: Sequence[ActivationDecision], episodes: int, seed: int) -> AuditSummary:
    """The shares for activation and for each of its sources."""
    houses = [d.scene_id for d in decisions]
    return AuditSummary(
        episodes=episodes,
        decisions=len(decisions),
        activation=share_of_changed(
            [d.changed for d in decisions], [d.toward_goal for d in decisions], houses, seed
        ),
        target_evidence=share_of_changed(
            [d.source_changed("target") for d in decisions],
            [d.source_toward_goal("target") for d in decisions],
            houses,
            seed,
        ),
        context=share_of_changed(
            [d.source_changed("context") for d in decisions],
            [d.source_toward_goal("context") for d in decisions],
            houses,
            seed,
        ),
        against_null=against_null(decisions, seed),
    )


#: The store's file of per-episode decisions (``--store DIR``).
AUDIT_EPISODES_FILE = "decisions.jsonl"


def _decision_json(decision: ActivationDecision) -> dict[str, object]:
    """A decision as JSON values (an unreachable pick's infinite distance as null)."""
    return {
        k: None if isinstance(v, float) and math.isinf(v) else v
        for k, v in asdict(decision).items()
    }


def _decision_from_json(data: object) -> ActivationDecision:
    if not isinstance(data, dict):
        raise ValueError("a decision must be a JSON object")
    values: dict[str, object] = {}
    for f in fields(ActivationDecision):
        if f.name not in data:
            raise ValueError(f"a decision lacks {f.name!r}")
        v = data[f.name]
        if f.type == "float":
            if v is None:
                v = math.inf
            elif isinstance(v, bool) or not isinstance(v, int | float):
                raise ValueError(f"{f.name} must be a number, got {v!r}")
            else:
                v = float(v)
        elif f.type == "int" and (isinstance(v, bool) or not isinstance(v, int)):
            raise ValueError(f"{f.name} must be an integer, got {v!r}")
        elif f.type == "str" and not isinstance(v, str):
            raise ValueError(f"{f.name} must be a string, got {v!r}")
        values[f.name] = v
    return ActivationDecision(**values)  # type: ignore[arg-type]


@dataclass(frozen=True)
class AuditEpisode:
    """One audited episode and its frontier decisions: a line of the store, so that a
    stopped audit resumes where it stopped."""

    episode_id: str
    decisions: tuple[ActivationDecision, ...]

    @property
    def key(self) -> str:
        return self.episode_id

    @property
    def ok(self) -> bool:
        return True  # an episode that raised is never written

    def to_json(self) -> dict[str, object]:
        return {
            "key": self.key,
            "episode_id": self.episode_id,
            "decisions": [_decision_json(d) for d in self.decisions],
        }

    @classmethod
    def from_json(cls, data: Mapping[str, object]) -> AuditEpisode:
        """ValueError saying what is wrong with a line that is not one."""
        episode_id, rows = data.get("episode_id"), data.get("decisions")
        if not isinstance(episode_id, str) or data.get("key") != episode_id:
            raise ValueError("episode_id must be a string and the key")
        if not isinstance(rows, list):
            raise ValueError("decisions must be a list")
        decisions = tuple(_decision_from_json(r) for r in rows)
        if any(d.episode_id != episode_id for d in decisions):
            raise ValueError(f"a decision of another episode than {episode_id!r}")
        return cls(episode_id, decisions)


def run_audit(
    config: EvalConfig,
    pick: Pick = "spread",
    progress: Callable[[int, int], None] | None = None,
    store: Path | None = None,
    notify: Callable[[str], None] | None = None,
) -> tuple[AuditSummary, list[ActivationDecision]]:
    """Run ``config``'s SER-Nav agent on ``config.episodes`` episodes of its split (spread
    over the houses by default) in this process and audit every frontier decision.

    ``store``: a folder that keeps every episode's decisions as it finishes (one owner at
    a time, its settings checked against this run's), so that a stopped audit resumes and
    a larger ``episodes`` adds only the missing episodes; ``notify`` hears of lines it had
    to drop."""
    if config.agent.name != "sernav":
        raise ValueError(f"the activation audit runs SER-Nav, not '{config.agent.name}'")
    if store is None:
        decisions, count = _audit_episodes(config, pick, None, progress)
    else:
        identity = {"tool": "sernav activation-audit", "run": config.run_identity()}
        with owned_store(
            store, identity, AUDIT_EPISODES_FILE, AuditEpisode.from_json, notify
        ) as kept:
            decisions, count = _audit_episodes(config, pick, kept, progress)
    return summarize(decisions, count, config.seed), decisions


def _audit_episodes(
    config: EvalConfig,
    pick: Pick,
    kept: JsonlStore[AuditEpisode] | None,
    progress: Callable[[int, int], None] | None,
) -> tuple[list[ActivationDecision], int]:
    """Every decision of the chosen episodes (from ``kept`` where it holds them), in
    episode order, and the number of episodes."""
    dataset = config_split(config)
    check_setup(config, dataset.vocabulary)  # a bad relation set fails here, in one line
    chosen = pick_episodes([e.scene_id for e in dataset.episodes], config.episodes, pick)
    hook = ActivationAuditHook(radius=config.agent.sernav.decision.radius)
    runner: EpisodeRunner | None = None

    def audit(index: int) -> AuditEpisode:
        nonlocal runner
        if runner is None:  # the simulator and perception only when an episode runs
            runner = EpisodeRunner(config, dataset)
        episode_id = dataset.episodes[index].episode_id
        before = len(hook.decisions)
        record = runner.run(index, [hook])
        if not record.ok:  # the audit needs every episode: a failing one stops it
            raise RuntimeError(f"episode {episode_id}: {record.error}")
        return AuditEpisode(episode_id, tuple(hook.decisions[before:]))

    def key(index: int) -> str:
        return dataset.episodes[index].episode_id

    def done(count: int) -> None:
        if progress is not None:
            progress(count, len(chosen))

    try:
        episodes = run_missing(chosen, key, kept, audit, done)
    finally:
        if runner is not None:
            runner.close()
    done(len(chosen))
    return [d for episode in episodes for d in episode.decisions], len(chosen)


@dataclass(frozen=True)
class AuditReport:
    """What ``sernav activation-audit --json`` writes: the settings the audit ran with, its
    summary and every decision."""

    dataset: str
    split: str
    #: The world: the dataset seed (None: the dataset's own), the context strength (None:
    #: the dataset's own) and the benchmark version.
    dataset_seed: int | None
    context_strength: float | None
    benchmark_version: int
    noise: str
    relations: str
    hypothesis_placement: str
    seed: int
    summary: AuditSummary
    decisions: tuple[ActivationDecision, ...]

    @classmethod
    def of(
        cls, config: EvalConfig, summary: AuditSummary, decisions: Sequence[ActivationDecision]
    ) -> AuditReport:
        return cls(
            dataset=config.dataset,
            split=config.split,
            dataset_seed=config.dataset_seed,
            context_strength=config.context_strength,
            benchmark_version=config.benchmark_version,
            noise=config.perception.noise,
            relations=config.agent.sernav.relations,
            hypothesis_placement=config.agent.sernav.decision.hypothesis_placement,
            seed=config.seed,
            summary=summary,
            decisions=tuple(decisions),
        )

    def to_json(self) -> dict[str, object]:
        """The JSON document; each decision also says whether activation ``changed`` it."""
        return {
            "dataset": self.dataset,
            "split": self.split,
            "dataset_seed": self.dataset_seed,
            "context_strength": self.context_strength,
            "benchmark_version": self.benchmark_version,
            "noise": self.noise,
            "relations": self.relations,
            "hypothesis_placement": self.hypothesis_placement,
            "seed": self.seed,
            "summary": asdict(self.summary)
            | {
                "against_null": [
                    {"group": c.group, "nulls": [asdict(n) for n in c.nulls]}
                    for c in self.summary.against_null
                ]
            },
            "decisions": [
                asdict(d) | {"changed": d.changed, "informative": d.informative}
                for d in self.decisions
            ],
        }


def write_audit(
    path: Path,
    config: EvalConfig,
    summary: AuditSummary,
    decisions: Sequence[ActivationDecision],
) -> None:
    """The summary, the settings it ran with and every decision, as JSON."""
    report = AuditReport.of(config, summary, decisions)
    write_text_atomic(path, json.dumps(report.to_json(), indent=1) + "\n", parents=True)


__all__ = [
    "ActivationAuditHook",
    "ActivationDecision",
    "AuditEpisode",
    "AuditReport",
    "AuditSummary",
    "NullComparison",
    "NullExcess",
    "ShareOfChanged",
    "against_null",
    "informative_share",
    "null_excess",
    "null_picks",
    "pick_with",
    "picks",
    "run_audit",
    "share_of_changed",
    "summarize",
    "write_audit",
]
