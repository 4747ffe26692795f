"""Measure the simulated perception profiles on embedded-benchmark views.

Renders a fixed, seeded set of views from every episode of a dataset split (the 12-view spin
at the start, the goal view points, random navigable poses), runs every profile's simulated
detector and ITM proxy on each view, and reports per profile:

- precision (share of detections that are the right instance with the right label);
- recall by distance band (visible goal-category instances above the visibility threshold
  that are detected with their own label);
- confusion per target category (detections labelled with a goal category that are really a
  look-alike instance, or a hallucination) and false positives per frame;
- ITM score distributions for views where the episode's target is visible vs not.

The detectors are queried with the dataset's goal vocabulary (what a target-only agent asks
for, all goals at once). Writes a plot (``--plot``), the figures as JSON (``--json``) and
prints the Markdown tables used in ``docs/perception.md``.

    python scripts/calibrate_perception.py --plot docs/img/perception_calibration.png
"""

from __future__ import annotations

import argparse
import json
import math
from collections import Counter, defaultdict
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from sernav.perception import GroundTruthFeed, SimulatorFrame, load_noise_profile
from sernav.perception.similarity import load_similarity_table
from sernav.perception.simulated import SimulatedDetector, SimulatedITM
from sernav.perception.simulated.frame import FrameAnalyzer
from sernav.sim import make_env
from sernav.sim.catalog import load_catalog
from sernav.sim.env import ObjectNavEnv
from sernav.types import DEPTH, RGB, Observations

DISTANCE_BANDS = (0.0, 1.0, 2.0, 3.0, 4.0, 5.0, math.inf)
SPIN_VIEWS = 12
RANDOM_VIEWS = 6
GOAL_VIEW_POINTS = 3


@dataclass(frozen=True)
class View:
    episode_key: str
    step: int
    target: str
    observations: Observations


def metric_depth(env: ObjectNavEnv, normalised: NDArray[np.float32]) -> NDArray[np.float32]:
    """Habitat-normalised depth back to metres (0, i.e. no hit or nearer than min_depth,
    becomes min_depth)."""
    cfg = env.config
    d = normalised[:, :, 0] if normalised.ndim == 3 else normalised
    return (cfg.min_depth + d * (cfg.max_depth - cfg.min_depth)).astype(np.float32)


def views(env: ObjectNavEnv, seed: int, episodes: int | None) -> Iterator[View]:
    """The calibration views of each episode, deterministic in ``seed``."""
    rng = np.random.default_rng(seed)
    count = len(env.episodes) if episodes is None else min(episodes, len(env.episodes))
    for index in range(count):
        env.reset(index)
        ep = env.current_episode
        key = f"{ep.scene_key}:{ep.episode_id}"
        poses: list[tuple[tuple[float, float, float], float]] = []
        start, yaw0 = env.agent_state.position, env.agent_state.yaw
        poses += [(start, yaw0 + k * 2 * math.pi / SPIN_VIEWS) for k in range(SPIN_VIEWS)]
        for goal in env.goals:
            picks = rng.permutation(len(goal.view_points))[:GOAL_VIEW_POINTS]
            for p in picks:
                vp = goal.view_points[int(p)]
                poses.append((vp.position, _yaw_of(vp.rotation)))
        points = env.nav_grid.navigable_points(env.nav_grid.largest_component())
        for p in rng.choice(len(points), size=min(RANDOM_VIEWS, len(points)), replace=False):
            x, z = points[int(p)]
            poses.append(((float(x), start[1], float(z)), float(rng.uniform(-math.pi, math.pi))))
        for step, (position, yaw) in enumerate(poses):
            yield View(key, step, ep.object_category, env.render_at(position, yaw))


def _yaw_of(rotation: tuple[float, float, float, float]) -> float:
    from sernav.geometry import quaternion_to_yaw

    return quaternion_to_yaw(rotation)


@dataclass
class ProfileStats:
    """Counts accumulated for one profile."""

    detections: int = 0
    correct: int = 0
    confused: int = 0
    hallucinated: int = 0
    frames: int = 0
    visible_by_band: Counter[int] = field(default_factory=Counter)
    found_by_band: Counter[int] = field(default_factory=Counter)
    per_label: dict[str, Counter[str]] = field(default_factory=lambda: defaultdict(Counter))
    itm_visible: list[float] = field(default_factory=list)
    itm_absent: list[float] = field(default_factory=list)


def band_of(distance_m: float) -> int:
    return int(np.searchsorted(DISTANCE_BANDS, distance_m, side="right")) - 1


def calibrate(
    dataset: str, split: str, seed: int, profiles: list[str], episodes: int | None
) -> dict[str, Any]:
    env = make_env(dataset, split)
    vocabulary = sorted(load_catalog().vocabulary(dataset.split("-")[0]))
    table = load_similarity_table()
    feed = GroundTruthFeed()
    loaded = {name: load_noise_profile(name, 1.0) for name in profiles}
    # One analyzer per profile shared by its detector and ITM, as make_simulated_perception does.
    analyzers = {n: FrameAnalyzer() for n in loaded}
    detectors = {n: SimulatedDetector(p, feed, seed, analyzers[n]) for n, p in loaded.items()}
    itms = {n: SimulatedITM(p, feed, seed, table, analyzers[n]) for n, p in loaded.items()}
    stats = {n: ProfileStats() for n in profiles}
    analyzer = FrameAnalyzer()
    min_pixels = {n: p.visibility.min_pixels for n, p in loaded.items()}
    n_views = 0
    for view in views(env, seed, episodes):
        obs = view.observations
        frame = SimulatorFrame.from_observations(
            obs, env.instance_table, view.episode_key, view.step
        )
        feed.publish(frame)
        rgb = np.asarray(obs[RGB], dtype=np.uint8)
        depth = metric_depth(env, np.asarray(obs[DEPTH], dtype=np.float32))
        analysis = analyzer.analyse(frame)
        lookup = analysis.lookup
        goal_codes = {lookup.code(c) for c in vocabulary} - {-1}
        target_code = lookup.code(view.target)
        n_views += 1
        for name in profiles:
            st = stats[name]
            threshold = min_pixels[name]
            visible = [
                int(i)
                for i in analysis.candidate_ids(threshold)
                if int(lookup.category_of[i]) in goal_codes
            ]
            found = detectors[name].detect_with_truth(rgb, depth, vocabulary)
            score = itms[name].score(rgb, view.target)
            st.frames += 1
            right = {t.truth.instance_id for t in found if t.truth.kind == "correct"}
            for iid in visible:
                band = band_of(analysis.geometry(iid, depth).distance_m)
                st.visible_by_band[band] += 1
                st.found_by_band[band] += iid in right
            for t in found:
                st.detections += 1
                kind = t.truth.kind
                setattr(st, kind, getattr(st, kind) + 1)
                source = t.truth.true_category if kind != "hallucinated" else "(hallucination)"
                st.per_label[t.detection.label][source or "?"] += 1
            target_visible = target_code >= 0 and analysis.category_areas[target_code] >= threshold
            (st.itm_visible if target_visible else st.itm_absent).append(score)
    return summarise(stats, loaded, vocabulary, n_views, dataset, split, seed)


def summarise(
    stats: dict[str, ProfileStats],
    profiles: dict[str, Any],
    vocabulary: list[str],
    n_views: int,
    dataset: str,
    split: str,
    seed: int,
) -> dict[str, Any]:
    out: dict[str, Any] = {
        "dataset": dataset,
        "split": split,
        "seed": seed,
        "views": n_views,
        "labels": vocabulary,
        "bands": [_band_name(i) for i in range(len(DISTANCE_BANDS) - 1)],
        "profiles": {},
    }
    for name, st in stats.items():
        per_label = {}
        for label in vocabulary:
            counts = st.per_label.get(label, Counter())
            total = sum(counts.values())
            wrong = {k: v for k, v in counts.items() if k not in (label, "(hallucination)")}
            per_label[label] = {
                "detections": total,
                "precision": _ratio(counts.get(label, 0), total),
                "look_alike_rate": _ratio(sum(wrong.values()), total),
                "hallucination_rate": _ratio(counts.get("(hallucination)", 0), total),
                "top_look_alikes": sorted(wrong.items(), key=lambda kv: -kv[1])[:3],
                "false_positives_per_frame": (total - counts.get(label, 0)) / st.frames,
            }
        itm_vis, itm_abs = np.array(st.itm_visible), np.array(st.itm_absent)
        bands = range(len(DISTANCE_BANDS) - 1)
        out["profiles"][name] = {
            "frames": st.frames,
            "detections": st.detections,
            "precision": _ratio(st.correct, st.detections),
            "recall": _ratio(sum(st.found_by_band.values()), sum(st.visible_by_band.values())),
            "recall_by_band": [_ratio(st.found_by_band[b], st.visible_by_band[b]) for b in bands],
            "visible_by_band": [st.visible_by_band[b] for b in bands],
            "false_positives_per_frame": (st.confused + st.hallucinated) / st.frames,
            "look_alike_fp_per_frame": st.confused / st.frames,
            "hallucinations_per_frame": st.hallucinated / st.frames,
            "configured_hallucinations_per_frame": sum(
                profiles[name].hallucination_rate_for(label) for label in vocabulary
            ),
            "per_label": per_label,
            "itm_visible": _distribution(itm_vis),
            "itm_absent": _distribution(itm_abs),
            "itm_auroc": _auroc(itm_vis, itm_abs),
            "itm_visible_scores": np.round(itm_vis, 4).tolist(),
            "itm_absent_scores": np.round(itm_abs, 4).tolist(),
        }
    return out


def _band_name(i: int) -> str:
    lo, hi = DISTANCE_BANDS[i], DISTANCE_BANDS[i + 1]
    return f">{lo:g} m" if math.isinf(hi) else f"{lo:g}-{hi:g} m"


def _ratio(a: float, b: float) -> float | None:
    return None if b == 0 else a / b


def _distribution(x: NDArray[np.float64]) -> dict[str, float | int | None]:
    if x.size == 0:
        return {"n": 0, "mean": None, "std": None, "p10": None, "p50": None, "p90": None}
    p10, p50, p90 = np.percentile(x, [10, 50, 90])
    return {
        "n": int(x.size),
        "mean": float(x.mean()),
        "std": float(x.std()),
        "p10": float(p10),
        "p50": float(p50),
        "p90": float(p90),
    }


def _auroc(pos: NDArray[np.float64], neg: NDArray[np.float64]) -> float | None:
    """P(score of a target-visible view > score of a target-absent view), ties half."""
    if pos.size == 0 or neg.size == 0:
        return None
    both = np.concatenate([pos, neg])
    order = np.argsort(both, kind="mergesort")
    ranks = np.empty(both.size)
    ranks[order] = np.arange(1, both.size + 1)
    for value in np.unique(both):  # average ranks of ties
        tie = both == value
        if tie.sum() > 1:
            ranks[tie] = ranks[tie].mean()
    return float((ranks[: pos.size].sum() - pos.size * (pos.size + 1) / 2) / (pos.size * neg.size))


# ------------------------------------------------------------------------------ output


def markdown(result: dict[str, Any]) -> str:
    names = list(result["profiles"])
    prof = result["profiles"]
    f = _fmt
    lines = [
        f"Measured on {result['views']} views of `{result['dataset']}` / `{result['split']}` "
        f"(seed {result['seed']}), labels queried: {', '.join(result['labels'])}.",
        "",
        "| profile | precision | recall | FP / frame | look-alike FP / frame | "
        "hallucinations / frame (configured) |",
        "|---|---|---|---|---|---|",
    ]
    for n in names:
        p = prof[n]
        lines.append(
            f"| {n} | {f(p['precision'])} | {f(p['recall'])} | "
            f"{p['false_positives_per_frame']:.3f} | {p['look_alike_fp_per_frame']:.3f} | "
            f"{p['hallucinations_per_frame']:.3f} "
            f"({p['configured_hallucinations_per_frame']:.3f}) |"
        )
    lines += [
        "",
        "Recall by distance band (median depth of the instance; visible instances in brackets):",
        "",
        "| profile | " + " | ".join(result["bands"]) + " |",
        "|---|" + "---|" * len(result["bands"]),
    ]
    for n in names:
        p = prof[n]
        cells = [
            f"{f(r)} ({v})" for r, v in zip(p["recall_by_band"], p["visible_by_band"], strict=True)
        ]
        lines.append(f"| {n} | " + " | ".join(cells) + " |")
    lines += [
        "",
        "Per target label: precision / look-alike share / hallucination share of the "
        "detections with that label, and the commonest look-alikes:",
        "",
        "| label | " + " | ".join(names) + " | look-alikes (" + names[-1] + ") |",
        "|---|" + "---|" * (len(names) + 1),
    ]
    for label in result["labels"]:
        cells = []
        for n in names:
            q = prof[n]["per_label"][label]
            cells.append(
                f"{f(q['precision'])} / {f(q['look_alike_rate'])} / "
                f"{f(q['hallucination_rate'])} (n={q['detections']})"
            )
        top = prof[names[-1]]["per_label"][label]["top_look_alikes"]
        tops = ", ".join(f"{k} {v}" for k, v in top) or "-"
        lines.append(f"| {label} | " + " | ".join(cells) + f" | {tops} |")
    lines += [
        "",
        "ITM score (episode target) when the target is visible vs not:",
        "",
        "| profile | visible: mean (p10-p90) | not visible: mean (p10-p90) | AUROC |",
        "|---|---|---|---|",
    ]
    for n in names:
        v, a = prof[n]["itm_visible"], prof[n]["itm_absent"]
        lines.append(
            f"| {n} | {f(v['mean'])} ({f(v['p10'])}-{f(v['p90'])}), n={v['n']} | "
            f"{f(a['mean'])} ({f(a['p10'])}-{f(a['p90'])}), n={a['n']} | "
            f"{f(prof[n]['itm_auroc'])} |"
        )
    return "\n".join(lines)


def _fmt(x: float | None) -> str:
    return "-" if x is None else f"{x:.3f}"


def plot(result: dict[str, Any], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(result["profiles"])
    prof = result["profiles"]
    fig, axes = plt.subplots(2, 2, figsize=(10, 7), dpi=80)
    ax = axes[0, 0]
    for n in names:
        r = [np.nan if x is None else x for x in prof[n]["recall_by_band"]]
        ax.plot(range(len(r)), r, marker="o", label=n)
    ax.set_xticks(range(len(result["bands"])), result["bands"], fontsize=8)
    ax.set_ylim(0, 1.05)
    ax.set_title("recall by distance (goal categories)")
    ax.legend(fontsize=8)
    ax = axes[0, 1]
    x = np.arange(len(names))
    ax.bar(
        x - 0.2,
        [prof[n]["look_alike_fp_per_frame"] for n in names],
        0.4,
        label="look-alike FP / frame",
    )
    ax.bar(
        x + 0.2,
        [prof[n]["hallucinations_per_frame"] for n in names],
        0.4,
        label="hallucinations / frame",
    )
    for i, n in enumerate(names):
        top = max(prof[n]["look_alike_fp_per_frame"], prof[n]["hallucinations_per_frame"])
        ax.text(i, top, f"P={_fmt(prof[n]['precision'])}", ha="center", va="bottom", fontsize=8)
    ax.set_xticks(x, names)
    ax.set_title("false positives per frame (precision in text)")
    ax.legend(fontsize=8)
    ax = axes[1, 0]
    labels = result["labels"]
    width = 0.8 / len(names)
    for i, n in enumerate(names):
        rates = [1.0 - (prof[n]["per_label"][lab]["precision"] or 1.0) for lab in labels]
        ax.bar(np.arange(len(labels)) + (i - (len(names) - 1) / 2) * width, rates, width, label=n)
    ax.set_xticks(range(len(labels)), labels, fontsize=8, rotation=20)
    ax.set_title("wrong share of detections per target label")
    ax.legend(fontsize=8)
    ax = axes[1, 1]
    bins = np.linspace(0.0, 0.6, 31)
    for n, color in zip(names, ("C0", "C1", "C2", "C3"), strict=False):
        ax.hist(
            prof[n]["itm_absent_scores"],
            bins=bins,
            histtype="step",
            color=color,
            linestyle="--",
            density=True,
        )
        ax.hist(
            prof[n]["itm_visible_scores"],
            bins=bins,
            histtype="step",
            color=color,
            density=True,
            label=f"{n}",
        )
    ax.set_title("ITM score: target visible (solid) vs not (dashed)", fontsize=10)
    ax.legend(fontsize=8)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dataset", default="hm3d-like")
    parser.add_argument("--split", default="val-mini")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--profiles", nargs="+", default=["oracle", "gdino", "yolo+gdino"])
    parser.add_argument("--episodes", type=int, default=None, help="first N episodes only")
    parser.add_argument("--plot", type=Path, default=None)
    parser.add_argument("--json", type=Path, default=None)
    args = parser.parse_args(argv)
    result = calibrate(args.dataset, args.split, args.seed, args.profiles, args.episodes)
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(result, indent=1) + "\n", encoding="utf-8")
    if args.plot is not None:
        plot(result, args.plot)
    print(markdown(result))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
