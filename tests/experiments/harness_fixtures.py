"""Shared helpers of the harness tests that run episodes (tiny: hm3d-like val-mini)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import yaml

from sernav.episode.records import EpisodeRecord
from sernav.experiments.harness.spec import Experiment

#: Every test that runs episodes uses these: the smallest split, the cheapest agent, and a
#: short step budget (the tests check the harness, not how well an agent navigates).
TINY_PINS: dict[str, object] = {
    "dataset": "hm3d-like",
    "split": "val-mini",
    "agent": "frontier",
    "env.max_episode_steps": 24,
}
#: Fields that measure time, so differ between two runs of the same episode.
TIMING_FIELDS = ("seconds", "decision_ms")

SMALL = """
name: small
title: Small grid
base:
  dataset: hm3d-like
  split: val-mini
  agent: {name: frontier}
  env: {max_episode_steps: 24}
grids: [{noise_scale: [0.0, 1.0]}]
table: {rows: [agent], columns: [noise_scale], metrics: [success, spl]}
plots: [{kind: curve, name: noise, x: noise_scale, y: [success]}]
"""


def small_camera_config(folder: Path, steps: int) -> Path:
    """``folder/eval.yaml``: an evaluation config with a 160x120 camera and ``steps`` steps
    per episode, for the tools' ``--config`` (cheap episodes)."""
    path = folder / "eval.yaml"
    env = {"width": 160, "height": 120, "max_episode_steps": steps}
    path.write_text(yaml.safe_dump({"env": env}), encoding="utf-8")
    return path


def small_experiment(folder: Path) -> Experiment:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "small.yaml"
    path.write_text(SMALL)
    return Experiment.load(path)


def comparable(records: Sequence[EpisodeRecord]) -> dict[str, dict[str, Any]]:
    """Records by key (as written to the store) without the timing fields."""
    return {
        r.key: {k: v for k, v in r.to_json().items() if k not in TIMING_FIELDS} for r in records
    }
