"""The calibration keys' bands and house-level intervals, and ``sernav calibrate --store``
(the agents as cells of the harness's results store)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from tests.experiments.harness_fixtures import small_camera_config
from typer.testing import CliRunner

from sernav.cli import app
from sernav.episode.records import EpisodeRecord
from sernav.experiments.calibrate import (
    CalibrationRequest,
    ProbeResult,
    calibration_experiment,
    navigation_intervals,
    navigation_metrics,
    probe_intervals,
)
from sernav.experiments.calibration_keys import band_for, bootstrap_statistic, key_estimate
from sernav.experiments.harness.bootstrap import cluster_bootstrap_mean, stable_seed
from sernav.experiments.harness.cells import expand_cells
from sernav.experiments.harness.spec import Experiment

ROOT = Path(__file__).resolve().parents[2]


def test_bands_follow_the_anchors():
    assert band_for("itm_auroc", "hm3d-like", "gdino") is not None  # ITM: every profile
    sr = band_for("vlfm_sr", "hm3d-like", "yolo+gdino")
    assert sr is not None and (sr.low, sr.high) == (0.445, 0.605)
    mp3d = band_for("vlfm_sr", "/data/mp3d-like.yaml", "yolo+gdino")
    assert mp3d is not None and (mp3d.low, mp3d.high) == (0.284, 0.444)
    # the navigation anchors are VLFM's with YOLO + G-DINO: no band with G-DINO alone
    assert band_for("vlfm_sr", "hm3d-like", "gdino") is None
    assert band_for("vlfm_false_positive_stop_rate", "hm3d-like", "gdino") is None
    assert band_for("frontier_sr", "hm3d-like", "yolo+gdino") is None
    assert band_for("vlfm_sr", "mine", "yolo+gdino") is None


def test_in_band_is_decided_by_the_point_estimate_alone():
    # the interval reaches into the band, the point estimate does not: out
    out = key_estimate("vlfm_sr", 0.643, (0.599, 0.686), "hm3d-like", "yolo+gdino")
    assert out.in_band is False and (out.band_low, out.band_high) == (0.445, 0.605)
    # the point estimate is inside, the interval reaches out: in
    inside = key_estimate("vlfm_sr", 0.60, (0.55, 0.65), "hm3d-like", "yolo+gdino")
    assert inside.in_band is True
    edge = key_estimate("vlfm_false_positive_stop_rate", 0.20, (0.1, 0.3), "x", "yolo+gdino")
    assert edge.in_band is True
    unbanded = key_estimate("frontier_sr", 0.6, (0.5, 0.7), "hm3d-like", "yolo+gdino")
    assert unbanded.in_band is None and unbanded.band_low is None
    assert key_estimate("vlfm_sr", None, (None, None), "hm3d-like", "yolo+gdino").in_band is None


def _record(i: int, house: int, success: bool, outcome: str) -> EpisodeRecord:
    return EpisodeRecord(
        key=f"ep{i}",
        episode_index=i,
        episode_id=f"ep{i}",
        scene_id=f"houses/h{house}.json.gz",
        object_category="chair",
        agent="vlfm",
        variant="full",
        metrics={"success": float(success), "spl": 0.5 * success, "soft_spl": 0.5},
        steps=100,
        failure_reason=outcome,
        stop_reason="target",
    )


def test_navigation_intervals_resample_houses_as_the_harness_does():
    rng = np.random.default_rng(0)
    frontier, vlfm = [], []
    for i in range(60):
        house = i // 6
        f_ok, v_ok = bool(rng.random() < 0.6), bool(rng.random() < 0.5)
        frontier.append(_record(i, house, f_ok, "success" if f_ok else "timeout_exploring"))
        vlfm.append(_record(i, house, v_ok, "success" if v_ok else "stopped_at_lookalike"))
    m = navigation_metrics(frontier, vlfm)
    intervals = navigation_intervals(frontier, vlfm)
    assert set(intervals) == {
        "frontier_sr",
        "vlfm_sr",
        "vlfm_minus_frontier_sr",
        "vlfm_false_positive_stop_rate",
    }
    for key, value in (
        ("frontier_sr", m.frontier_sr),
        ("vlfm_sr", m.vlfm_sr),
        ("vlfm_minus_frontier_sr", m.vlfm_minus_frontier_sr),
        ("vlfm_false_positive_stop_rate", m.vlfm_false_positive_stop_rate),
    ):
        low, high = intervals[key]
        assert value is not None and low is not None and high is not None
        assert low < value < high, key
    # the same bootstrap as the harness's SR intervals (houses, then episodes)
    expected = cluster_bootstrap_mean(
        [float(r.metric("success") or 0.0) for r in vlfm],
        [r.scene_id for r in vlfm],
        seed=stable_seed("calibrate/vlfm_sr"),
    )
    assert intervals["vlfm_sr"] == (expected.low, expected.high)
    assert navigation_intervals([], []) == {}


def test_house_level_intervals_are_wider_than_episode_level_ones_for_clustered_data():
    # ten houses, each of its own level: resampling houses sees their spread
    houses = [f"h{i // 10}" for i in range(100)]
    values = np.array([float(i // 10) for i in range(100)])

    def mean(idx: np.ndarray) -> float:
        return float(values[idx].mean())

    low, high = bootstrap_statistic(mean, houses, name="test")
    assert low is not None and high is not None and low < 4.5 < high
    assert high - low > 2.0  # episodes alone would give about 1.1
    assert bootstrap_statistic(mean, houses, name="test") == (low, high)  # seeded
    assert bootstrap_statistic(mean, ["h"] * 5, name="test") == (None, None)  # one house


def test_probe_intervals_cover_the_probe_keys():
    rng = np.random.default_rng(1)
    probes = ProbeResult()
    for e in range(20):
        cases = list(rng.choice(["target", "context", "unrelated", "weak"], size=12))
        scores = [
            float(0.22 if c == "target" else 0.19 if c == "context" else 0.16)
            + float(rng.normal(0, 0.01))
            for c in cases
        ]
        probes.episode_houses.append(f"h{e // 2}")
        probes.episode_cases.append(cases)
        probes.episode_scores.append(scores)
        probes.episode_counts.append((3, 4, 2, 5))
    intervals = probe_intervals(probes)
    assert set(intervals) == {
        "itm_auroc",
        "itm_context_lift_ratio",
        "itm_median",
        "detector_precision",
        "detector_recall",
    }
    auroc_low, auroc_high = intervals["itm_auroc"]
    assert auroc_low is not None and auroc_high is not None and 0.5 < auroc_low < auroc_high
    # every episode has the same counts: the ratio does not move
    assert intervals["detector_precision"] == (0.75, 0.75)
    assert intervals["detector_recall"] == (0.4, 0.4)
    assert probe_intervals(ProbeResult()) == {}


def test_calibration_cells_are_table_1s_cells_of_the_same_settings():
    request = CalibrationRequest(dataset="mp3d-like", split="val", noise="yolo+gdino")
    table1 = Experiment.load(ROOT / "configs" / "table1_main.yaml")
    for agent in ("frontier", "vlfm"):
        pins = {"agent": agent, "dataset": "mp3d-like", "noise": "yolo+gdino"}
        (ours,) = [
            c for c in expand_cells(calibration_experiment(request)) if c.axes["agent"] == agent
        ]
        (theirs,) = expand_cells(table1, pins)
        assert ours.id == theirs.id and ours.identity == theirs.identity
    agents = {c.axes["agent"] for c in expand_cells(calibration_experiment(request))}
    assert agents == {"frontier", "vlfm"}  # never SER-Nav or ApexNav-style
    v3 = CalibrationRequest(
        dataset="mp3d-like", split="val", noise="yolo+gdino", benchmark_version=3
    )
    v3_cells = expand_cells(calibration_experiment(v3))
    assert all(c.config.benchmark_version == 3 for c in v3_cells)
    assert calibration_experiment(v3).spec.name == "calibration-mp3d-like-yolo_gdino-v3"


@pytest.mark.slow
def test_calibrate_in_a_store_on_val_mini(tmp_path: Path):
    config = small_camera_config(tmp_path, 60)
    store = tmp_path / "store"
    out = tmp_path / "cal.json"
    args = [
        "calibrate",
        "--split",
        "val-mini",
        "--noise",
        "yolo+gdino",
        "--episodes",
        "2",
        "--config",
        str(config),
        "--store",
        str(store),
        "--json",
        str(out),
    ]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    lines = (store / "results.jsonl").read_text(encoding="utf-8").splitlines()
    assert len(lines) == 4  # two agents x two episodes, in the harness's store
    cells = json.loads((store / "cells.json").read_text(encoding="utf-8"))
    assert sorted(c["axes"]["agent"] for c in cells.values()) == ["frontier", "vlfm"]
    assert (store / "calibration-hm3d-like-yolo_gdino-v3" / "report.md").is_file()  # default v3
    data = json.loads(out.read_text(encoding="utf-8"))
    assert data["store"] == str(store) and data["episodes"] == 2
    assert len(data["keys"]) == 9
    for key, est in data["keys"].items():
        assert est["value"] == data[key]
    assert data["keys"]["vlfm_sr"]["band_low"] == 0.445
    assert "vlfm_sr" in result.output and "band 0.445-0.605" in result.output
    # a rerun runs nothing and gives the same figures
    again = CliRunner().invoke(app, args)
    assert again.exit_code == 0, again.output
    assert (store / "results.jsonl").read_text(encoding="utf-8").splitlines() == lines
    assert json.loads(out.read_text(encoding="utf-8"))["keys"] == data["keys"]
    both = CliRunner().invoke(app, [*args, "--out", str(tmp_path / "runs")])
    assert both.exit_code == 2 and "give one" in both.output
