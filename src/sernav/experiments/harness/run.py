"""Run an experiment: expand its cells, run the missing episodes on a backend, report.

Layout of an output folder ``DIR`` (shared by any number of experiments):

- ``DIR/results.jsonl``: the results store, one line per finished episode, keyed
  ``"<cell-id>/<episode-id>"`` (see :mod:`sernav.experiments.store`);
- ``DIR/cells.json``: every cell ever run there, with its identity and axis values;
- ``DIR/<experiment-name>/``: ``report.md``, ``summary.csv``, ``summary.json``,
  ``episodes.csv`` and ``plots/*.png``.

Rerunning on the same folder resumes: an episode already in the store is never run again.
The folder has one owner at a time (:mod:`sernav.experiments.lock`): a second run on it
fails at once.
"""

from __future__ import annotations

import contextlib
import json
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from sernav.config import BenchmarkVersion
from sernav.episode.records import EpisodeRecord
from sernav.errors import ConfigError
from sernav.experiments.harness.aggregate import CellSummary, summarize_cell
from sernav.experiments.harness.backends import make_backend
from sernav.experiments.harness.cells import (
    Cell,
    episode_key,
    expand_cells,
    split_digest,
    with_episodes,
)
from sernav.experiments.harness.report import RunInfo, write_report
from sernav.experiments.harness.spec import Experiment, ExperimentSpec
from sernav.experiments.harness.worker import CellTask
from sernav.experiments.lock import folder_lock
from sernav.experiments.selection import Pick, check_targets, select_episodes
from sernav.experiments.store import ResultsStore, ResultsWriteError, write_text_atomic
from sernav.sim.dataset import ObjectNavDataset
from sernav.sim.factory import resolve_dataset

ProgressFn = Callable[[int, int], None]
STORE_FILE = "results.jsonl"
CELLS_FILE = "cells.json"


@dataclass(frozen=True)
class ExperimentOutcome:
    spec: ExperimentSpec
    report_dir: Path
    summaries: list[CellSummary]
    new_episodes: int
    wall_seconds: float
    files: dict[str, Path]


@dataclass(frozen=True)
class _Split:
    split_file: Path
    episode_ids: tuple[str, ...]
    scene_ids: tuple[str, ...]
    #: Each episode's goal category (``targets`` selects on it).
    categories: tuple[str, ...]
    digest: str


def run_experiment(
    experiment: Experiment,
    out_dir: Path,
    *,
    episodes: int | None = None,
    workers: int = 1,
    backend: str = "local",
    ray_address: str | None = None,
    pins: Mapping[str, object] | None = None,
    progress: ProgressFn | None = None,
    notify: Callable[[str], None] | None = None,
    report_only: bool = False,
    pick: Pick = "first",
) -> ExperimentOutcome:
    """:func:`_run_owned` with ``out_dir`` locked for this run alone."""
    with folder_lock(out_dir):
        return _run_owned(
            experiment,
            out_dir,
            episodes=episodes,
            workers=workers,
            backend=backend,
            ray_address=ray_address,
            pins=pins,
            progress=progress,
            notify=notify,
            report_only=report_only,
            pick=pick,
        )


def _run_owned(
    experiment: Experiment,
    out_dir: Path,
    *,
    episodes: int | None = None,
    workers: int = 1,
    backend: str = "local",
    ray_address: str | None = None,
    pins: Mapping[str, object] | None = None,
    progress: ProgressFn | None = None,
    notify: Callable[[str], None] | None = None,
    report_only: bool = False,
    pick: Pick = "first",
) -> ExperimentOutcome:
    """Run the episodes of ``spec`` missing from ``out_dir`` and write its report.

    ``episodes``: only N episodes of each cell's split, its first N or (``pick="spread"``)
    N spread over its houses (:mod:`sernav.experiments.selection`); ``pins``: fix axes or
    config paths in every cell (``{"split": "val-mini", "env.max_episode_steps": 100}``).
    Cells that cannot run (agent not registered yet, relation file missing) are reported
    as not run, with the reason. ``report_only``: run nothing, report what is on record.
    """
    t0 = time.perf_counter()
    spec = experiment.spec
    runner = make_backend(backend, workers, ray_address)
    cells = expand_cells(experiment, pins)
    for cell in cells:
        if cell.unavailable is not None and notify is not None:
            notify(f"{cell.id}: not run: {cell.unavailable}")
    splits = _resolve_splits([c for c in cells if c.unavailable is None])
    for cell in cells:
        if cell.unavailable is None:
            where = f"{cell.config.dataset} {cell.config.split}"
            try:
                check_targets(cell.config.targets, splits[_split_key(cell)].categories, where)
            except ValueError as exc:
                raise ConfigError(f"{cell.id}: {exc}") from exc
    cells = [
        c if c.unavailable is not None else with_episodes(c, splits[_split_key(c)].digest)
        for c in cells
    ]
    runnable = [c for c in cells if c.unavailable is None]
    picked = {
        c.id: _wanted(splits[_split_key(c)], episodes, pick, c.config.targets) for c in runnable
    }
    wanted = {cid: tuple(ep_id for _, ep_id in pairs) for cid, pairs in picked.items()}
    out_dir.mkdir(parents=True, exist_ok=True)
    record_cells(out_dir / CELLS_FILE, runnable)
    store = ResultsStore(out_dir / STORE_FILE, notify=notify)
    # Grid points that share a cell id run its episodes once.
    distinct = list({c.id: c for c in runnable}.values())
    tasks = [
        CellTask(c.id, c.config.model_dump_json(), str(splits[_split_key(c)].split_file), i)
        for c in distinct
        for i, ep_id in picked[c.id]
        if episode_key(c.id, ep_id) not in store
    ]
    total = sum(len(w) for w in wanted.values())
    if report_only:
        # Nothing runs, so no progress: the count on record is the news.
        if notify is not None:
            notify(f"report only: {total - len(tasks)} of {total} episodes on record, none run")
        tasks = []
    done = total - len(tasks)
    if progress is not None and not report_only:
        progress(done, total)
    # closing: a record that cannot be saved stops the workers at once.
    with contextlib.closing(runner.run(tasks)) as finished:
        for record in finished:
            store.append(record)
            done += 1
            if progress is not None:
                progress(done, total)
    summaries = _summaries(cells, wanted, store)
    wall = time.perf_counter() - t0
    info = RunInfo.here(backend, workers, episodes, len(tasks), wall, pick)
    report_dir = out_dir / spec.name
    files = write_report(spec, summaries, report_dir, info)
    return ExperimentOutcome(spec, report_dir, summaries, len(tasks), wall, files)


#: dataset, split, dataset seed, context strength, benchmark version: what builds one split.
SplitKey = tuple[str, str, int | None, float | None, BenchmarkVersion]


def split_file_of(data: ObjectNavDataset) -> Path:
    """The split file a loaded split was read from (what its cells' episodes hash)."""
    return data.root / data.split / f"{data.split}.json.gz"


def _split_key(cell: Cell) -> SplitKey:
    c = cell.config
    return (c.dataset, c.split, c.dataset_seed, c.context_strength, c.benchmark_version)


def _resolve_splits(cells: Sequence[Cell]) -> dict[SplitKey, _Split]:
    """Build (or find in the cache) every split the cells use, in the calling process, so
    that workers only load finished files."""
    out: dict[SplitKey, _Split] = {}
    for cell in cells:
        key = _split_key(cell)
        if key in out:
            continue
        data = resolve_dataset(
            key[0],
            key[1],
            seed=key[2],
            check=True,
            context_strength=key[3],
            benchmark_version=key[4],
        )
        split_file = split_file_of(data)
        categories = tuple(e.object_category for e in data.episodes)
        ids = tuple(e.episode_id for e in data.episodes)
        scenes = tuple(e.scene_id for e in data.episodes)
        out[key] = _Split(split_file, ids, scenes, categories, split_digest(split_file))
    return out


def _wanted(
    split: _Split, episodes: int | None, pick: Pick, targets: tuple[str, ...] | None
) -> tuple[tuple[int, str], ...]:
    """``(index in the split, episode id)`` of the episodes a cell runs."""
    chosen = select_episodes(split.scene_ids, split.categories, episodes, pick, targets)
    return tuple((i, split.episode_ids[i]) for i in chosen)


def record_cells(path: Path, cells: Sequence[Cell]) -> None:
    """Add ``cells`` (identity and axis values) to the folder's ``cells.json``; a setup
    problem (ConfigError) if it cannot be written."""
    known: dict[str, object] = {}
    if path.exists():
        try:
            known = json.loads(path.read_text(encoding="utf-8"))
        except ValueError:  # not JSON, not UTF-8: labels only, rebuilt from the cells run
            known = {}
    for cell in cells:
        known[cell.id] = {"identity": cell.identity, "axes": cell.axes}
    try:
        write_text_atomic(path, json.dumps(known, indent=2, sort_keys=True))
    except ResultsWriteError as exc:  # before any episode: a setup problem (exit 2)
        raise ConfigError(str(exc)) from exc


def _summaries(
    cells: Sequence[Cell], wanted: Mapping[str, tuple[str, ...]], store: ResultsStore
) -> list[CellSummary]:
    by_cell: dict[str, list[EpisodeRecord]] = {}
    for record in store.records():
        by_cell.setdefault(record.cell or "", []).append(record)
    out: list[CellSummary] = []
    for cell in cells:
        ids = wanted.get(cell.id, ())
        keys = {episode_key(cell.id, e) for e in ids}
        records = [r for r in by_cell.get(cell.id, []) if r.key in keys]
        out.append(summarize_cell(cell, records, len(ids)))
    return out
