"""``sernav kappa-precision``: the precision curve over kappa and the rule that picks it."""

from __future__ import annotations

import itertools
import json
import math
from pathlib import Path
from typing import Any

import pytest
from tests.experiments.harness_fixtures import comparable, small_camera_config
from typer.testing import CliRunner

import sernav.experiments.kappa as kappa_module
import sernav.experiments.world as world_module
from sernav.cli.app import app
from sernav.experiments.harness.run import STORE_FILE, run_experiment
from sernav.experiments.harness.spec import Experiment
from sernav.experiments.kappa import (
    KAPPA_EPISODES_FILE,
    KAPPA_GRID,
    ClusterTrace,
    KappaEpisode,
    chosen_kappa,
    precision_curve,
    rho_threshold,
)
from sernav.experiments.store import JsonlStore, ResultsStore, run_missing


def trace(rho: float, true: bool, scene: str = "a") -> ClusterTrace:
    return ClusterTrace("vlfm", "e", scene, 0, rho, true)


def test_the_grid_is_the_rules() -> None:
    assert KAPPA_GRID[0] == 0.5 and KAPPA_GRID[-1] == 3.0 and len(KAPPA_GRID) == 51
    assert all(b - a == pytest.approx(0.05) for a, b in itertools.pairwise(KAPPA_GRID))


def test_a_cluster_reaches_theta_when_rho_reaches_the_threshold() -> None:
    # sigma(rho) = 1 - exp(-rho / kappa) = theta  <=>  rho = -kappa ln(1 - theta)
    thr = rho_threshold(1.5, 0.45)
    assert 1 - math.exp(-thr / 1.5) == pytest.approx(0.45)


def test_precision_rises_with_kappa_as_weak_false_clusters_drop_out() -> None:
    # true targets have large rho, false ones small: a larger kappa raises the bar
    traces = [trace(3.0, True), trace(2.5, True), trace(0.5, False), trace(1.0, False)]
    curve = precision_curve(traces, grid=(0.5, 1.0, 2.0, 5.0))
    # thresholds 0.30, 0.60, 1.20, 2.99
    assert [p.selected for p in curve] == [4, 3, 2, 1]
    assert [p.precision for p in curve] == [0.5, pytest.approx(2 / 3), 1.0, 1.0]
    assert chosen_kappa(curve) == 2.0
    assert chosen_kappa(precision_curve([trace(0.5, False)], grid=(0.5, 1.0))) is None
    assert precision_curve([], grid=(1.0,))[0].precision is None


@pytest.mark.slow
def test_kappa_precision_runs_in_the_world_it_is_asked_for(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # The houses and the noise profile are those of --benchmark-version; the report says so.
    seen: list[int] = []
    real = world_module.resolve_dataset

    def recording(*args: Any, **kwargs: Any) -> Any:
        seen.append(kwargs["benchmark_version"])
        return real(*args, **kwargs)

    monkeypatch.setattr(world_module, "resolve_dataset", recording)
    config = small_camera_config(tmp_path, 60)
    out, store = tmp_path / "kappa.json", tmp_path / "store"
    args = ["kappa-precision", "--split", "val-mini", "--episodes", "1", "--config", str(config)]
    args += ["--benchmark-version", "3", "--store", str(store)]
    result = CliRunner().invoke(app, [*args, "--json", str(out)])
    assert result.exit_code == 0, result.output
    assert seen == [3, 3]  # one split per calibration agent
    data = json.loads(out.read_text(encoding="utf-8"))
    assert data["benchmark_version"] == 3 and data["episodes"] == 1
    assert data["dataset_seed"] is None  # the calibration houses: the dataset's own seed
    assert [p["kappa"] for p in data["curve"]] == list(KAPPA_GRID)
    assert {c["agent"] for c in data["clusters"]} <= {"frontier", "vlfm"}
    lines = (store / KAPPA_EPISODES_FILE).read_text(encoding="utf-8").splitlines()
    assert [json.loads(line)["agent"] for line in lines] == ["frontier", "vlfm"]

    # Resumed: every episode is in the store, so none runs, and the report is the same.
    def no_episode(*args: Any, **kwargs: Any) -> Any:
        raise AssertionError("an episode ran although the store holds it")

    monkeypatch.setattr(kappa_module.EpisodeRunner, "run", no_episode)
    again = tmp_path / "again.json"
    result = CliRunner().invoke(app, [*args, "--json", str(again)])
    assert result.exit_code == 0, result.output
    assert json.loads(again.read_text(encoding="utf-8")) == data
    # The store holds another run's clusters: refused, naming the setting.
    other = CliRunner().invoke(app, [*args, "--noise", "gdino", "--json", str(again)])
    assert other.exit_code == 2, other.output
    assert "different run configuration" in other.output and "noise" in other.output
    bad = CliRunner().invoke(app, [*args, "--benchmark-version", "4", "--json", str(out)])
    assert bad.exit_code == 2 and "no such benchmark version" in bad.output


def test_a_stored_episode_reads_back_as_written() -> None:
    episode = KappaEpisode(
        "vlfm",
        "e1",
        "s1",
        (
            ClusterTrace("vlfm", "e1", "s1", 3, 0.91, True),
            ClusterTrace("vlfm", "e1", "s1", 7, 0.2, False),
        ),
    )
    data = json.loads(json.dumps(episode.to_json()))
    assert data["key"] == "vlfm/e1" and KappaEpisode.from_json(data) == episode


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"clusters": [[3, 0.9]]}, "a cluster must be"),
        ({"clusters": [[3, "0.9", True]]}, "a cluster must be"),
        ({"agent": 1}, "must be strings"),
        ({"key": "frontier/e1"}, "key must be"),
    ],
)
def test_a_line_that_is_not_a_stored_episode_says_why(
    change: dict[str, object], message: str
) -> None:
    data = KappaEpisode("vlfm", "e1", "s1", ()).to_json() | change
    with pytest.raises(ValueError, match=message):
        KappaEpisode.from_json(data)


def test_a_torn_last_line_is_dropped_and_its_episode_runs_again(tmp_path: Path) -> None:
    path = tmp_path / KAPPA_EPISODES_FILE
    whole = json.dumps(KappaEpisode("vlfm", "e1", "s1", ()).to_json())
    path.write_text(whole + "\n" + whole[:20], encoding="utf-8")
    problems: list[str] = []
    store = JsonlStore(path, KappaEpisode.from_json, problems.append)
    assert "vlfm/e1" in store and len(store) == 1
    assert len(problems) == 1 and "incomplete last line" in problems[0]
    assert path.read_text(encoding="utf-8") == whole + "\n"


def test_run_missing_runs_only_what_the_store_lacks_and_keeps_it_at_once(tmp_path: Path) -> None:
    path = tmp_path / KAPPA_EPISODES_FILE
    kept = JsonlStore(path, KappaEpisode.from_json)
    kept.append(KappaEpisode("vlfm", "e1", "s", ()))
    ran: list[int] = []

    def run(index: int) -> KappaEpisode:
        ran.append(index)
        if index == 3:
            raise RuntimeError("stopped")
        return KappaEpisode("vlfm", f"e{index}", "s", ())

    def key(index: int) -> str:
        return f"vlfm/e{index}"

    with pytest.raises(RuntimeError, match="stopped"):
        run_missing([1, 2, 3], key, kept, run)
    assert ran == [2, 3]  # e1 was kept; e2 ran and was written before e3 failed
    again = JsonlStore(path, KappaEpisode.from_json)
    assert sorted(again.keys()) == ["vlfm/e1", "vlfm/e2"]
    ran.clear()
    done = run_missing([1, 2], key, again, run, progress=ran.append)
    assert [e.episode_id for e in done] == ["e1", "e2"] and ran == []


SHARED_EXPERIMENT = """
name: calibration_agents
title: The calibration agents
base:
  dataset: hm3d-like
  split: val-mini
  perception: {noise: yolo+gdino}
  env: {width: 160, height: 120, max_episode_steps: 24}
grids: [{agent: [frontier, vlfm]}]
table: {rows: [agent], metrics: [success]}
"""


def test_kappa_precision_fills_the_calibration_agents_cells_of_an_experiment(
    tmp_path: Path,
) -> None:
    # The episodes kappa-precision runs are the records of the cells any experiment with
    # the same settings makes: the same keys and the same results as the harness's own
    # run, so the experiment on that folder runs nothing.
    config = small_camera_config(tmp_path, 24)
    shared = tmp_path / "shared"
    args = ["kappa-precision", "--split", "val-mini", "--episodes", "1", "--config", str(config)]
    args += ["--results", str(shared), "--json", str(tmp_path / "kappa.json")]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    spec = tmp_path / "agents.yaml"
    spec.write_text(SHARED_EXPERIMENT, encoding="utf-8")
    experiment = Experiment.load(spec)
    fresh = run_experiment(experiment, tmp_path / "fresh", episodes=1, pick="spread")
    assert fresh.new_episodes == 2
    kept = ResultsStore(shared / STORE_FILE, read_only=True).records()
    ran = ResultsStore(tmp_path / "fresh" / STORE_FILE, read_only=True).records()
    assert len(kept) == 2 and comparable(kept) == comparable(ran)
    cells = json.loads((shared / "cells.json").read_text(encoding="utf-8"))
    assert sorted(c["axes"]["agent"] for c in cells.values()) == ["frontier", "vlfm"]
    again = run_experiment(experiment, shared, episodes=1, pick="spread")
    assert again.new_episodes == 0
    assert [s.n for s in again.summaries] == [s.n for s in fresh.summaries] == [1, 1]
    same = CliRunner().invoke(app, [*args, "--store", str(shared)])
    assert same.exit_code == 2 and "must be different folders" in same.output
