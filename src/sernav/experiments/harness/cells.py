"""Cells: the grid of an experiment expanded into complete evaluation configs.

A cell's id is readable and content-addressed, e.g. ``sernav-no_activation-hm3d-like-val-
1a2b3c4d``: the hash covers everything that defines its results (the EvalConfig's run
identity, with any file it names replaced by the hash of the file's content, and, once the
dataset is built, the hash of the episodes themselves), so the same cell in two experiments,
or in two checkouts, has the same id and is run once.
"""

from __future__ import annotations

import copy
import gzip
import hashlib
import itertools
import json
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path

from pydantic import ValidationError

from sernav.config import format_validation_error
from sernav.errors import ConfigError
from sernav.experiments.config import EvalConfig
from sernav.experiments.harness.axes import (
    AXES,
    AXIS_PATHS,
    FILE_AXES,
    OMITTED_DEFAULTS,
    Scalar,
    looks_like_file,
    read_axis,
    write_axis,
)
from sernav.experiments.harness.spec import Experiment
from sernav.policy.config import AGENTS, OTHER_AGENTS_ALLOWED


@dataclass(frozen=True)
class Cell:
    id: str
    #: The cell's evaluation config, with file paths resolved against the config's folder.
    config: EvalConfig
    #: Every axis's value as written in the experiment config (after ``--set`` pins).
    axes: dict[str, Scalar]
    #: What defines the cell's results (portable: files are named by their content hash).
    identity: dict[str, object]
    #: Why the cell cannot run now (agent not registered, file missing), else None.
    unavailable: str | None = None


def expand_cells(experiment: Experiment, pins: Mapping[str, object] | None = None) -> list[Cell]:
    """One cell per distinct grid point, in grid order; ``pins`` fix axes in every cell.

    Grid points whose configs define the same results share a cell id (a baseline under a
    SER-Nav-only axis such as ``theta``): each point keeps its own cell, with its own axis
    values for tables and plots, and the episodes of an id run once.
    """
    spec, config_dir, source = experiment.spec, experiment.config_dir, experiment.source
    cells: dict[tuple[str, tuple[tuple[str, Scalar], ...]], Cell] = {}
    for g, grid in enumerate(spec.grids):
        axes = list(grid)
        for combo in itertools.product(*(grid[a] for a in axes)):
            data: dict[str, object] = copy.deepcopy(spec.base)
            for axis, value in zip(axes, combo, strict=True):
                write_axis(data, axis, value)
            for pinned, pin_value in (pins or {}).items():
                write_axis(data, pinned, pin_value)
            cell = _make_cell(data, config_dir, source, _locator(g, axes, pins or {}))
            cells.setdefault((cell.id, tuple(sorted(cell.axes.items()))), cell)
    return list(cells.values())


def _locator(g: int, axes: Sequence[str], pins: Mapping[str, object]) -> Callable[[str], str]:
    """Where a config field of a cell of grid ``g`` was set: the grid's axis, a ``--set``
    pin, or else the experiment's ``base``."""
    by_path = {AXIS_PATHS.get(name, name): name for name in pins}
    axis_paths = {AXIS_PATHS[a]: a for a in axes}

    def locate(path: str) -> str:
        if path in by_path:
            return f"--set {by_path[path]}"
        for field, axis in axis_paths.items():
            if path == field or path.startswith(field + "."):
                return f"grids.{g}.{axis}"
        return f"base.{path}"

    return locate


def _validated(data: dict[str, object], source: str, locate: Callable[[str], str]) -> EvalConfig:
    try:
        # A baseline under a SER-Nav-only axis is part of a grid by design.
        return EvalConfig.model_validate(data, context=OTHER_AGENTS_ALLOWED)
    except ValidationError as exc:
        raise ConfigError(format_validation_error(exc, source, EvalConfig, locate=locate)) from exc


def _make_cell(
    data: dict[str, object], config_dir: Path, source: str, locate: Callable[[str], str]
) -> Cell:
    written = _validated(data, source, locate)
    dump = written.model_dump(mode="json")
    axes = _axis_values(dump)
    resolved_data = copy.deepcopy(dump)
    missing: list[str] = []
    for axis in sorted(FILE_AXES):
        value = axes[axis]
        if isinstance(value, str) and looks_like_file(value):
            path = Path(value) if Path(value).is_absolute() else config_dir / value
            write_axis(resolved_data, axis, str(path))
            if not path.is_file():
                missing.append(f"{axis} file {path} not found")
    config = _validated(resolved_data, source, locate)
    identity = portable_identity(config)
    cell_id = cell_id_for(config, identity)
    reason: str | None = None
    if config.agent.name not in AGENTS:
        reason = (
            f"agent '{config.agent.name}' is not registered yet (available: {', '.join(AGENTS)})"
        )
    elif missing:
        reason = missing[0]
    return Cell(id=cell_id, config=config, axes=axes, identity=identity, unavailable=reason)


def portable_identity(config: EvalConfig) -> dict[str, object]:
    """``config.run_identity()`` with every file-valued axis replaced by ``name#sha256:...``
    of the file's content, so the identity does not depend on where the checkout lives."""
    identity = config.run_identity()
    for axis in sorted(FILE_AXES):
        value = read_axis(identity, axis)
        if isinstance(value, str) and looks_like_file(value):
            write_axis(identity, axis, file_token(Path(value)))
    return identity


def file_token(path: Path) -> str:
    if not path.is_file():
        return f"{path.name}#missing"
    digest = hashlib.sha256(path.read_bytes()).hexdigest()[:16]
    return f"{path.name}#sha256:{digest}"


def _axis_values(dump: dict[str, object]) -> dict[str, Scalar]:
    """Every axis's value in a config's JSON dump."""
    axes: dict[str, Scalar] = {}
    for axis in AXES:
        value = read_axis(dump, axis)
        if value is None and axis in OMITTED_DEFAULTS:
            value = OMITTED_DEFAULTS[axis]  # left out of the dump at its default
        assert isinstance(value, str | int | float)
        axes[axis] = value
    return axes


def lone_cell(config: EvalConfig, split_file: Path) -> Cell:
    """The cell that any experiment with ``config``'s settings makes (the same id, identity
    and axis values), bound to the episodes of ``split_file``: for a tool that runs the
    episodes itself and keeps them where experiments find them
    (:mod:`sernav.experiments.harness.shared`)."""
    identity = portable_identity(config)
    cell = Cell(
        id=cell_id_for(config, identity),
        config=config,
        axes=_axis_values(config.model_dump(mode="json")),
        identity=identity,
    )
    return with_episodes(cell, split_digest(split_file))


def cell_id_for(config: EvalConfig, identity: Mapping[str, object]) -> str:
    blob = json.dumps(identity, sort_keys=True).encode("utf-8")
    digest = hashlib.sha256(blob).hexdigest()[:8]
    agent: str = config.agent.name
    if config.agent.variant != "full":
        agent = f"{agent}-{config.agent.variant}"
    dataset = Path(config.dataset).name.split(".")[0]
    return f"{agent}-{dataset}-{config.split}-{digest}"


def split_digest(split_file: Path) -> str:
    """Hash of the episodes a split holds (its json.gz and ``content/*.json.gz``, hashed
    decompressed, so rebuilding the same split elsewhere gives the same digest)."""
    h = hashlib.sha256()
    files = [split_file, *sorted((split_file.parent / "content").glob("*.json.gz"))]
    for f in files:
        data = f.read_bytes()
        h.update(gzip.decompress(data) if f.name.endswith(".gz") else data)
    return h.hexdigest()[:16]


def with_episodes(cell: Cell, digest: str) -> Cell:
    """The cell bound to the episodes it runs on: the dataset generator may change between
    versions while the dataset's name and config stay the same, and results on other
    episodes must never be mixed with (or mistaken for) these."""
    identity = {**cell.identity, "episodes": f"sha256:{digest}"}
    return replace(cell, id=cell_id_for(cell.config, identity), identity=identity)


def episode_key(cell_id: str, episode_id: str) -> str:
    """Key of one episode of one cell in the shared results store."""
    return f"{cell_id}/{episode_id}"
