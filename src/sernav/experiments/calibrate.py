"""``sernav calibrate``: measure the simulated perception against real anchors.

Two parts, on the same episodes of one dataset split and noise profile:

1. **Navigation.** The nearest-frontier and VLFM-style agents, and only those (their real
   numbers are published; SER-Nav and ApexNav-style are the test and are never run here),
   are evaluated through the runner on the same episodes (paired). From their records:
   ``frontier_sr``, ``vlfm_sr``, ``vlfm_minus_frontier_sr`` and
   ``vlfm_false_positive_stop_rate`` (the share of VLFM-style episodes that ended with the
   agent's own STOP at a non-target: ``stopped_at_lookalike``, and ``stopped_elsewhere``
   when the agent stopped for a target).
2. **Frame probes.** A fixed, seeded set of views per episode (the 12-view start spin,
   random navigable poses, views facing a goal instance from 1-6 m) is rendered, and the
   episode's perception (the run's seed, the house's pose-keyed noise) is asked what the
   VLFM-style agent asks: the target label alone (a goal phrase as it is, with the category
   it names as the ground truth). Per view: the ITM score of the target and
   its case (target in view, a look-alike in view, only co-occurring context in view,
   nothing related), and the detections with what they really were.

The metrics are fractions. The probe math is in small pure functions (:func:`auroc`,
:func:`context_lift_ratio`, :class:`DetectorCounts`) so it can be tested on synthetic data.
"""

from __future__ import annotations

import itertools
import math
import re
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from sernav.config import DEFAULT_BENCHMARK_VERSION, IMPLICIT_BENCHMARK_VERSION, BenchmarkVersion
from sernav.episode.records import EpisodeRecord
from sernav.experiments.calibration_keys import bootstrap_statistic, dataset_name, key_estimate
from sernav.experiments.calibration_result import (
    CalibrationResult,
    DetectorSummary,
    Distribution,
    NavigationMetrics,
    PairedCounts,
    Samples,
)
from sernav.experiments.config import EvalConfig, PerceptionConfig
from sernav.experiments.goals import goal_category
from sernav.experiments.harness.bootstrap import (
    cluster_bootstrap_mean,
    paired_difference,
    stable_seed,
)
from sernav.experiments.harness.spec import Experiment
from sernav.experiments.selection import pick_episodes
from sernav.experiments.store import write_text_atomic
from sernav.experiments.summary import RunSummary
from sernav.mapping.depth import denormalize_depth
from sernav.perception.profiles import NoiseProfile, load_noise_profile
from sernav.perception.simulated.context import Cooccurrence, load_world_cooccurrence
from sernav.perception.simulated.detector import SimulatedDetector
from sernav.perception.simulated.feed import GroundTruthFeed, SimulatorFrame
from sernav.perception.simulated.frame import FrameAnalysis, FrameAnalyzer
from sernav.perception.simulated.itm import SimulatedITM
from sernav.policy.baselines.vlfm import VlfmParams
from sernav.sim.dataset import ObjectNavDataset
from sernav.sim.env import ObjectNavEnv
from sernav.sim.factory import resolve_dataset
from sernav.types import DEPTH, RGB

#: The agents calibrated against (never SER-Nav or ApexNav-style).
CALIBRATION_AGENTS = ("frontier", "vlfm")
#: Distance bands of the recall table (metres, median depth of the instance).
DISTANCE_BANDS = (0.0, 1.0, 2.0, 3.0, 4.0, 5.0, math.inf)
SPIN_VIEWS = 12
RANDOM_VIEWS = 12
GOAL_VIEWS = 8
#: A visible category this strongly placed with the target makes a context view ...
CONTEXT_STRENGTH = 0.5
#: ... and a view with nothing above this (nor a room prior above it) is "nothing related".
UNRELATED_STRENGTH = 0.2
Case = Literal["target", "lookalike", "context", "unrelated", "weak"]
CASES: tuple[Case, ...] = ("target", "lookalike", "context", "unrelated", "weak")
#: Outcomes that are the agent's own STOP at something that is not the target.
FALSE_POSITIVE_OUTCOMES = ("stopped_at_lookalike", "stopped_elsewhere")


# ----------------------------------------------------------------------------- probe math


def auroc(positive: Sequence[float], negative: Sequence[float]) -> float | None:
    """P(a positive scores above a negative), ties counted half (None if a side is empty)."""
    pos = np.asarray(positive, dtype=np.float64)
    neg = np.asarray(negative, dtype=np.float64)
    if pos.size == 0 or neg.size == 0:
        return None
    both = np.concatenate([pos, neg])
    _, inverse, counts = np.unique(both, return_inverse=True, return_counts=True)
    # average rank of each distinct value (1-based)
    ends = np.cumsum(counts)
    mid = ends - (counts - 1) / 2.0
    ranks = mid[inverse]
    u = ranks[: pos.size].sum() - pos.size * (pos.size + 1) / 2.0
    return float(u / (pos.size * neg.size))


def context_lift_ratio(scores: Mapping[str, Sequence[float]]) -> float | None:
    """Mean lift of views with only co-occurring context in view over the lift of views with
    the target in view, both against views with nothing related
    (``(mean C - mean N) / (mean T - mean N)``; None when a case is empty or T <= N)."""
    t, c, n = (
        np.asarray(scores.get(k, ()), dtype=np.float64) for k in ("target", "context", "unrelated")
    )
    if t.size == 0 or c.size == 0 or n.size == 0:
        return None
    target_lift = float(t.mean() - n.mean())
    if target_lift <= 0.0:
        return None
    return float(c.mean() - n.mean()) / target_lift


def band_of(distance_m: float) -> int:
    return int(np.searchsorted(DISTANCE_BANDS, distance_m, side="right")) - 1


def band_names() -> list[str]:
    out = []
    for lo, hi in itertools.pairwise(DISTANCE_BANDS):
        out.append(f">{lo:g} m" if math.isinf(hi) else f"{lo:g}-{hi:g} m")
    return out


@dataclass
class DetectorCounts:
    """Detections of the target label, counted at one confidence cut."""

    #: Detections at or above the cut, by kind.
    correct: int = 0
    confused: int = 0
    hallucinated: int = 0
    #: Visible target instances, and those detected with the right label, by distance band.
    visible: list[int] = field(default_factory=lambda: [0] * (len(DISTANCE_BANDS) - 1))
    found: list[int] = field(default_factory=lambda: [0] * (len(DISTANCE_BANDS) - 1))
    frames: int = 0

    def add_frame(
        self,
        visible_distances: dict[int, float],
        detections: Sequence[tuple[str, int | None, float]],
        cut: float,
    ) -> None:
        """One view: the visible target instances (id -> distance) and the target-label
        detections ``(kind, instance id, confidence)``."""
        self.frames += 1
        found_ids: set[int] = set()
        for kind, iid, confidence in detections:
            if confidence < cut:
                continue
            if kind == "correct":
                self.correct += 1
                if iid is not None:
                    found_ids.add(iid)
            elif kind == "confused":
                self.confused += 1
            else:
                self.hallucinated += 1
        for iid, distance in visible_distances.items():
            b = band_of(distance)
            self.visible[b] += 1
            self.found[b] += iid in found_ids

    @property
    def detections(self) -> int:
        return self.correct + self.confused + self.hallucinated

    def precision(self) -> float | None:
        return _ratio(self.correct, self.detections)

    def recall(self) -> float | None:
        return _ratio(sum(self.found), sum(self.visible))

    def summary(self) -> DetectorSummary:
        return DetectorSummary(
            precision=self.precision(),
            recall=self.recall(),
            detections=self.detections,
            false_positives_per_frame=_ratio(self.confused + self.hallucinated, self.frames),
            lookalike_per_frame=_ratio(self.confused, self.frames),
            hallucinations_per_frame=_ratio(self.hallucinated, self.frames),
            recall_by_band=[_ratio(f, v) for f, v in zip(self.found, self.visible, strict=True)],
            visible_by_band=list(self.visible),
        )


def _ratio(a: float, b: float) -> float | None:
    return None if b == 0 else float(a) / float(b)


def classify_view(
    analysis: FrameAnalysis,
    target: str,
    lookalikes: frozenset[str],
    world: Cooccurrence,
    min_pixels: int,
) -> Case:
    """Which ITM case a view is (ground truth; see the module docstring)."""
    lookup = analysis.lookup
    areas = analysis.category_areas
    visible = [
        lookup.categories[k]
        for k in np.flatnonzero(areas >= min_pixels)
        if not lookup.structural_category[k]
    ]
    if target in visible:
        return "target"
    if any(c in lookalikes for c in visible):
        return "lookalike"
    strength = max((world.strength(target, c) for c in visible), default=0.0)
    floor = analysis.floor_room_areas
    room = 0.0
    if float(floor.sum()) > 0.0:
        priors = np.array([world.room_prior(target, r) for r in lookup.room_types])
        room = float(np.dot(floor / floor.sum(), priors))
    if strength >= CONTEXT_STRENGTH or room >= CONTEXT_STRENGTH:
        return "context"
    if strength < UNRELATED_STRENGTH and room < UNRELATED_STRENGTH:
        return "unrelated"
    return "weak"


# ----------------------------------------------------------------------------- the probes


@dataclass(frozen=True)
class ProbeView:
    position: tuple[float, float, float]
    yaw: float
    kind: str  # spin, random, goal


def probe_views(env: ObjectNavEnv, rng: np.random.Generator) -> list[ProbeView]:
    """The probe poses of the current episode (deterministic in ``rng``)."""
    start, yaw0 = env.agent_state.position, env.agent_state.yaw
    views = [
        ProbeView(start, yaw0 + k * 2 * math.pi / SPIN_VIEWS, "spin") for k in range(SPIN_VIEWS)
    ]
    points = env.nav_grid.navigable_points(env.nav_grid.largest_component())
    if len(points) == 0:
        return views
    for p in rng.choice(len(points), size=min(RANDOM_VIEWS, len(points)), replace=False):
        x, z = points[int(p)]
        views.append(
            ProbeView(
                (float(x), start[1], float(z)), float(rng.uniform(-math.pi, math.pi)), "random"
            )
        )
    goals = env.goals
    half_fov = 0.5 * math.radians(env.config.hfov_deg)
    if goals:
        for _ in range(GOAL_VIEWS):
            goal = goals[int(rng.integers(len(goals)))]
            gx, gz = goal.position[0], goal.position[2]
            d = np.hypot(points[:, 0] - gx, points[:, 1] - gz)
            near = np.flatnonzero((d >= 1.0) & (d <= 6.0))
            if near.size == 0:
                continue
            x, z = points[int(near[int(rng.integers(near.size))])]
            # towards the goal (yaw 0 faces -z), anywhere in the field of view
            yaw = math.atan2(-(gx - x), -(gz - z)) + rng.uniform(-1.0, 1.0) * half_fov
            views.append(ProbeView((float(x), start[1], float(z)), yaw, "goal"))
    return views


@dataclass
class ProbeResult:
    scores: dict[str, list[float]] = field(default_factory=lambda: {c: [] for c in CASES})
    visible_scores: list[float] = field(default_factory=list)
    absent_scores: list[float] = field(default_factory=list)
    at_cut: DetectorCounts = field(default_factory=DetectorCounts)
    raw: DetectorCounts = field(default_factory=DetectorCounts)
    #: Confidences of target-label detections by kind (for the plot).
    confidences: dict[str, list[float]] = field(
        default_factory=lambda: {"correct": [], "confused": [], "hallucinated": []}
    )
    views: int = 0
    episodes: int = 0
    #: Per episode, for the house-level intervals: its house, each view's case and ITM
    #: score, and its target-label counts at the VLFM-style cut (right detections, all
    #: detections, visible target instances found, visible).
    episode_houses: list[str] = field(default_factory=list)
    episode_cases: list[list[Case]] = field(default_factory=list)
    episode_scores: list[list[float]] = field(default_factory=list)
    episode_counts: list[tuple[int, int, int, int]] = field(default_factory=list)

    def at_cut_totals(self) -> tuple[int, int, int, int]:
        c = self.at_cut
        return (c.correct, c.detections, sum(c.found), sum(c.visible))


def vlfm_cut(profile: NoiseProfile, label: str, params: VlfmParams) -> float:
    """The confidence the VLFM-style agent demands of ``label``'s detector."""
    if profile.detector_for(label) == "yolo":
        return params.yolo_confidence
    return params.open_vocabulary_confidence


def run_probes(
    data: ObjectNavDataset,
    indices: Sequence[int],
    config: EvalConfig,
    world: Cooccurrence,
    progress: Callable[[int, int], None] | None = None,
) -> ProbeResult:
    """Render the probe views of ``indices`` and measure the perception on them."""
    profile = load_noise_profile(
        config.perception.noise,
        config.perception.noise_scale,
        benchmark_version=config.benchmark_version,
    )
    feed = GroundTruthFeed()
    analyzer = FrameAnalyzer()
    detector = SimulatedDetector(profile, feed, config.seed, analyzer)
    itm = SimulatedITM(profile, feed, config.seed, world, analyzer)
    env = ObjectNavEnv(data, config=config.env)
    cfg = config.env
    min_pixels = profile.visibility.min_pixels
    out = ProbeResult()
    if progress is not None:
        progress(0, len(indices))
    try:
        for n, index in enumerate(indices):
            env.reset(episode_index=index)
            ep = env.current_episode
            target = ep.object_category
            # A goal phrase (ovon-like, --goal) is asked as it is; what counts as the target
            # in view is the category it names (a category id names itself).
            truth = goal_category(target) or target
            lookalikes = profile.itm_lookalikes_of(truth)
            cut = vlfm_cut(profile, target, config.agent.vlfm)
            rng = np.random.default_rng([config.seed, _stable(ep.episode_id)])
            key = f"probe/{ep.scene_id}:{ep.episode_id}"
            before = out.at_cut_totals()
            cases: list[Case] = []
            scores: list[float] = []
            for step, view in enumerate(probe_views(env, rng)):
                obs = env.render_at(view.position, view.yaw)
                frame = SimulatorFrame.from_observations(
                    obs,
                    env.instance_table,
                    key,
                    step,
                    pose=(view.position[0], view.position[2], view.yaw),
                    house_key=ep.scene_id,
                )
                feed.publish(frame)
                rgb = np.asarray(obs[RGB], dtype=np.uint8)
                # The agents' own conversion (0 = no hit), so the detector sees the depth
                # an agent would hand it from this view.
                depth = denormalize_depth(
                    np.asarray(obs[DEPTH], dtype=np.float32), cfg.min_depth, cfg.max_depth
                )
                analysis = analyzer.analyse(frame)
                score = itm.score(rgb, target)
                case = classify_view(analysis, truth, lookalikes, world, min_pixels)
                out.scores[case].append(score)
                cases.append(case)
                scores.append(score)
                (out.visible_scores if case == "target" else out.absent_scores).append(score)
                visible = _visible_targets(analysis, truth, depth, min_pixels)
                traced = detector.detect_with_truth(rgb, depth, [target])
                dets = [(t.truth.kind, t.truth.instance_id, t.detection.confidence) for t in traced]
                out.raw.add_frame(visible, dets, 0.0)
                out.at_cut.add_frame(visible, dets, cut)
                for kind, _, confidence in dets:
                    out.confidences[kind].append(confidence)
                out.views += 1
            out.episodes += 1
            after = out.at_cut_totals()
            out.episode_houses.append(ep.scene_id)
            out.episode_cases.append(cases)
            out.episode_scores.append(scores)
            out.episode_counts.append(
                (
                    after[0] - before[0],
                    after[1] - before[1],
                    after[2] - before[2],
                    after[3] - before[3],
                )
            )
            if progress is not None:
                progress(n + 1, len(indices))
    finally:
        env.close()
    return out


def _visible_targets(
    analysis: FrameAnalysis, target: str, depth: NDArray[np.float32], min_pixels: int
) -> dict[int, float]:
    lookup = analysis.lookup
    code = lookup.code(target)
    if code < 0:
        return {}
    out = {}
    for iid in analysis.candidate_ids(min_pixels).tolist():
        if int(lookup.category_of[iid]) == code:
            out[iid] = analysis.geometry(iid, depth).distance_m
    return out


def _stable(text: str) -> int:
    import hashlib

    return int.from_bytes(hashlib.blake2b(text.encode(), digest_size=8).digest(), "little")


# ----------------------------------------------------------------------------- navigation


def navigation_metrics(
    frontier: Sequence[EpisodeRecord], vlfm: Sequence[EpisodeRecord]
) -> NavigationMetrics:
    """SRs, their paired difference and the VLFM-style false-positive stops, from records
    of the same episodes (matched by episode id)."""
    f_by = {r.episode_id: r for r in frontier}
    v_by = {r.episode_id: r for r in vlfm}
    common = [e for e in v_by if e in f_by]
    fs = np.array([float(f_by[e].metric("success") or 0.0) for e in common])
    vs = np.array([float(v_by[e].metric("success") or 0.0) for e in common])
    n = len(common)

    def rate(records: Sequence[EpisodeRecord], outcome: str) -> float | None:
        return _ratio(sum(r.failure_reason == outcome for r in records), len(records))

    v_common = [v_by[e] for e in common]
    fp = sum(_false_positive_stop(r) for r in v_common)
    diff = vs - fs
    se = float(diff.std(ddof=1) / math.sqrt(n)) if n > 1 else None
    return NavigationMetrics(
        episodes=n,
        frontier_sr=float(fs.mean()) if n else None,
        vlfm_sr=float(vs.mean()) if n else None,
        vlfm_minus_frontier_sr=float(diff.mean()) if n else None,
        vlfm_minus_frontier_sr_se=se,
        vlfm_false_positive_stop_rate=_ratio(fp, n),
        frontier_spl=_mean([f_by[e].metric("spl") or 0.0 for e in common]),
        vlfm_spl=_mean([v_by[e].metric("spl") or 0.0 for e in common]),
        paired=PairedCounts(
            both=int(((fs > 0) & (vs > 0)).sum()),
            vlfm_only=int(((fs == 0) & (vs > 0)).sum()),
            frontier_only=int(((fs > 0) & (vs == 0)).sum()),
            neither=int(((fs == 0) & (vs == 0)).sum()),
        ),
        outcomes={
            agent: {
                o: rate(recs, o) for o in sorted({r.failure_reason for r in [*frontier, *vlfm]})
            }
            for agent, recs in (("frontier", [f_by[e] for e in common]), ("vlfm", v_common))
        },
    )


Interval = tuple[float | None, float | None]


def navigation_intervals(
    frontier: Sequence[EpisodeRecord], vlfm: Sequence[EpisodeRecord]
) -> dict[str, Interval]:
    """House-level 95% intervals of the navigation keys of :func:`navigation_metrics` (the
    same common episodes), by the harness's bootstrap: SRs and the false-positive share as
    means, the difference paired."""
    f_by = {r.episode_id: r for r in frontier}
    v_by = {r.episode_id: r for r in vlfm}
    common = [e for e in v_by if e in f_by]
    if not common:
        return {}
    houses = [v_by[e].scene_id for e in common]
    fs = [float(f_by[e].metric("success") or 0.0) for e in common]
    vs = [float(v_by[e].metric("success") or 0.0) for e in common]
    fp = [float(_false_positive_stop(v_by[e])) for e in common]

    def mean_interval(values: list[float], key: str) -> Interval:
        est = cluster_bootstrap_mean(values, houses, seed=stable_seed(f"calibrate/{key}"))
        return (est.low, est.high)

    diff = paired_difference(vs, fs, houses, seed=stable_seed("calibrate/vlfm_minus_frontier_sr"))
    return {
        "frontier_sr": mean_interval(fs, "frontier_sr"),
        "vlfm_sr": mean_interval(vs, "vlfm_sr"),
        "vlfm_minus_frontier_sr": (diff.low, diff.high),
        "vlfm_false_positive_stop_rate": mean_interval(fp, "vlfm_false_positive_stop_rate"),
    }


def _false_positive_stop(record: EpisodeRecord) -> bool:
    """The agent's own STOP at a non-target (``FALSE_POSITIVE_OUTCOMES``)."""
    return record.failure_reason == "stopped_at_lookalike" or (
        record.failure_reason == "stopped_elsewhere" and record.stop_reason == "target"
    )


def probe_intervals(probes: ProbeResult) -> dict[str, Interval]:
    """House-level 95% intervals of the probe keys: each resample draws houses, then
    episodes within them, and measures the key on all views of the drawn episodes."""
    houses = probes.episode_houses
    if not houses:
        return {}
    sizes = np.array([len(c) for c in probes.episode_cases], dtype=np.int64)
    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.int64)
    scores = np.array([x for ep in probes.episode_scores for x in ep], dtype=np.float64)
    cases = np.array([CASES.index(c) for ep in probes.episode_cases for c in ep], dtype=np.int64)
    counts = np.array(probes.episode_counts, dtype=np.int64).reshape(-1, 4)
    ranges = [np.arange(a, a + n) for a, n in zip(starts, sizes, strict=True)]

    def views(idx: np.ndarray) -> np.ndarray:
        return np.concatenate([ranges[i] for i in idx]) if idx.size else np.zeros(0, np.int64)

    def by_case(v: np.ndarray) -> dict[str, NDArray[np.float64]]:
        return {c: scores[v][cases[v] == k] for k, c in enumerate(CASES)}

    def itm_auroc(idx: np.ndarray) -> float | None:
        v = views(idx)
        target = cases[v] == CASES.index("target")
        return auroc(scores[v][target].tolist(), scores[v][~target].tolist())

    def lift(idx: np.ndarray) -> float | None:
        return context_lift_ratio({c: x.tolist() for c, x in by_case(views(idx)).items()})

    def median(idx: np.ndarray) -> float | None:
        v = views(idx)
        return float(np.median(scores[v])) if v.size else None

    def precision(idx: np.ndarray) -> float | None:
        return _ratio(float(counts[idx, 0].sum()), float(counts[idx, 1].sum()))

    def recall(idx: np.ndarray) -> float | None:
        return _ratio(float(counts[idx, 2].sum()), float(counts[idx, 3].sum()))

    statistics: dict[str, Callable[[np.ndarray], float | None]] = {
        "itm_auroc": itm_auroc,
        "itm_context_lift_ratio": lift,
        "itm_median": median,
        "detector_precision": precision,
        "detector_recall": recall,
    }
    return {k: bootstrap_statistic(f, houses, name=k) for k, f in statistics.items()}


def _mean(values: Sequence[float]) -> float | None:
    return float(np.mean(values)) if len(values) else None


# ----------------------------------------------------------------------------- the command


@dataclass(frozen=True)
class CalibrationRequest:
    dataset: str
    split: str
    noise: str
    dataset_seed: int | None = None
    #: The world's context strength (None: the dataset's own; sernav.sim.generator.context).
    context_strength: float | None = None
    episodes: int | None = None
    workers: int = 1
    seed: int = 0
    noise_scale: float = 1.0
    #: Spread the episodes over the houses (round-robin) instead of the split's first N.
    pick: Literal["first", "spread"] = "spread"
    #: Frame probes on at most this many of the episodes (spread over them).
    probe_episodes: int | None = None
    #: The evaluation config whose other settings (camera, step limit, agents' parameters)
    #: the runs use (default: the defaults).
    base: EvalConfig | None = None
    #: The benchmark version of the named dataset and noise profile.
    benchmark_version: BenchmarkVersion = DEFAULT_BENCHMARK_VERSION


def eval_config(request: CalibrationRequest, agent: str) -> EvalConfig:
    """The evaluation config of ``agent``'s calibration run."""
    base = request.base if request.base is not None else EvalConfig()
    return base.model_copy(
        update={
            "benchmark_version": request.benchmark_version,
            "dataset": request.dataset,
            "split": request.split,
            "dataset_seed": request.dataset_seed,
            "context_strength": request.context_strength,
            "episodes": request.episodes,
            "pick": request.pick,
            "workers": request.workers,
            "seed": request.seed,
            "save_viz": False,
            "perception": PerceptionConfig(noise=request.noise, noise_scale=request.noise_scale),
            "agent": base.agent.model_copy(update={"name": agent}),
        }
    )


def calibrate(
    request: CalibrationRequest,
    out_dir: Path,
    notify: Callable[[str], None] | None = None,
    progress: Callable[[str, int, int], None] | None = None,
    store: bool = False,
) -> CalibrationResult:
    """Run the calibration and return its result.

    The agents run resumably: by default as ``sernav eval`` runs in ``out_dir/<agent>``;
    with ``store``, as the cells of an experiment in the results store ``out_dir`` (the
    harness of ``sernav experiment``, with its lock and record checks: cells of the same
    settings are the same cells there, e.g. Table 1's frontier and VLFM-style ones)."""
    if store:
        records, summaries = _run_in_store(request, out_dir, notify, progress)
    else:
        records, summaries = _run_folders(request, out_dir, notify, progress)
    return measure(request, records, summaries, progress, store=out_dir if store else None)


def _run_folders(
    request: CalibrationRequest,
    out_dir: Path,
    notify: Callable[[str], None] | None,
    progress: Callable[[str, int, int], None] | None,
) -> tuple[dict[str, list[EpisodeRecord]], dict[str, RunSummary]]:
    from sernav.experiments.harness.evaluate import evaluate

    records: dict[str, list[EpisodeRecord]] = {}
    summaries: dict[str, RunSummary] = {}
    for agent in CALIBRATION_AGENTS:
        cfg = eval_config(request, agent)

        def step(done: int, total: int, agent: str = agent) -> None:
            if progress is not None:
                progress(agent, done, total)

        run = evaluate(cfg, out_dir / agent, progress=step, notify=notify)
        summaries[agent] = run.summary
        records[agent] = _records(out_dir / agent / "episodes.jsonl", cfg)
    return records, summaries


def _run_in_store(
    request: CalibrationRequest,
    store_dir: Path,
    notify: Callable[[str], None] | None,
    progress: Callable[[str, int, int], None] | None,
) -> tuple[dict[str, list[EpisodeRecord]], dict[str, RunSummary]]:
    from sernav.experiments.harness.run import run_experiment
    from sernav.experiments.summary import summarize

    def step(done: int, total: int) -> None:
        if progress is not None:
            progress("agents", done, total)

    outcome = run_experiment(
        calibration_experiment(request),
        store_dir,
        episodes=request.episodes,
        workers=request.workers,
        pick=request.pick,
        progress=step,
        notify=notify,
    )
    records: dict[str, list[EpisodeRecord]] = {}
    summaries: dict[str, RunSummary] = {}
    for cell in outcome.summaries:
        agent = cell.cell.config.agent.name
        records[agent] = list(cell.records)
        summaries[agent] = summarize(cell.records, cell.cell.config.versions())
    return records, summaries


def calibration_experiment(request: CalibrationRequest) -> Experiment:
    """The calibration's agents as an experiment of the harness: one cell per agent, every
    other setting the request's (so the cells are the ones any experiment with the same
    settings runs, e.g. ``configs/table1_main.yaml``'s)."""
    from sernav.experiments.harness.spec import (
        BASE_FIELDS,
        ExperimentSpec,
        PairedSpec,
        TableSpec,
    )

    dump = eval_config(request, CALIBRATION_AGENTS[0]).model_dump(mode="json")
    base = {k: v for k, v in dump.items() if k in BASE_FIELDS}
    if request.benchmark_version == IMPLICIT_BENCHMARK_VERSION:
        base.pop("benchmark_version")
    # One report folder per dataset, profile and version in a shared store.
    name = f"calibration-{dataset_name(request.dataset)}-{request.noise}"
    if request.benchmark_version != IMPLICIT_BENCHMARK_VERSION:
        name += f"-v{request.benchmark_version}"
    spec = ExperimentSpec(
        name=re.sub(r"[^a-z0-9_\-]", "_", name.lower()),
        title=f"Calibration: {request.dataset} {request.split} {request.noise}",
        description="sernav calibrate --store: nearest frontier and VLFM-style only.",
        base=base,
        grids=[{"agent": list(CALIBRATION_AGENTS)}],
        table=TableSpec(rows=["agent"], metrics=["success", "spl"]),
        paired=[PairedSpec(axis="agent", reference=CALIBRATION_AGENTS[0])],
    )
    return Experiment(spec, Path.cwd(), "sernav calibrate")


def measure(
    request: CalibrationRequest,
    records: Mapping[str, Sequence[EpisodeRecord]],
    summaries: dict[str, RunSummary],
    progress: Callable[[str, int, int], None] | None = None,
    store: Path | None = None,
) -> CalibrationResult:
    """The frame probes on the request's episodes, and every key from them and from the
    agents' ``records``."""
    world = load_world_cooccurrence()
    cfg = eval_config(request, "vlfm")
    data = resolve_dataset(
        cfg.dataset,
        cfg.split,
        seed=cfg.dataset_seed,
        context_strength=cfg.context_strength,
        benchmark_version=cfg.benchmark_version,
    )
    chosen = pick_episodes([e.scene_id for e in data.episodes], cfg.episodes, cfg.pick)
    probe_indices = _spread(chosen, request.probe_episodes)

    def probe_step(done: int, total: int) -> None:
        if progress is not None:
            progress("probes", done, total)

    probes = run_probes(data, probe_indices, cfg, world, probe_step)
    profile = load_noise_profile(
        request.noise, request.noise_scale, benchmark_version=request.benchmark_version
    )
    nav = navigation_metrics(records["frontier"], records["vlfm"])
    all_scores = [s for c in CASES for s in probes.scores[c]]
    raw, at_cut = probes.raw.summary(), probes.at_cut.summary()
    result = CalibrationResult(
        dataset=request.dataset,
        split=request.split,
        dataset_seed=request.dataset_seed,
        context_strength=request.context_strength,
        noise=request.noise,
        noise_scale=request.noise_scale,
        seed=request.seed,
        benchmark_version=request.benchmark_version,
        versions=cfg.versions(),
        agents=list(CALIBRATION_AGENTS),
        episodes=nav.episodes,
        probe_episodes=probes.episodes,
        probe_views=probes.views,
        itm_auroc=auroc(probes.visible_scores, probes.absent_scores),
        itm_context_lift_ratio=context_lift_ratio(probes.scores),
        itm_median=float(np.median(all_scores)) if all_scores else None,
        itm_by_case={c: _distribution(probes.scores[c]) for c in CASES},
        frontier_sr=nav.frontier_sr,
        vlfm_sr=nav.vlfm_sr,
        vlfm_minus_frontier_sr=nav.vlfm_minus_frontier_sr,
        vlfm_minus_frontier_sr_se=nav.vlfm_minus_frontier_sr_se,
        vlfm_false_positive_stop_rate=nav.vlfm_false_positive_stop_rate,
        frontier_spl=nav.frontier_spl,
        vlfm_spl=nav.vlfm_spl,
        paired=nav.paired,
        outcomes=nav.outcomes,
        detector_precision=at_cut.precision,
        detector_recall=at_cut.recall,
        detector_at_vlfm_cut=at_cut,
        detector_raw=raw,
        detector_expected_hallucinations_per_frame=profile.hallucination.rate_per_frame,
        distance_bands=band_names(),
        confidences={k: _distribution(v) for k, v in probes.confidences.items()},
        summaries=summaries,
        samples=Samples(
            itm={c: [round(s, 4) for s in probes.scores[c]] for c in CASES},
            confidence={k: [round(x, 4) for x in v] for k, v in probes.confidences.items()},
        ),
        store=None if store is None else str(store),
    )
    intervals = {
        **probe_intervals(probes),
        **navigation_intervals(records["frontier"], records["vlfm"]),
    }
    keys = {
        key: key_estimate(
            key, value, intervals.get(key, (None, None)), request.dataset, request.noise
        )
        for key, value in result.key_figures().items()
    }
    return result.model_copy(update={"keys": keys})


def _records(path: Path, cfg: EvalConfig) -> list[EpisodeRecord]:
    from sernav.experiments.store import ResultsStore

    data = resolve_dataset(
        cfg.dataset,
        cfg.split,
        seed=cfg.dataset_seed,
        context_strength=cfg.context_strength,
        benchmark_version=cfg.benchmark_version,
    )
    chosen = pick_episodes([e.scene_id for e in data.episodes], cfg.episodes, cfg.pick)
    ids = {data.episodes[i].episode_id for i in chosen}
    return [r for r in ResultsStore(path).records() if r.key in ids]


def _spread(indices: Sequence[int], count: int | None) -> list[int]:
    """``count`` of ``indices`` spread evenly over them (all with None)."""
    if count is None or count >= len(indices):
        return list(indices)
    picks = np.linspace(0, len(indices) - 1, count).round().astype(int)
    return [indices[int(i)] for i in picks]


def _distribution(values: Sequence[float]) -> Distribution:
    x = np.asarray(values, dtype=np.float64)
    if x.size == 0:
        return Distribution(n=0, mean=None, std=None, p10=None, p50=None, p90=None)
    p10, p50, p90 = np.percentile(x, [10, 50, 90])
    return Distribution(
        n=int(x.size),
        mean=float(x.mean()),
        std=float(x.std()),
        p10=float(p10),
        p50=float(p50),
        p90=float(p90),
    )


def key_lines(result: CalibrationResult) -> list[str]:
    """The printed table: each key, its interval, its band and whether it is in band, e.g.
    ``vlfm_sr  0.643 [0.599, 0.686]  band 0.445-0.605  OUT``."""

    def num(x: float | None) -> str:
        return "-" if x is None else f"{x:.3f}"

    out = []
    for key, value in result.key_figures().items():
        est = result.keys.get(key)
        text = f"{key:32s} {num(value):>6s}"
        if est is not None:
            if est.low is not None and est.high is not None:
                text += f" [{num(est.low)}, {num(est.high)}]"
            if est.band_low is not None and est.band_high is not None:
                verdict = {True: "in band", False: "OUT", None: "-"}[est.in_band]
                text += f"  band {est.band_low:g}-{est.band_high:g}  {verdict}"
        out.append(text)
    return out


def write_json(result: CalibrationResult, path: Path) -> None:
    write_text_atomic(path, result.to_json() + "\n", parents=True)


# ----------------------------------------------------------------------------- plots


def plot(results: Sequence[CalibrationResult], path: Path) -> None:
    """One row per result: ITM score histograms by case, recall by distance (raw and at the
    VLFM-style cut), confidence histograms by kind."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(
        len(results), 3, figsize=(13, 3.4 * len(results)), dpi=80, squeeze=False
    )
    for row, result in zip(axes, results, strict=True):
        title = f"{result.dataset} / {result.noise}"
        samples = result.samples
        ax = row[0]
        bins = np.linspace(0.05, 0.35, 46)
        for case, color in zip(CASES[:4], ("C3", "C1", "C2", "C0"), strict=True):
            values = samples.itm.get(case, [])
            if values:
                ax.hist(
                    values,
                    bins=bins,
                    histtype="step",
                    density=True,
                    color=color,
                    label=f"{case} (n={len(values)})",
                )
        ax.set_title(f"ITM score by case: {title}", fontsize=9)
        ax.set_xlabel("score")
        ax.legend(fontsize=7)
        ax = row[1]
        names = result.distance_bands
        for counts, style, label in (
            (result.detector_raw, "--", "raw"),
            (result.detector_at_vlfm_cut, "-", "at_vlfm_cut"),
        ):
            r = [np.nan if x is None else x for x in counts.recall_by_band]
            ax.plot(range(len(r)), r, style, marker="o", label=label)
        ax.set_xticks(range(len(names)), names, fontsize=7)
        ax.set_ylim(0, 1.05)
        ax.set_title(f"target recall by distance: {title}", fontsize=9)
        ax.legend(fontsize=7)
        ax = row[2]
        cbins = np.linspace(0.0, 1.0, 41)
        for kind, color in (("correct", "C2"), ("confused", "C1"), ("hallucinated", "C3")):
            values = samples.confidence.get(kind, [])
            if values:
                ax.hist(
                    values,
                    bins=cbins,
                    histtype="step",
                    color=color,
                    label=f"{kind} (n={len(values)})",
                )
        ax.set_yscale("log")
        ax.set_title(f"target-label confidences: {title}", fontsize=9)
        ax.legend(fontsize=7)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)


def iter_results(paths: Sequence[Path]) -> Iterator[CalibrationResult]:
    for p in paths:
        yield CalibrationResult.read(p)
