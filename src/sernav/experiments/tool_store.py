"""The results folder of a measuring tool that runs episodes in its own process
(``kappa-precision --store``, ``activation-audit --store``): one owner at a time, its
settings checked against the run's before anything is read, one record per episode
appended whole (:class:`~sernav.experiments.store.JsonlStore`)."""

from __future__ import annotations

import contextlib
import json
from collections.abc import Callable, Iterator, Mapping
from pathlib import Path
from typing import Any

from sernav.experiments.lock import folder_lock
from sernav.experiments.preflight import RUN_FILE, check_identity
from sernav.experiments.store import JsonlStore, R, write_text_atomic


@contextlib.contextmanager
def owned_store(
    folder: Path,
    identity: dict[str, Any],
    records_file: str,
    parse: Callable[[Mapping[str, Any]], R],
    notify: Callable[[str], None] | None = None,
) -> Iterator[JsonlStore[R]]:
    """``folder``'s store of records, held for the ``with`` block: a folder that holds
    another run (another ``identity``) is refused naming the first setting that differs;
    a new one is claimed with ``run.json``."""
    with folder_lock(folder):
        check_identity(folder, identity)
        store = JsonlStore(folder / records_file, parse, notify)
        if not (folder / RUN_FILE).is_file():
            write_text_atomic(folder / RUN_FILE, json.dumps({"identity": identity}, indent=2))
        yield store
