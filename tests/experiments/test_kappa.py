"""``sernav kappa-precision``: the precision curve over kappa and the rule that picks it."""

from __future__ import annotations

import itertools
import json
import math
from pathlib import Path
from typing import Any

import pytest
import yaml
from typer.testing import CliRunner

import sernav.experiments.kappa as kappa_module
from sernav.cli.app import app
from sernav.experiments.kappa import (
    KAPPA_GRID,
    ClusterTrace,
    chosen_kappa,
    precision_curve,
    rho_threshold,
)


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
    real = kappa_module.resolve_dataset

    def recording(*args: Any, **kwargs: Any) -> Any:
        seen.append(kwargs["benchmark_version"])
        return real(*args, **kwargs)

    monkeypatch.setattr(kappa_module, "resolve_dataset", recording)
    config = tmp_path / "eval.yaml"
    config.write_text(
        yaml.safe_dump({"env": {"width": 160, "height": 120, "max_episode_steps": 60}}),
        encoding="utf-8",
    )
    out = tmp_path / "kappa.json"
    args = ["kappa-precision", "--split", "val-mini", "--episodes", "1", "--config", str(config)]
    result = CliRunner().invoke(app, [*args, "--benchmark-version", "3", "--json", str(out)])
    assert result.exit_code == 0, result.output
    assert seen == [3, 3]  # one split per calibration agent
    data = json.loads(out.read_text(encoding="utf-8"))
    assert data["benchmark_version"] == 3 and data["episodes"] == 1
    assert [p["kappa"] for p in data["curve"]] == list(KAPPA_GRID)
    assert {c["agent"] for c in data["clusters"]} <= {"frontier", "vlfm"}
    bad = CliRunner().invoke(app, [*args, "--benchmark-version", "4", "--json", str(out)])
    assert bad.exit_code == 2 and "no such benchmark version" in bad.output
