"""``sernav calibrate``: the probe math on small synthetic data, the version plumbing, and a
smoke run of the command on hm3d-like val-mini."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from tests.experiments.harness_fixtures import small_camera_config
from tests.perception.perception_scenes import Rect, make_view
from typer.testing import CliRunner

from sernav.cli import app
from sernav.episode.records import EpisodeRecord
from sernav.experiments.calibrate import (
    DetectorCounts,
    auroc,
    band_of,
    classify_view,
    context_lift_ratio,
    iter_results,
    navigation_metrics,
    run_probes,
)
from sernav.experiments.calibrate import plot as draw
from sernav.experiments.calibration_result import PairedCounts
from sernav.experiments.config import EvalConfig
from sernav.mapping.depth import denormalize_depth
from sernav.perception.simulated.context import load_world_cooccurrence
from sernav.perception.simulated.detector import SimulatedDetector
from sernav.perception.simulated.frame import FrameAnalyzer
from sernav.sim.env import EnvConfig, ObjectNavEnv
from sernav.sim.factory import resolve_dataset
from sernav.types import DEPTH

# ------------------------------------------------------------------------------ AUROC


def _brute_auroc(pos: list[float], neg: list[float]) -> float:
    wins = sum((p > n) + 0.5 * (p == n) for p in pos for n in neg)
    return wins / (len(pos) * len(neg))


def test_auroc_of_separated_reversed_and_tied_scores():
    assert auroc([0.3, 0.4], [0.1, 0.2]) == 1.0
    assert auroc([0.1, 0.2], [0.3, 0.4]) == 0.0
    assert auroc([0.2, 0.2], [0.2]) == 0.5
    assert auroc([], [0.1]) is None and auroc([0.1], []) is None


@given(
    pos=st.lists(st.sampled_from([0.1, 0.2, 0.3, 0.4, 0.5]), min_size=1, max_size=20),
    neg=st.lists(st.sampled_from([0.1, 0.2, 0.3, 0.4, 0.5]), min_size=1, max_size=20),
)
def test_auroc_matches_the_pairwise_definition(pos, neg):
    assert auroc(pos, neg) == pytest.approx(_brute_auroc(pos, neg))


def test_auroc_of_two_gaussians_is_the_normal_formula():
    rng = np.random.default_rng(0)
    d = 1.2
    value = auroc(rng.normal(d, 1, 4000).tolist(), rng.normal(0, 1, 4000).tolist())
    expected = 0.5 * (1 + math.erf(d / 2))  # Phi(d / sqrt 2)
    assert value == pytest.approx(expected, abs=0.015)


# ------------------------------------------------------------------------------ lift ratio


def test_context_lift_ratio_is_context_lift_over_target_lift():
    scores = {"target": [0.30, 0.32], "context": [0.20, 0.22], "unrelated": [0.10, 0.12]}
    assert context_lift_ratio(scores) == pytest.approx(0.5)


def test_context_lift_ratio_is_undefined_without_cases_or_target_lift():
    assert context_lift_ratio({"target": [0.3], "unrelated": [0.1]}) is None
    assert context_lift_ratio({"target": [0.1], "context": [0.2], "unrelated": [0.2]}) is None


# ------------------------------------------------------------------------------ detector


def test_detector_counts_at_a_cut_and_by_distance():
    counts = DetectorCounts()
    # frame 1: instance 5 at 1.5 m found at 0.9, a look-alike at 0.85, a hallucination at 0.3
    counts.add_frame(
        {5: 1.5, 6: 4.5},
        [("correct", 5, 0.9), ("confused", 7, 0.85), ("hallucinated", None, 0.3)],
        cut=0.8,
    )
    # frame 2: instance 6 at 4.5 m found but below the cut
    counts.add_frame({6: 4.5}, [("correct", 6, 0.5)], cut=0.8)
    assert counts.frames == 2
    assert counts.precision() == pytest.approx(0.5)  # 1 correct of 2 above the cut
    assert counts.recall() == pytest.approx(1 / 3)
    summary = counts.summary()
    assert summary.visible_by_band[band_of(1.5)] == 1
    assert summary.visible_by_band[band_of(4.5)] == 2
    assert summary.recall_by_band[band_of(1.5)] == 1.0
    assert summary.recall_by_band[band_of(4.5)] == 0.0
    assert summary.false_positives_per_frame == pytest.approx(0.5)
    assert summary.recall_by_band[band_of(0.5)] is None  # nothing visible there
    # the JSON keys and values of detector_raw / detector_at_vlfm_cut
    assert summary.model_dump(mode="json") == {
        "precision": 0.5,
        "recall": 1 / 3,
        "detections": 2,
        "false_positives_per_frame": 0.5,
        "lookalike_per_frame": 0.5,
        "hallucinations_per_frame": 0.0,
        "recall_by_band": [None, 1.0, None, None, 0.0, None],
        "visible_by_band": [0, 1, 0, 0, 2, 0],
    }
    raw = DetectorCounts()
    raw.add_frame({6: 4.5}, [("correct", 6, 0.5), ("hallucinated", None, 0.3)], cut=0.0)
    assert raw.recall() == 1.0 and raw.precision() == 0.5


def test_band_edges():
    assert band_of(0.0) == 0 and band_of(0.99) == 0 and band_of(1.0) == 1
    assert band_of(4.99) == 4 and band_of(5.0) == 5 and band_of(40.0) == 5


# ------------------------------------------------------------------------------ view cases


class World:
    def strength(self, target: str, category: str) -> float:
        return {("toilet", "sink"): 0.9, ("toilet", "towel"): 0.3}.get((target, category), 0.0)

    def room_prior(self, category: str, room_type: str) -> float:
        return 1.0 if (category, room_type) == ("toilet", "bathroom") else 0.0


def _case(rects: list[Rect], room: str = "kitchen") -> str:
    view = make_view(rects, room_type=room)
    analysis = FrameAnalyzer().analyse(view.frame())
    return classify_view(analysis, "toilet", frozenset({"chair"}), World(), 100)


def test_views_are_classified_by_what_is_in_them():
    assert _case([Rect("toilet", 10, 10, 60, 60, 2.0)]) == "target"
    assert _case([Rect("toilet", 10, 10, 15, 15, 2.0)]) == "unrelated"  # below 100 px
    assert _case([Rect("chair", 10, 10, 60, 60, 2.0)]) == "lookalike"
    assert _case([Rect("sink", 10, 10, 60, 60, 2.0)]) == "context"
    assert _case([], room="bathroom") == "context"  # the target's room
    assert _case([Rect("towel", 10, 10, 60, 60, 2.0)]) == "weak"  # neither
    assert _case([Rect("bed", 10, 10, 60, 60, 2.0)]) == "unrelated"


# ------------------------------------------------------------------------------ navigation


def _record(i: int, success: bool, outcome: str, stop: str | None = "target") -> EpisodeRecord:
    return EpisodeRecord(
        key=f"ep{i}",
        episode_index=i,
        episode_id=f"ep{i}",
        scene_id="houses/h.json.gz",
        object_category="chair",
        agent="vlfm",
        variant="full",
        metrics={"success": float(success), "spl": 0.5 * success, "soft_spl": 0.5},
        steps=100,
        failure_reason=outcome,
        stop_reason=stop,
    )


def test_navigation_metrics_are_paired_and_count_false_positive_stops():
    frontier = [
        _record(0, True, "success"),
        _record(1, False, "stopped_at_lookalike"),
        _record(2, False, "timeout_exploring", None),
        _record(3, True, "success"),
    ]
    vlfm = [
        _record(0, True, "success"),
        _record(1, True, "success"),
        _record(2, False, "stopped_elsewhere"),  # stopped for a "target" in the open
        _record(3, False, "stopped_at_lookalike"),
        _record(9, True, "success"),  # not in the frontier run: not paired
    ]
    m = navigation_metrics(frontier, vlfm)
    assert m.episodes == 4
    assert m.frontier_sr == 0.5 and m.vlfm_sr == 0.5
    assert m.vlfm_minus_frontier_sr == 0.0
    assert m.vlfm_false_positive_stop_rate == 0.5
    assert m.paired == PairedCounts(both=1, vlfm_only=1, frontier_only=1, neither=1)
    outcomes = {"stopped_at_lookalike", "stopped_elsewhere", "success", "timeout_exploring"}
    assert set(m.outcomes["frontier"]) == set(m.outcomes["vlfm"]) == outcomes
    assert m.outcomes["vlfm"]["success"] == 0.5 and m.outcomes["frontier"]["success"] == 0.5
    assert m.vlfm_minus_frontier_sr_se == pytest.approx(math.sqrt(2 / 3) / 2)
    elsewhere = [_record(0, False, "stopped_elsewhere", "no_frontier")]
    assert navigation_metrics(elsewhere, elsewhere).vlfm_false_positive_stop_rate == 0.0


# ------------------------------------------------------------------------------ probe depth


@pytest.mark.slow
def test_probes_hand_the_detector_the_depth_agents_get(monkeypatch: pytest.MonkeyPatch):
    """A pixel the env reports as 0 (no hit, or closer than min_depth) is 0 m for the
    detector in calibration, as :func:`denormalize_depth` makes it for every agent."""
    config = EvalConfig(split="val-mini", env=EnvConfig(width=64, height=48))
    data = resolve_dataset(config.dataset, config.split)
    rendered: list[np.ndarray] = []
    handed: list[np.ndarray] = []
    render_at = ObjectNavEnv.render_at
    detect = SimulatedDetector.detect_with_truth

    def render_with_no_hit(self: ObjectNavEnv, position: Any, yaw: float) -> Any:
        obs = render_at(self, position, yaw)
        obs[DEPTH][:4, :4] = 0.0  # a patch of no-hit pixels in every view
        rendered.append(obs[DEPTH].copy())
        return obs

    def spy(self: SimulatedDetector, rgb: Any, depth: Any, labels: Any) -> Any:
        handed.append(np.array(depth))
        return detect(self, rgb, depth, labels)

    monkeypatch.setattr(ObjectNavEnv, "render_at", render_with_no_hit)
    monkeypatch.setattr(SimulatedDetector, "detect_with_truth", spy)
    probes = run_probes(data, [0], config, load_world_cooccurrence())
    assert probes.views == len(rendered) == len(handed) > 0
    cfg = config.env
    for obs_depth, depth in zip(rendered, handed, strict=True):
        np.testing.assert_array_equal(
            depth, denormalize_depth(obs_depth, cfg.min_depth, cfg.max_depth)
        )
        assert (depth[:4, :4] == 0.0).all()
        assert depth.max() > cfg.min_depth  # the rest is real depth in metres


@pytest.mark.slow
def test_probes_of_a_goal_phrase_take_the_category_it_names_as_the_target(tmp_path: Path):
    """On ovon-like the target is a phrase ("couch"): the detector and the ITM are asked for
    it, and the visible instances of the category it names are the ones to find."""
    from sernav.experiments.config import PerceptionConfig
    from sernav.sim.ovon import OvonSplitConfig, build_ovon_split, load_ovon_config, load_ovon_split
    from sernav.vocabulary.goals import object_categories

    split = OvonSplitConfig(categories="seen", names="synonym", num_houses=1, episodes_per_house=2)
    cfg = load_ovon_config("ovon-like").model_copy(update={"splits": {"s": split}})
    data = load_ovon_split(build_ovon_split(cfg, "s", tmp_path / "d"))
    assert not {e.object_category for e in data.episodes} & set(object_categories())
    config = EvalConfig(
        env=EnvConfig(width=160, height=120), perception=PerceptionConfig(noise="gdino")
    )
    probes = run_probes(data, [0, 1], config, load_world_cooccurrence())
    # the views facing a goal instance see the named category: visible targets and views of
    # the "target" case exist, and some are found under the phrase
    assert sum(probes.at_cut.visible) > 0 and probes.scores["target"]
    assert sum(probes.raw.found) > 0


# ------------------------------------------------------------------------------ the command


#: The keys of the ``--json`` file, as the command wrote them before its result was a record
#: (docs/perception.md and the published calibration JSONs read these).
RESULT_KEYS = {
    "agents",
    "benchmark_version",
    "keys",
    "store",
    "confidences",
    "dataset",
    "dataset_seed",
    "detector_at_vlfm_cut",
    "detector_expected_hallucinations_per_frame",
    "detector_precision",
    "detector_raw",
    "detector_recall",
    "distance_bands",
    "episodes",
    "frontier_spl",
    "frontier_sr",
    "itm_auroc",
    "itm_by_case",
    "itm_context_lift_ratio",
    "itm_median",
    "noise",
    "noise_scale",
    "outcomes",
    "paired",
    "probe_episodes",
    "probe_views",
    "samples",
    "seed",
    "split",
    "summaries",
    "versions",
    "vlfm_false_positive_stop_rate",
    "vlfm_minus_frontier_sr",
    "vlfm_minus_frontier_sr_se",
    "vlfm_spl",
    "vlfm_sr",
}
DISTRIBUTION_KEYS = {"n", "mean", "std", "p10", "p50", "p90"}
KEY_FIGURES = (
    "itm_auroc",
    "itm_context_lift_ratio",
    "itm_median",
    "frontier_sr",
    "vlfm_sr",
    "vlfm_minus_frontier_sr",
    "vlfm_false_positive_stop_rate",
    "detector_precision",
    "detector_recall",
)

FRACTIONS = (
    "itm_auroc",
    "itm_context_lift_ratio",
    "itm_median",
    "vlfm_sr",
    "frontier_sr",
    "vlfm_false_positive_stop_rate",
    "detector_precision",
    "detector_recall",
)


@pytest.mark.slow
def test_calibrate_smoke_on_val_mini(tmp_path: Path):
    config = small_camera_config(tmp_path, 120)
    out = tmp_path / "cal.json"
    plot = tmp_path / "cal.png"
    args = [
        "calibrate",
        "--dataset",
        "hm3d-like",
        "--split",
        "val-mini",
        "--noise",
        "gdino",
        "--episodes",
        "2",
        "--workers",
        "1",
        "--config",
        str(config),
        "--json",
        str(out),
        "--plot",
        str(plot),
    ]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    data: dict[str, Any] = json.loads(out.read_text(encoding="utf-8"))
    assert set(data) == RESULT_KEYS
    assert set(data["itm_by_case"]) == {"target", "lookalike", "context", "unrelated", "weak"}
    assert all(set(d) == DISTRIBUTION_KEYS for d in data["itm_by_case"].values())
    assert set(data["confidences"]) == {"correct", "confused", "hallucinated"}
    assert set(data["samples"]) == {"itm", "confidence"}
    assert set(data["paired"]) == {"both", "vlfm_only", "frontier_only", "neither"}
    assert set(data["summaries"]) == {"frontier", "vlfm"}
    for key in ("detector_raw", "detector_at_vlfm_cut"):
        assert len(data[key]["recall_by_band"]) == len(data["distance_bands"]) == 6
    assert data["detector_precision"] == data["detector_at_vlfm_cut"]["precision"]
    assert data["detector_recall"] == data["detector_at_vlfm_cut"]["recall"]
    for key in FRACTIONS:
        assert key in data
        assert data[key] is None or 0.0 <= data[key] <= 1.0, key
    assert -1.0 <= data["vlfm_minus_frontier_sr"] <= 1.0
    assert data["episodes"] == 2 and data["agents"] == ["frontier", "vlfm"]
    assert data["versions"]["noise_profile"] >= 2
    assert data["benchmark_version"] == 3 and data["store"] is None  # the default
    # every printed key with its interval and band (gdino: no navigation bands)
    assert set(data["keys"]) == set(KEY_FIGURES)
    for key in KEY_FIGURES:
        assert data["keys"][key]["value"] == data[key]
    assert data["keys"]["itm_auroc"]["band_low"] == 0.75
    assert data["keys"]["vlfm_sr"]["band_low"] is None
    assert plot.is_file() and plot.stat().st_size > 0
    # the file reads back as the record it was written from, and plots again
    (read,) = iter_results([out])
    assert read.model_dump(mode="json") == data
    assert read.to_json() + "\n" == out.read_text(encoding="utf-8")
    replot = tmp_path / "again.png"
    draw([read, read], replot)
    assert replot.is_file() and replot.stat().st_size > 0
    runs = tmp_path / "cal-runs"
    assert sorted(p.name for p in runs.iterdir()) == ["frontier", "vlfm"]  # only these two
    for agent in ("frontier", "vlfm"):
        summary = json.loads((runs / agent / "summary.json").read_text(encoding="utf-8"))
        assert summary["versions"] == data["versions"]
    # a rerun resumes the finished runs
    again = CliRunner().invoke(app, args)
    assert again.exit_code == 0, again.output
    assert json.loads(out.read_text(encoding="utf-8"))["vlfm_sr"] == data["vlfm_sr"]
