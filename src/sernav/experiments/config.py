"""Typed configuration of an evaluation run (``sernav eval``)."""

from __future__ import annotations

import functools
from pathlib import Path
from typing import Any

from pydantic import Field, field_validator, model_validator

from sernav.config import (
    DEFAULT_BENCHMARK_VERSION,
    IMPLICIT_BENCHMARK_VERSION,
    BenchmarkVersion,
    StrictModel,
    load_yaml_model,
)
from sernav.errors import SernavError
from sernav.experiments.selection import Pick
from sernav.policy.config import AgentConfig
from sernav.record.config import RecordConfig
from sernav.sim.env import EnvConfig
from sernav.sim.generator.context import DEFAULT_CONTEXT_STRENGTH, ContextStrength


class PerceptionConfig(StrictModel):
    """Simulated perception (a noise profile, name or YAML, and a global noise scale), or
    real models from a perception YAML."""

    noise: str = "gdino"
    noise_scale: float = Field(default=1.0, ge=0.0)
    #: Real models instead of simulated perception: a perception YAML
    #: (docs/real-models.md, ``sernav eval --perception FILE``); the noise is then unused.
    models: Path | None = None


def _dataset_default_version(fields: dict[str, Any]) -> BenchmarkVersion:
    """The benchmark version of a run that names none: ovon-like's own for ovon-like, the
    default for every other dataset (sernav.sim.ovon.default_benchmark_version)."""
    from sernav.sim.ovon import default_benchmark_version

    # no dataset here: it failed validation, which reports it
    return default_benchmark_version(str(fields.get("dataset", "")))


class EvalConfig(StrictModel):
    dataset: str = "hm3d-like"
    #: Version of the packaged benchmark (named datasets and noise profiles together;
    #: ``--benchmark-version``, docs/datasets.md). A dataset or profile given as a file is
    #: that file, whatever the version. Unset: the default, or ovon-like's own version
    #: for ovon-like (it exists at one version only).
    benchmark_version: BenchmarkVersion = Field(default_factory=_dataset_default_version)
    split: str = "val-mini"
    #: Seed of the dataset's houses and episodes (None: the dataset's own seed).
    dataset_seed: int | None = Field(default=None, ge=0)
    #: The world's context strength (issue 31: a level name, none / default / positive, or
    #: a number; sernav.sim.generator.context). None: the dataset's own (default).
    context_strength: ContextStrength | None = None
    #: Evaluate only N episodes of the split (None: all) ...
    episodes: int | None = Field(default=None, ge=1)
    #: ... its first N ("first") or N spread round-robin over its houses ("spread"; see
    #: sernav.experiments.selection).
    pick: Pick = "first"
    #: ... among the episodes of these goal categories only (``--targets bed,toilet``; None:
    #: every episode). Like ``episodes`` and ``pick`` a selection, not part of the identity:
    #: the records are those of the whole split.
    targets: tuple[str, ...] | None = Field(default=None, min_length=1)
    workers: int = Field(default=1, ge=1)
    #: Seed of everything random in a run (perception noise); episodes are seeded from it
    #: and their id, so results do not depend on the number of workers.
    seed: int = Field(default=0, ge=0)
    agent: AgentConfig = AgentConfig()
    #: A goal phrase (``sernav eval --goal "couch"``): only the episodes whose goal category
    #: the phrase names, each asking for the phrase (sernav.experiments.goals). None: the
    #: episodes' own goals.
    goal: str | None = Field(default=None, min_length=1)
    perception: PerceptionConfig = PerceptionConfig()
    env: EnvConfig = EnvConfig()
    save_viz: bool = False
    video: bool = False
    #: Per-episode recordings (``--record rerun|mcap``, docs/viewers.md); not part of the
    #: run's identity: recording never changes results.
    record: RecordConfig = RecordConfig()

    @model_validator(mode="after")
    def _one_way_to_choose_goals(self) -> EvalConfig:
        if self.goal is not None and self.targets is not None:
            raise ValueError(
                "goal and targets: give one (goal asks for a phrase, targets keep categories)"
            )
        return self

    @model_validator(mode="after")
    def _ovon_like_has_one_version(self) -> EvalConfig:
        from sernav.sim.ovon import ovon_version_problem

        problem = ovon_version_problem(self.dataset, self.benchmark_version)
        if problem is not None:
            raise ValueError(problem)
        return self

    @field_validator("context_strength")
    @classmethod
    def _default_world_is_none(cls, value: float | None) -> float | None:
        """The default level is the dataset's own world: one identity, one run folder."""
        return None if value == DEFAULT_CONTEXT_STRENGTH else value

    def run_identity(self) -> dict[str, object]:
        """The fields that define results: a resumed run must match them exactly."""
        data = self.model_dump(
            mode="json",
            exclude={
                "workers",
                "episodes",
                "pick",
                "targets",
                "save_viz",
                "video",
                "record",
                "agent",
            },
        )
        if self.goal is None:
            # absent rather than null: the identity of a run without a phrase is as before
            data.pop("goal", None)
        if self.context_strength is None:
            data.pop("context_strength", None)  # likewise for the dataset's own world
        if self.benchmark_version == IMPLICIT_BENCHMARK_VERSION:
            # absent at version 2, so that every earlier run and cell id stays as it was
            # (``versions`` below tells the datasets and profiles apart in any case)
            data.pop("benchmark_version", None)
        data["agent"] = self.agent.identity()
        data["versions"] = self.versions()
        return data

    def versions(self) -> dict[str, int | None]:
        """The benchmark versions this run uses: the noise profile's (None with real models)
        and the dataset's (None when it cannot be read, e.g. a split file alone). Part of
        the run identity and of every ``summary.json``, so results of two versions are
        never mixed."""
        noise = None if self.perception.models is not None else self.perception.noise
        versions: dict[str, int | None] = {
            "noise_profile": (
                None if noise is None else noise_profile_version(noise, self.benchmark_version)
            ),
            "dataset": dataset_version(self.dataset, self.benchmark_version),
        }
        if noise is not None and self.asks_by_phrase():
            # The simulated perception's answer to a phrase (sernav/data/wording.yaml):
            # only runs whose goals are phrases carry it, so no other identity changes.
            versions["wording"] = wording_version()
        return versions

    def asks_by_phrase(self) -> bool:
        """Whether the goals are phrases (``--goal``, or an open-vocabulary dataset such as
        ovon-like), so that the word-dependent perception takes part."""
        from sernav.sim.ovon import is_ovon_dataset

        return self.goal is not None or is_ovon_dataset(self.dataset)


@functools.lru_cache(maxsize=64)
def noise_profile_version(
    name_or_path: str, benchmark_version: BenchmarkVersion = DEFAULT_BENCHMARK_VERSION
) -> int | None:
    """``version`` of a packaged noise profile or profile file (None if it cannot be read:
    the run's setup check reports that)."""
    from sernav.perception.profiles import load_noise_profile

    try:
        return load_noise_profile(name_or_path, 1.0, benchmark_version=benchmark_version).version
    except SernavError:
        return None


def wording_version() -> int:
    """``version`` of the packaged word-dependence of the simulated perception."""
    from sernav.perception.simulated.wording import load_wording

    return load_wording().version


@functools.lru_cache(maxsize=64)
def dataset_version(
    dataset: str, benchmark_version: BenchmarkVersion = DEFAULT_BENCHMARK_VERSION
) -> int | None:
    """``version`` of a named dataset or dataset YAML, or of the ``dataset.yaml`` a built
    split file ``DIR/<split>/<split>.json.gz`` sits under (None if there is none)."""
    from sernav.sim.dataset import load_dataset_config
    from sernav.sim.ovon import is_ovon_dataset, load_ovon_config

    if is_ovon_dataset(dataset):
        return load_ovon_config(dataset).version
    path = Path(dataset)
    if dataset.endswith((".json.gz", ".json")):
        path = path.parent.parent / "dataset.yaml"
        if not path.is_file():
            return None
    try:
        config = load_dataset_config(str(path), benchmark_version).config
    except SernavError:
        return None
    # ``DatasetConfig.version`` (the houses' side bumps it); None where a config has none.
    version = getattr(config, "version", None)
    return version if isinstance(version, int) else None


def load_eval_config(path: Path) -> EvalConfig:
    return load_yaml_model(EvalConfig, path)
