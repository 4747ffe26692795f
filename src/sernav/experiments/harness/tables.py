"""Markdown tables of a report: the paper-style main table, the failure taxonomy, the cells."""

from __future__ import annotations

from collections.abc import Sequence

from sernav.experiments.harness.aggregate import (
    CellSummary,
    Pooled,
    combo_label,
    group_cells,
    pool,
)
from sernav.experiments.harness.metrics import METRICS
from sernav.experiments.harness.spec import ExperimentSpec
from sernav.experiments.taxonomy import OUTCOMES

MISSING = "–"


def markdown_table(
    header: Sequence[str], rows: Sequence[Sequence[str]], numeric_from: int = 1
) -> list[str]:
    """A GitHub markdown table; columns from ``numeric_from`` on are right-aligned."""
    align = [("---:" if i >= numeric_from else "---") for i in range(len(header))]
    lines = ["| " + " | ".join(header) + " |", "| " + " | ".join(align) + " |"]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return lines


def format_pooled(metric: str, value: Pooled | None, with_ci: bool = True) -> str:
    """``74.5 [70.1, 78.6]`` (bootstrap CI), ``73.6 ± 1.4`` (over replicates), or ``–``."""
    if value is None:
        return MISSING
    info = METRICS[metric]
    text = info.format(value.mean)
    if value.std is not None:
        return f"{text} ± {info.format(value.std)}"
    if with_ci and value.low is not None and value.high is not None:
        return f"{text} [{info.format(value.low)}, {info.format(value.high)}]"
    return text


def main_table(spec: ExperimentSpec, summaries: Sequence[CellSummary]) -> list[str]:
    """The experiment's table laid out like the paper's: rows, column groups, metrics."""
    t = spec.table
    grouping = group_cells(spec, summaries, t.rows, t.columns)
    header = [t.row_header]
    for col in grouping.columns:
        for m in t.metrics:
            info = METRICS[m]
            name = f"{info.header} {info.arrow()}"
            header.append(f"{col} {name}" if col else name)
    rows: list[list[str]] = []
    for r in grouping.rows:
        row = [r]
        for col in grouping.columns:
            cells = grouping.entries.get((r, col), [])
            for m in t.metrics:
                row.append(format_pooled(m, pool(cells, m)))
        rows.append(row)
    return markdown_table(header, rows)


def cell_label(spec: ExperimentSpec, summary: CellSummary) -> str:
    axes = [*spec.table.rows, *spec.table.columns]
    return combo_label(spec, summary.cell, axes)


def taxonomy_table(spec: ExperimentSpec, summaries: Sequence[CellSummary]) -> list[str]:
    """Share of episodes (percent) per outcome, one row per cell that ran."""
    header = ["Cell", "Episodes", *OUTCOMES]
    rows: list[list[str]] = []
    for s in summaries:
        if not s.ran:
            continue
        row = [cell_label(spec, s), str(s.n)]
        row += [f"{100.0 * s.outcomes.get(o, 0) / s.n:.1f}" for o in OUTCOMES]
        rows.append(row)
    return markdown_table(header, rows)


def cells_table(spec: ExperimentSpec, summaries: Sequence[CellSummary]) -> list[str]:
    header = ["Cell", "Id", "Episodes", "Errors", "s / episode", "Status"]
    rows: list[list[str]] = []
    for s in summaries:
        if s.cell.unavailable is not None:
            status = f"not run: {s.cell.unavailable}"
        elif not s.complete:
            status = f"incomplete ({s.wanted - s.n} to go)"
        else:
            status = "done"
        seconds = s.metrics["seconds"]
        rows.append(
            [
                cell_label(spec, s),
                f"`{s.cell.id}`",
                MISSING if s.cell.unavailable is not None else f"{s.n}/{s.wanted}",
                str(s.errors),
                MISSING if not s.ran else f"{seconds.mean:.2f}",
                status,
            ]
        )
    return markdown_table(header, rows, numeric_from=len(header))


def paper_table(spec: ExperimentSpec) -> list[str]:
    if spec.paper is None:
        return []
    rows = [
        [label, *(MISSING if v is None else f"{v:.1f}" for v in values)]
        for label, values in spec.paper.rows.items()
    ]
    return markdown_table([spec.table.row_header, *spec.paper.columns], rows)
