"""Typed experiment configuration (one YAML per paper table or figure, in ``configs/``).

```yaml
name: table2_ablation            # folder of this experiment's reports
title: "Table 2: ablation of SER-Nav"
base:                            # EvalConfig fields shared by every cell
  dataset: hm3d-like
  split: val
  agent: {name: sernav}
  perception: {noise: yolo+gdino}
grids:                           # union of cartesian products (duplicates run once)
  - variant: [no_activation, no_similar_inhibition, no_failed_access, no_multilabel, full]
labels: {variant: {full: "SER-Nav Full"}}
table: {rows: [variant], metrics: [success, spl, soft_spl]}
plots:
  - {kind: bars, name: ablation, x: variant, y: [success, spl, soft_spl]}
```
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import yaml
from pydantic import Field, model_validator

from sernav.config import StrictModel, load_yaml_model, validate_model
from sernav.errors import ConfigError
from sernav.experiments.config import EvalConfig
from sernav.experiments.harness.axes import (
    AXES,
    BOOLEAN_AXES,
    NUMERIC_AXES,
    Axis,
    Scalar,
    same_value,
)
from sernav.experiments.harness.metrics import METRICS, Metric

#: EvalConfig fields a ``base`` may set (``targets``: the experiment's goal categories, e.g.
#: a control's); run-level options come from the command line.
BASE_FIELDS = frozenset(
    {
        "benchmark_version",
        "dataset",
        "split",
        "dataset_seed",
        "context_strength",
        "targets",
        "seed",
        "agent",
        "perception",
        "env",
    }
)
_NAME = r"^[a-z0-9][a-z0-9_\-]*$"


class TableSpec(StrictModel):
    """The report's main table: one row per value combination of ``rows``, one column group
    per value combination of ``columns``, one column per metric in each group."""

    rows: list[Axis] = Field(min_length=1)
    columns: list[Axis] = Field(default_factory=list)
    metrics: list[Metric] = Field(min_length=1)
    row_header: str = "Method"


class PlotSpec(StrictModel):
    """``bars``: categories ``x`` (an axis), one panel per metric in ``y``, grouped by
    ``series``; ``curve``: metric over a numeric axis ``x``, one line per ``series`` value;
    ``scatter``: metric ``y[0]`` against metric ``x``, one point per table row."""

    kind: Literal["bars", "curve", "scatter"]
    name: str = Field(pattern=_NAME)
    title: str = ""
    x: str
    y: list[Metric] = Field(min_length=1)
    series: Axis | None = None
    #: Only cells whose axes have these values (e.g. ``{theta: 0.45}`` for an R curve).
    where: dict[Axis, Scalar] = Field(default_factory=dict)

    @model_validator(mode="after")
    def _check(self) -> PlotSpec:
        if self.kind == "scatter":
            if self.x not in METRICS:
                raise ValueError(f"scatter plot '{self.name}': x must be a metric")
            if len(self.y) != 1:
                raise ValueError(f"scatter plot '{self.name}': y must be one metric")
        elif self.kind == "curve" and self.x not in NUMERIC_AXES:
            numeric = ", ".join(sorted(NUMERIC_AXES))
            raise ValueError(f"curve plot '{self.name}': x must be a numeric axis ({numeric})")
        elif self.kind == "bars" and self.x in METRICS:
            raise ValueError(f"bars plot '{self.name}': x must be an axis, not a metric")
        return self


class PaperTable(StrictModel):
    """The paper's numbers for the same table, printed beside ours for comparison."""

    caption: str
    columns: list[str] = Field(min_length=1)
    rows: dict[str, list[float | None]]

    @model_validator(mode="after")
    def _check(self) -> PaperTable:
        for label, values in self.rows.items():
            if len(values) != len(self.columns):
                raise ValueError(
                    f"paper row '{label}' has {len(values)} values for {len(self.columns)} columns"
                )
        return self


class PairedSpec(StrictModel):
    """Compare each value of ``axis`` with ``reference`` on the same episodes, within
    every combination of the other axes (see :mod:`sernav.experiments.harness.paired`)."""

    axis: Axis
    reference: Scalar
    #: Only these values are compared with the reference (default: every other value):
    #: for an axis whose values share episode ids without being the same episodes (two
    #: splits of ovon-like: only val-seen-synonyms holds val-seen's episodes).
    values: list[Scalar] | None = Field(default=None, min_length=1)

    @model_validator(mode="after")
    def _check(self) -> PairedSpec:
        if self.values is not None and any(same_value(v, self.reference) for v in self.values):
            raise ValueError(f"field 'values': the reference {self.reference!r} is one of them")
        return self


class ExperimentSpec(StrictModel):
    name: str = Field(pattern=_NAME)
    title: str
    description: str = ""
    #: EvalConfig fields every cell starts from (YAML, validated per cell).
    base: dict[str, object] = Field(default_factory=dict)
    grids: list[dict[Axis, list[Scalar]]] = Field(min_length=1)
    #: Display names of axis values; cells whose row labels coincide are *replicates* and are
    #: reported as mean +- std over them (e.g. three random relation sets).
    labels: dict[Axis, dict[str, str]] = Field(default_factory=dict)
    table: TableSpec
    plots: list[PlotSpec] = Field(default_factory=list)
    #: Paired comparisons for the report (e.g. every agent against SER-Nav).
    paired: list[PairedSpec] = Field(default_factory=list)
    paper: PaperTable | None = None

    @model_validator(mode="after")
    def _check(self) -> ExperimentSpec:
        unknown = sorted(set(self.base) - BASE_FIELDS)
        if unknown:
            raise ValueError(
                f"field 'base.{unknown[0]}': unknown or run-level field "
                f"(a base may set: {', '.join(sorted(BASE_FIELDS))})"
            )
        for i, grid in enumerate(self.grids):
            if not grid:
                raise ValueError(f"grids.{i}: an empty grid (give at least one axis)")
            for axis, values in grid.items():
                _check_values(f"grids.{i}.{axis}", axis, values)
        names = [p.name for p in self.plots]
        if len(names) != len(set(names)):
            raise ValueError("plots: two plots have the same name")
        return self


def _check_values(where: str, axis: str, values: list[Scalar]) -> None:
    if not values:
        raise ValueError(f"{where}: no values")
    for v in values:
        if axis in BOOLEAN_AXES:
            if not isinstance(v, bool):
                raise ValueError(f"{where}: {v!r} is not true or false")
        elif axis in NUMERIC_AXES:
            if isinstance(v, str | bool):
                raise ValueError(f"{where}: '{v}' is not a number")
        elif not isinstance(v, str):
            raise ValueError(f"{where}: {v!r} is not a name (write it as a string)")


def load_experiment_spec(path: Path) -> ExperimentSpec:
    """Read and validate an experiment YAML (one-line ConfigError naming file and field)."""
    return load_yaml_model(ExperimentSpec, Path(path))


@dataclass(frozen=True)
class Experiment:
    """A spec with where it came from: relative paths in it point from ``config_dir``,
    and errors about it name ``source``."""

    spec: ExperimentSpec
    config_dir: Path
    source: str

    @staticmethod
    def load(path: Path) -> Experiment:
        """Read an experiment YAML; its ``base`` is checked as an evaluation config here, so
        a problem in it is named at its place in the file (``base.agent.sernav.thta``)."""
        path = Path(path)
        spec = load_experiment_spec(path)
        validate_model(EvalConfig, spec.base, str(path), at="base")
        return Experiment(spec, path.resolve().parent, str(path))


def parse_pin(text: str) -> tuple[str, object]:
    """``--set`` values: ``"split=val-mini"``, ``"theta=0.45"`` (an axis) or
    ``"env.max_episode_steps=100"`` (a dotted EvalConfig path; the value is read as YAML)."""
    name, sep, raw = text.partition("=")
    name, raw = name.strip(), raw.strip()
    if name in AXES and sep:
        if name in BOOLEAN_AXES:
            if raw.lower() not in ("true", "false"):
                raise ConfigError(f"--set {text}: '{raw}' is not true or false")
            return name, raw.lower() == "true"
        if name not in NUMERIC_AXES:
            return name, raw
        try:
            return name, float(raw)
        except ValueError as exc:
            raise ConfigError(f"--set {text}: '{raw}' is not a number") from exc
    if not sep or name.split(".")[0] not in BASE_FIELDS:
        raise ConfigError(
            f"--set {text}: expected AXIS=VALUE (AXIS one of {', '.join(AXES)}) or "
            "a config path such as env.max_episode_steps=100"
        )
    try:
        value: object = yaml.safe_load(raw)
    except yaml.YAMLError as exc:
        raise ConfigError(f"--set {text}: '{raw}' is not a valid value") from exc
    return name, value
