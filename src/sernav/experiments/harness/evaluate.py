"""``sernav eval``: evaluates an agent over a split, in parallel, resumably.

:func:`evaluate` (``sernav eval``) runs a one-cell experiment on the harness's local
backend (:mod:`sernav.experiments.harness.backends`), so eval and ``sernav experiment``
share one executor; each episode runs in an
:class:`~sernav.experiments.harness.runner.EpisodeRunner`.

Results: ``DIR/run.json`` (the run's identity), ``DIR/episodes.jsonl`` (one line per
episode, see :mod:`sernav.experiments.store`), ``DIR/summary.json``. Rerunning on the same
``DIR`` resumes: finished episodes are skipped, errored ones run again. Before any episode
starts, the whole setup is checked (:mod:`sernav.experiments.preflight`), so a setup
problem is one error, not a run of failed episodes. Every random choice is seeded from
``(config.seed, episode_id)``, so results are identical for any number of workers.
"""

from __future__ import annotations

import contextlib
import dataclasses
import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from sernav.episode.records import EpisodeRecord
from sernav.errors import ConfigError
from sernav.experiments.config import EvalConfig
from sernav.experiments.folder import check_records, run_digest
from sernav.experiments.goals import apply_goal, prepare_goal_phrases
from sernav.experiments.harness.backends import LocalBackend
from sernav.experiments.harness.outputs import check_outputs
from sernav.experiments.harness.worker import CellTask
from sernav.experiments.lock import folder_lock
from sernav.experiments.preflight import (
    RUN_FILE,
    check_identity,
    check_setup,
    check_writable,
    write_run_file,
)
from sernav.experiments.selection import check_targets, select_episodes
from sernav.experiments.store import ResultsStore, write_text_atomic
from sernav.experiments.summary import RunSummary, summarize
from sernav.sim.dataset import ObjectNavDataset
from sernav.sim.factory import resolve_dataset

if TYPE_CHECKING:
    from sernav.experiments.harness.steps import StepBoard

ProgressFn = Callable[[int, int], None]


@dataclass(frozen=True)
class EvalResult:
    summary: RunSummary
    out_dir: Path
    new_episodes: int
    #: The episodes of the run that errored, in split order (a rerun runs them again).
    errors: tuple[EpisodeRecord, ...] = ()


def prepare_run(
    config: EvalConfig,
    out_dir: Path,
    progress: ProgressFn | None = None,
    notify: Callable[[str], None] | None = None,
) -> ObjectNavDataset:
    """Check everything a run needs before any episode starts, then claim ``out_dir``.

    Checks that ``out_dir`` can be written and holds no other run's results, builds or finds
    the dataset and reads every house file, and builds the perception and one agent; any
    problem is a one-line ConfigError and nothing is created. Then writes ``run.json``.
    """
    out_dir = Path(out_dir)
    identity = config.run_identity()
    check_writable(out_dir)
    if config.save_viz or config.video:
        check_writable(out_dir / "viz")
    if config.record.enabled:
        check_writable(out_dir / "recordings")
    had_run_file = (out_dir / RUN_FILE).is_file()
    check_identity(out_dir, identity)
    check_records(out_dir, identity, config.agent.name, config.agent.variant, had_run_file, notify)
    data = resolve_dataset(
        config.dataset,
        config.split,
        seed=config.dataset_seed,
        context_strength=config.context_strength,
        progress=progress,
        check=True,
        benchmark_version=config.benchmark_version,
    )
    if config.goal is not None:
        data = apply_goal(data, config.goal, f"{config.dataset} {config.split}")
    categories = [e.object_category for e in data.episodes]
    try:
        check_targets(config.targets, categories, f"{config.dataset} {config.split}")
    except ValueError as exc:
        raise ConfigError(str(exc)) from exc
    prepare_goal_phrases(data, config.agent.name)
    check_setup(config, data.vocabulary)
    check_outputs(config)
    scenes = [e.scene_id for e in data.episodes]
    available = len(select_episodes(scenes, categories, None, "first", config.targets))
    if config.episodes is not None and config.episodes > available and notify:
        of = "" if config.targets is None else f" of {', '.join(config.targets)}"
        notify(
            f"{config.dataset} {config.split} has {available} episodes{of}, fewer than "
            f"the {config.episodes} asked for: running all {available}"
        )
    write_run_file(out_dir, identity, data.root / data.split / f"{data.split}.json.gz")
    return data


def evaluate(
    config: EvalConfig,
    out_dir: Path,
    progress: ProgressFn | None = None,
    notify: Callable[[str], None] | None = None,
    dataset_progress: ProgressFn | None = None,
    steps: StepBoard | None = None,
) -> EvalResult:
    """:func:`_evaluate_owned` with ``out_dir`` locked for this run alone
    (:mod:`sernav.experiments.lock`): a second run on the folder fails at once."""
    check_writable(Path(out_dir))
    with folder_lock(Path(out_dir)):
        return _evaluate_owned(config, out_dir, progress, notify, dataset_progress, steps)


def _evaluate_owned(
    config: EvalConfig,
    out_dir: Path,
    progress: ProgressFn | None = None,
    notify: Callable[[str], None] | None = None,
    dataset_progress: ProgressFn | None = None,
    steps: StepBoard | None = None,
) -> EvalResult:
    """Evaluate ``config`` into ``out_dir`` (resuming what is there) and summarise.

    A one-cell experiment: the episodes of ``out_dir/episodes.jsonl`` that are not done
    (missing, errored or malformed there) run on the harness's local backend
    (``config.workers`` processes), keyed by episode id. ``progress(done, total)`` is called
    once before the first episode (``done``: those already on record) and after each one;
    ``steps``, if given, is kept up to date with the running episodes' steps.
    """
    out_dir = Path(out_dir)
    data = prepare_run(config, out_dir, dataset_progress, notify)
    split_file = data.root / data.split / f"{data.split}.json.gz"
    chosen = select_episodes(
        [e.scene_id for e in data.episodes],
        [e.object_category for e in data.episodes],
        config.episodes,
        config.pick,
        config.targets,
    )
    count = len(chosen)
    store = ResultsStore(out_dir / "episodes.jsonl", notify=notify)
    pending = [i for i in chosen if data.episodes[i].episode_id not in store]
    viz_dir = out_dir / "viz" if config.save_viz or config.video else None
    record_dir = out_dir / "recordings" if config.record.enabled else None
    done = count - len(pending)
    if progress is not None:
        progress(done, count)
    config_json = config.model_dump_json()
    tasks = [
        CellTask(
            cell_id=None,
            config_json=config_json,
            split_file=str(split_file),
            index=i,
            viz_dir=None if viz_dir is None else str(viz_dir),
            record_dir=None if record_dir is None else str(record_dir),
        )
        for i in pending
    ]
    backend = LocalBackend(config.workers, notify=notify, steps=steps)
    run_id = run_digest(config.run_identity())
    # closing: a record that cannot be saved stops the workers at once.
    with contextlib.closing(backend.run(tasks)) as finished:
        for record in finished:
            store.append(dataclasses.replace(record, run=run_id))
            done += 1
            if progress is not None:
                progress(done, count)
    order = {data.episodes[i].episode_id: i for i in chosen}
    records = sorted((r for r in store.records() if r.key in order), key=lambda r: order[r.key])
    summary = summarize(records, config.versions())
    write_text_atomic(out_dir / "summary.json", json.dumps(summary, indent=2, sort_keys=True))
    errors = tuple(r for r in records if not r.ok)
    return EvalResult(summary=summary, out_dir=out_dir, new_episodes=len(pending), errors=errors)
