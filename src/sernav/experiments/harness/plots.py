"""Report plots (PNG): bars (ablation, detectors), curves (sensitivity, robustness) and
scatter (efficiency), with 95% bootstrap intervals (or +- std over replicates) as error bars.

Uses :class:`matplotlib.figure.Figure` directly, so no pyplot state or GUI backend is touched.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from matplotlib.axes import Axes
from matplotlib.figure import Figure

from sernav.experiments.harness.aggregate import (
    CellSummary,
    Pooled,
    combo_label,
    incomplete_note,
    matches,
    pool,
    value_label,
)
from sernav.experiments.harness.metrics import METRICS
from sernav.experiments.harness.spec import ExperimentSpec, PlotSpec


@dataclass(frozen=True)
class Point:
    mean: float
    err_low: float
    err_high: float


def to_point(metric: str, value: Pooled) -> Point:
    """Plot coordinates in display units (percent for SR/SPL/SoftSPL), asymmetric errors."""
    scale = 100.0 if METRICS[metric].percent else 1.0
    mean = scale * value.mean
    if value.std is not None:
        spread = scale * value.std
        return Point(mean, spread, spread)
    if value.low is not None and value.high is not None:
        return Point(mean, mean - scale * value.low, scale * value.high - mean)
    return Point(mean, 0.0, 0.0)


def axis_title(metric: str) -> str:
    info = METRICS[metric]
    return f"{info.header} (%)" if info.percent else info.header


def write_plots(
    spec: ExperimentSpec, summaries: Sequence[CellSummary], folder: Path
) -> dict[str, Path | None]:
    """Every plot of ``spec`` into ``folder``; a plot with no data yet maps to None.

    A plot with no data also removes the picture an earlier invocation left under its name
    (e.g. a report filtered to other cells), so the folder never shows figures that the
    report beside it does not describe."""
    folder.mkdir(parents=True, exist_ok=True)
    out: dict[str, Path | None] = {}
    for plot in spec.plots:
        path = folder / f"{plot.name}.png"
        chosen = [s for s in summaries if s.ran and matches(s.cell, plot.where)]
        fig = _draw(spec, plot, chosen) if chosen else None
        if fig is None:
            path.unlink(missing_ok=True)
            out[plot.name] = None
            continue
        note = incomplete_note(spec, chosen)
        if note is not None:
            # A partial cell's bar looks like a whole one; the footnote says it is not.
            fig.text(0.5, -0.02, note, ha="center", va="top", fontsize=7, wrap=True)
        fig.savefig(path, dpi=120, bbox_inches="tight")
        out[plot.name] = path
    return out


def _draw(spec: ExperimentSpec, plot: PlotSpec, chosen: Sequence[CellSummary]) -> Figure | None:
    if plot.kind == "scatter":
        return _scatter(spec, plot, chosen)
    panels = len(plot.y)
    fig = Figure(figsize=(4.2 * panels, 3.4), layout="constrained")
    axes = fig.subplots(1, panels, squeeze=False)[0]
    drawn = False
    for ax, metric in zip(axes, plot.y, strict=True):
        if plot.kind == "bars":
            drawn |= _bars(spec, plot, chosen, metric, ax)
        else:
            drawn |= _curve(spec, plot, chosen, metric, ax)
        ax.set_ylabel(axis_title(metric))
        ax.grid(axis="y", alpha=0.3)
    if plot.title:
        fig.suptitle(plot.title)
    return fig if drawn else None


def _series_of(spec: ExperimentSpec, plot: PlotSpec, s: CellSummary) -> str:
    return "" if plot.series is None else value_label(spec, plot.series, s.cell.axes[plot.series])


def _ordered(labels: Sequence[str]) -> list[str]:
    seen: list[str] = []
    for label in labels:
        if label not in seen:
            seen.append(label)
    return seen


def _bars(
    spec: ExperimentSpec,
    plot: PlotSpec,
    chosen: Sequence[CellSummary],
    metric: str,
    ax: Axes,
) -> bool:
    cats = _ordered([value_label(spec, plot.x, s.cell.axes[plot.x]) for s in chosen])
    series = _ordered([_series_of(spec, plot, s) for s in chosen])
    width = 0.8 / len(series)
    drawn = False
    for k, name in enumerate(series):
        xs: list[float] = []
        points: list[Point] = []
        for i, cat in enumerate(cats):
            group = [
                s
                for s in chosen
                if value_label(spec, plot.x, s.cell.axes[plot.x]) == cat
                and _series_of(spec, plot, s) == name
            ]
            value = pool(group, metric)
            if value is not None:
                xs.append(i + (k - (len(series) - 1) / 2) * width)
                points.append(to_point(metric, value))
        if not points:
            continue
        drawn = True
        ax.bar(
            xs,
            [p.mean for p in points],
            width=width,
            yerr=[[p.err_low for p in points], [p.err_high for p in points]],
            capsize=3,
            label=name or None,
        )
    ax.set_xticks(range(len(cats)))
    ax.set_xticklabels(cats, rotation=25, ha="right")
    if len(series) > 1:
        ax.legend(fontsize=8)
    return drawn


def _curve(
    spec: ExperimentSpec,
    plot: PlotSpec,
    chosen: Sequence[CellSummary],
    metric: str,
    ax: Axes,
) -> bool:
    series = _ordered([_series_of(spec, plot, s) for s in chosen])
    drawn = False
    for name in series:
        members = [s for s in chosen if _series_of(spec, plot, s) == name]
        xs = sorted({float(s.cell.axes[plot.x]) for s in members})
        line: list[tuple[float, Point]] = []
        for x in xs:
            group = [s for s in members if abs(float(s.cell.axes[plot.x]) - x) < 1e-9]
            value = pool(group, metric)
            if value is not None:
                line.append((x, to_point(metric, value)))
        if not line:
            continue
        drawn = True
        px = [x for x, _ in line]
        ax.plot(px, [p.mean for _, p in line], marker="o", label=name or None)
        ax.fill_between(
            px,
            [p.mean - p.err_low for _, p in line],
            [p.mean + p.err_high for _, p in line],
            alpha=0.2,
        )
    ax.set_xlabel(plot.x)
    if len(series) > 1:
        ax.legend(fontsize=8)
    return drawn


def _scatter(spec: ExperimentSpec, plot: PlotSpec, chosen: Sequence[CellSummary]) -> Figure | None:
    rows = spec.table.rows
    labels = _ordered([combo_label(spec, s.cell, rows) for s in chosen])
    fig = Figure(figsize=(5.0, 3.8), layout="constrained")
    ax = fig.subplots()
    y_metric = plot.y[0]
    drawn = False
    for label in labels:
        group = [s for s in chosen if combo_label(spec, s.cell, rows) == label]
        xv, yv = pool(group, plot.x), pool(group, y_metric)
        if xv is None or yv is None:
            continue
        drawn = True
        xp, yp = to_point(plot.x, xv), to_point(y_metric, yv)
        ax.errorbar(
            [xp.mean],
            [yp.mean],
            xerr=[[xp.err_low], [xp.err_high]],
            yerr=[[yp.err_low], [yp.err_high]],
            fmt="o",
            capsize=3,
        )
        ax.annotate(label, (xp.mean, yp.mean), textcoords="offset points", xytext=(5, 5))
    ax.set_xlabel(axis_title(plot.x))
    ax.set_ylabel(axis_title(y_metric))
    ax.grid(alpha=0.3)
    if plot.title:
        fig.suptitle(plot.title)
    return fig if drawn else None
