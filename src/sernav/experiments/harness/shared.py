"""A harness results folder that a measuring tool fills while it runs episodes in its own
process (``sernav kappa-precision --results DIR``).

Each episode the tool runs is kept as the record of the cell its config makes, which is
the cell that any experiment with the same settings makes (cell ids are content-addressed:
:mod:`sernav.experiments.harness.cells`). A later ``sernav experiment ... --out DIR`` finds
those episodes done and runs only the others, so a measurement that has to run the
calibration agents anyway also fills their cells of the tables. The folder is the
harness's own (``results.jsonl``, ``cells.json``), held by one process at a time like any
results folder, and a record is only ever added, never changed.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterator
from pathlib import Path

from sernav.episode.records import EpisodeRecord
from sernav.experiments.config import EvalConfig
from sernav.experiments.harness.cells import Cell, episode_key, lone_cell
from sernav.experiments.harness.run import CELLS_FILE, STORE_FILE, record_cells, split_file_of
from sernav.experiments.lock import folder_lock
from sernav.experiments.store import ResultsStore
from sernav.sim.dataset import ObjectNavDataset


class SharedResults:
    """An open harness results folder: :meth:`cell` registers a config's cell,
    :meth:`keep` adds one of its episodes unless the folder holds it already."""

    def __init__(self, folder: Path, store: ResultsStore) -> None:
        self.folder = folder
        self._store = store

    def cell(self, config: EvalConfig, data: ObjectNavDataset) -> Cell:
        """``config``'s cell on ``data`` (its loaded split), now listed in ``cells.json``."""
        cell = lone_cell(config, split_file_of(data))
        record_cells(self.folder / CELLS_FILE, [cell])
        return cell

    def holds(self, cell: Cell, episode_id: str) -> bool:
        """Whether the folder has a finished record of this episode of ``cell``."""
        return episode_key(cell.id, episode_id) in self._store

    def keep(self, cell: Cell, record: EpisodeRecord) -> None:
        """Add ``record`` (an episode of ``cell`` run by the tool) if the folder lacks it;
        an errored record is never kept (the harness runs that episode itself)."""
        if not record.ok or self.holds(cell, record.episode_id):
            return
        key = episode_key(cell.id, record.episode_id)
        self._store.append(record.in_cell(cell.id, key))


@contextlib.contextmanager
def shared_results(
    folder: Path, notify: Callable[[str], None] | None = None
) -> Iterator[SharedResults]:
    """``folder`` as a harness results folder, held by this process for the ``with``
    block (created if new)."""
    with folder_lock(folder):
        yield SharedResults(folder, ResultsStore(folder / STORE_FILE, notify=notify))
