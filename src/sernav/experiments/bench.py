"""Per-stage timing of the navigation loop (``sernav bench``).

Runs a fixed set of episodes (the first N of a split, or N spread over its houses with
``pick="spread"``, as ``sernav eval`` picks them) in this process through the one
episode loop (:func:`~sernav.episode.loop.run_episode`) with a :class:`StageClock`
as its timer. The code marks its own stages (:mod:`sernav.timing`): the maps, the path
follower and the shared exploration loop; the detector and image-text scorer are wrapped
in timing proxies (they are the agent's public perception objects).

Stages (exclusive times: a stage called inside another is subtracted from the outer one):

- ``render``: ``env.step`` (motion and rendering) and publishing the frame to the
  simulated perception's ground-truth feed;
- ``perception``: the detector's ``detect`` and the image-text scorer's ``score``;
- ``mapping``: ``NavigationMap.update`` / ``mark_obstacle`` (obstacles, explored area,
  frontier cells, value map);
- ``objects``: lifting detection masks to object points (mask x depth, outlier removal:
  the loop's lifting and ``NavigationMap.add_object``), which grows with the number of
  detections;
- ``frontiers``: ``NavigationMap.frontiers`` and ``frontier_values``;
- ``planning``: ``NavigationMap.plan`` / ``path_costs`` / ``cost_field``, the loop's path
  reuse checks, and the path follower (``Controller.next_action`` / ``face``);
- ``decision``: the decision hooks of :class:`~sernav.policy.core.loop.ExplorationLoop`
  (``observe``, ``commit_target``, ``select_frontier``, ``verify`` ...): decision time
  as :data:`sernav.timing.DECISION` defines it, the quantity episode records report as
  ``decision_ms``;
- ``other``: the rest of ``act`` (depth conversion, pose, stuck detection, the loop).

Actions, and so steps and metrics, are those of ``sernav eval`` with the same config:
the timer only reads the clock.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field

import numpy as np
from numpy.typing import NDArray

from sernav.episode.loop import AgentEnv, EpisodeHooks, run_episode
from sernav.experiments.config import EvalConfig
from sernav.experiments.perception_setup import PerceptionSetup
from sernav.experiments.selection import pick_episodes
from sernav.experiments.world import config_split
from sernav.perception.base import Detection, Detector, ImageTextScorer, Perception
from sernav.policy.core.agent import Agent
from sernav.policy.registry import build_agent
from sernav.sim.dataset import ObjectNavDataset
from sernav.sim.env import ObjectNavEnv
from sernav.timing import STAGES, StageClock

#: The stages the issue's per-step goal is about (the maps, frontiers and planning).
MAP_PLAN_STAGES = ("mapping", "objects", "frontiers", "planning")
#: Episodes timed by default: the first three of the split.
DEFAULT_EPISODES = 3


@dataclass(frozen=True)
class TimedDetector:
    """A detector whose calls count as ``perception``."""

    inner: Detector
    clock: StageClock

    def detect(
        self, rgb: NDArray[np.uint8], depth: NDArray[np.floating], labels: Sequence[str]
    ) -> list[Detection]:
        with self.clock.stage("perception"):
            return self.inner.detect(rgb, depth, labels)


@dataclass(frozen=True)
class TimedSemantic:
    """An image-text scorer whose calls count as ``perception``."""

    inner: ImageTextScorer
    clock: StageClock

    def score(self, rgb: NDArray[np.uint8], target: str) -> float:
        with self.clock.stage("perception"):
            return self.inner.score(rgb, target)


@dataclass(frozen=True)
class StageStats:
    median_ms: float
    mean_ms: float
    p90_ms: float

    @staticmethod
    def of(seconds: Sequence[float]) -> StageStats:
        ms = np.asarray(seconds, dtype=np.float64) * 1000.0
        if ms.size == 0:
            return StageStats(0.0, 0.0, 0.0)
        return StageStats(
            median_ms=float(np.median(ms)),
            mean_ms=float(ms.mean()),
            p90_ms=float(np.percentile(ms, 90)),
        )


@dataclass(frozen=True)
class BenchEpisode:
    episode_id: str
    object_category: str
    steps: int
    success: float
    spl: float


@dataclass(frozen=True)
class BenchSetup:
    """What a bench run ran (the ``setup`` of ``sernav bench --json``)."""

    dataset: str
    split: str
    agent: str
    variant: str
    noise: str
    noise_scale: float
    #: The perception YAML of real models, or None (simulated perception, ``noise``).
    models: str | None
    #: Width and height (pixels).
    image: tuple[int, int]
    renderer: str
    episodes: int
    pick: str


@dataclass
class BenchResult:
    """Per-step stage times of a bench run and what was run."""

    #: None until the run has ended (the renderer is known after the first reset).
    setup: BenchSetup | None
    episodes: list[BenchEpisode]
    #: Seconds per stage, one dict per step (all episodes, in order).
    samples: list[dict[str, float]] = field(default_factory=list)
    #: For each sample, its step's index within its episode (0 = the first step).
    episode_steps: list[int] = field(default_factory=list)

    @property
    def steps(self) -> int:
        return len(self.samples)

    def stats(self) -> dict[str, StageStats]:
        """Per-stage statistics over steps, plus ``map_plan`` (mapping + objects +
        frontiers + planning of the same step) and ``total`` (the whole step)."""
        out = {s: StageStats.of([x[s] for x in self.samples]) for s in STAGES}
        out["map_plan"] = StageStats.of([sum(x[s] for s in MAP_PLAN_STAGES) for x in self.samples])
        out["total"] = StageStats.of([sum(x.values()) for x in self.samples])
        return out

    def by_episode_step(self, width: int) -> dict[int, BenchResult]:
        """The steps whose index within their episode lies in ``[k, k + width)``, keyed by
        ``k`` (a multiple of ``width``): how the cost of a step grows as an episode's maps
        and object store grow."""
        if width < 1:
            raise ValueError(f"width must be at least 1, got {width}")
        buckets: dict[int, BenchResult] = {}
        for sample, step in zip(self.samples, self.episode_steps, strict=True):
            bucket = buckets.setdefault(step // width * width, BenchResult(self.setup, []))
            bucket.samples.append(sample)
            bucket.episode_steps.append(step)
        return dict(sorted(buckets.items()))

    def stats_by_episode_step(self, width: int) -> dict[int, dict[str, StageStats]]:
        """:meth:`stats` of each part of :meth:`by_episode_step`."""
        return {k: part.stats() for k, part in self.by_episode_step(width).items()}

    def to_json(self) -> dict[str, object]:
        return {
            "setup": None if self.setup is None else asdict(self.setup),
            "steps": self.steps,
            "episodes": [vars(e) for e in self.episodes],
            "stages_ms": {k: vars(v) for k, v in self.stats().items()},
        }


def run_bench(
    config: EvalConfig,
    notify: Callable[[str], None] | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> BenchResult:
    """Time ``config.episodes`` (default 3) episodes of the split, step by step, in this
    process: the first ones, or with ``config.pick`` "spread" one per house round-robin, the
    episodes ``sernav eval`` runs first with that config (``workers`` and the picture
    options are ignored)."""
    dataset = config_split(config)
    wanted = DEFAULT_EPISODES if config.episodes is None else config.episodes
    indices = pick_episodes([e.scene_id for e in dataset.episodes], wanted, config.pick)
    count = len(indices)
    bench = _Bench(config, dataset, ObjectNavEnv(dataset, config=config.env, notify=notify))
    result = BenchResult(setup=None, episodes=[])
    try:
        for done, index in enumerate(indices):
            if progress is not None:
                progress(done, count)
            result.episodes.append(bench.episode(index, result))
        result.setup = BenchSetup(
            dataset=config.dataset,
            split=config.split,
            agent=config.agent.name,
            variant=config.agent.variant,
            noise=config.perception.noise,
            noise_scale=config.perception.noise_scale,
            models=None if config.perception.models is None else str(config.perception.models),
            image=(config.env.width, config.env.height),
            renderer=bench.env.unwrapped.renderer_backend,
            episodes=count,
            pick=config.pick,
        )
    finally:
        bench.env.close()
    if progress is not None:
        progress(count, count)
    return result


class _StepSamples(EpisodeHooks):
    """Takes the clock's stage times after every env step."""

    def __init__(self, clock: StageClock, result: BenchResult) -> None:
        self.clock = clock
        self.result = result

    def on_start(self, env: AgentEnv, agent: Agent) -> None:
        self.clock.take_step()  # drop what construction and reset did

    def on_env_step(self, step: int, env: AgentEnv) -> None:
        self.result.samples.append(self.clock.take_step())
        self.result.episode_steps.append(step)


class _Bench:
    """One env, one perception and one clock: runs episodes the way the runner does."""

    def __init__(self, config: EvalConfig, dataset: ObjectNavDataset, env: ObjectNavEnv) -> None:
        self.config = config
        self.dataset = dataset
        self.clock = StageClock()
        self.perception = PerceptionSetup(
            config.perception,
            config.seed,
            models=config.perception.models,
            benchmark_version=config.benchmark_version,
        )
        self.env = AgentEnv(env, self.perception)
        self.bundle = Perception(
            detector=TimedDetector(self.perception.bundle.detector, self.clock),
            image_text=TimedSemantic(self.perception.bundle.image_text, self.clock),
        )
        self.sensors = config.env.sensor_spec()

    def episode(self, index: int, result: BenchResult) -> BenchEpisode:
        ep = self.dataset.episodes[index]
        agent = build_agent(self.config.agent, self.bundle, self.sensors, self.dataset.vocabulary)
        outcome = run_episode(
            self.env, agent, index, [_StepSamples(self.clock, result)], timer=self.clock
        )
        return BenchEpisode(
            episode_id=ep.episode_id,
            object_category=ep.object_category,
            steps=outcome.steps,
            success=float(outcome.metrics["success"]),
            spl=float(outcome.metrics["spl"]),
        )
