"""Resumable results store: one JSON line per episode, appended atomically.

Each record is written with a single ``write`` of one complete line on a file opened for
appending, then flushed to disk, so a run killed at any moment leaves every finished
episode on disk and at most one torn trailing line, which :class:`ResultsStore` drops when
it opens the file for writing (a complete last record that only lacks its newline is kept
and given one). A record is identified by its ``key``. A write that fails (disk full,
read-only file, file size limit) is undone, so the file never keeps part of a line, and
raises :class:`ResultsWriteError` naming the file and the error.

Opened ``read_only`` (``sernav report``), the store never changes the file: it skips what
it cannot read and says so through ``notify``.

An episode is *done* when the store holds a finished record for its key (one without an
error): only done episodes are skipped by a resumed run. An errored record is kept (its
error and traceback are there to read) until the episode runs again, when the new line
replaces it. A line that does not hold a valid
:class:`~sernav.episode.records.EpisodeRecord` (edited by hand, written by another
program) is reported with its line number and its episode runs again.
"""

from __future__ import annotations

import contextlib
import errno
import json
import os
from collections.abc import Callable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any, Generic, Protocol, TypeVar

from sernav.episode.records import EpisodeRecord
from sernav.errors import SernavError


class ResultsWriteError(SernavError):
    """A results file could not be written; what was written before is kept (exit 1)."""


def _reason(exc: OSError) -> str:
    return exc.strerror or str(exc) or type(exc).__name__


def write_text_atomic(path: Path, text: str, *, parents: bool = False) -> None:
    """Write ``path`` whole or not at all (through ``path.tmp``, removed on failure);
    ``parents``: create its folder first. Any failure is a :class:`ResultsWriteError`."""
    tmp = path.with_name(path.name + ".tmp")
    try:
        if parents:
            path.parent.mkdir(parents=True, exist_ok=True)
        tmp.write_text(text, encoding="utf-8")
        tmp.replace(path)
    except OSError as exc:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise ResultsWriteError(f"{path}: cannot write it ({_reason(exc)})") from exc


class StoreRecord(Protocol):
    """What a :class:`JsonlStore` holds: a keyed record that says whether it is finished
    and writes itself as a JSON object."""

    @property
    def key(self) -> str: ...

    @property
    def ok(self) -> bool: ...

    def to_json(self) -> dict[str, Any]: ...


R = TypeVar("R", bound=StoreRecord)


class JsonlStore(Generic[R]):
    """Append-only JSONL store of records keyed by ``record.key``; ``parse`` reads one
    record from its JSON object (ValueError saying what is wrong).

    ``notify`` receives one line per problem found on opening (a malformed line, a torn
    last line); they are also kept in :attr:`problems`. ``read_only``: never write the
    file (nor create its folder); :meth:`append` is refused.
    """

    def __init__(
        self,
        path: Path,
        parse: Callable[[Mapping[str, Any]], R],
        notify: Callable[[str], None] | None = None,
        *,
        read_only: bool = False,
    ) -> None:
        self.path = Path(path)
        self.problems: list[str] = []
        self._from_json = parse
        self._notify = notify
        self.read_only = read_only
        if not read_only:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._repair_tail()
        self._records: dict[str, R] = {}
        for rec in self._read():
            previous = self._records.get(rec.key)
            if previous is not None and previous.ok and not rec.ok:
                continue  # a finished episode is never replaced by an error
            self._records[rec.key] = rec

    def _problem(self, message: str) -> None:
        self.problems.append(message)
        if self._notify is not None:
            self._notify(message)

    def _repair_tail(self) -> None:
        """Drop a torn last line left by a run killed in the middle of a write."""
        if not self.path.exists():
            return
        data = self.path.read_bytes()
        if data and not data.endswith(b"\n"):
            cut = data.rfind(b"\n") + 1
            if self._complete(data[cut:]):
                # A whole record whose newline was not written: keep it, end its line.
                with self.path.open("ab") as f:
                    f.write(b"\n")
                return
            with self.path.open("r+b") as f:
                f.truncate(cut)
            line = data[:cut].count(b"\n") + 1
            self._problem(
                f"{self.path} line {line}: dropped an incomplete last line (a run was "
                "stopped while writing it); its episode runs again"
            )

    def _read(self) -> Iterator[R]:
        if not self.path.exists():
            return
        again = "skipped" if self.read_only else "its episode runs again"
        with self.path.open("r", encoding="utf-8", errors="replace") as f:
            for number, line in enumerate(f, start=1):
                torn = not line.endswith("\n")
                line = line.strip()
                if not line:
                    continue
                try:
                    yield self._parse(line)
                except ValueError as exc:
                    if torn and self.read_only:
                        self._problem(
                            f"{self.path} line {number}: an incomplete last line (a run was "
                            "stopped while writing it, or is writing it now); skipped"
                        )
                        continue
                    self._problem(f"{self.path} line {number}: {exc}; {again}")

    def __contains__(self, key: str) -> bool:
        """Whether the episode ``key`` is done: it has a finished (not errored) record."""
        record = self._records.get(key)
        return record is not None and record.ok

    def __len__(self) -> int:
        return len(self._records)

    def keys(self) -> set[str]:
        """Keys of every record held, finished or errored."""
        return set(self._records)

    def get(self, key: str) -> R | None:
        return self._records.get(key)

    def records(self) -> list[R]:
        """The latest record of every key, finished or errored."""
        return list(self._records.values())

    def append(self, record: R) -> None:
        """Add ``record`` as one line, on disk before this returns; ResultsWriteError (the
        file as it was) if it cannot be written."""
        if self.read_only:
            raise ValueError(f"{self.path}: opened read-only")
        key = record.key
        line = (json.dumps(record.to_json(), sort_keys=True, allow_nan=False) + "\n").encode(
            "utf-8"
        )
        try:
            fd = os.open(self.path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
        except OSError as exc:
            raise self._write_error(key, exc) from exc
        try:
            start = os.fstat(fd).st_size
            try:
                view = memoryview(line)
                while view:
                    written = os.write(fd, view)
                    if written <= 0:
                        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
                    view = view[written:]
                os.fsync(fd)
            except OSError as exc:
                # Undo a part-written line (a full disk or a size limit stops a write
                # midway): the file keeps exactly the records written before.
                with contextlib.suppress(OSError):
                    os.ftruncate(fd, start)
                raise self._write_error(key, exc) from exc
        finally:
            os.close(fd)
        self._records[key] = record

    def _write_error(self, key: str, exc: OSError) -> ResultsWriteError:
        return ResultsWriteError(
            f"{self.path}: cannot save the record of episode {key} ({_reason(exc)})"
        )

    def _complete(self, tail: bytes) -> bool:
        """Whether ``tail`` (a last line without its newline) is a whole, valid record."""
        try:
            self._parse(tail.decode("utf-8"))
        except (UnicodeDecodeError, ValueError):
            return False
        return True

    def _parse(self, line: str) -> R:
        """One line of the store; ValueError saying what is wrong with it."""
        try:
            data = json.loads(line)
        except json.JSONDecodeError as exc:
            raise ValueError(f"not a JSON record ({exc.msg})") from None
        if not isinstance(data, dict):
            raise ValueError("not a JSON object")
        try:
            return self._from_json(data)
        except ValueError as exc:
            key = data.get("key")
            which = f"record {key!r}" if isinstance(key, str) else "record"
            raise ValueError(f"malformed {which}: {exc}") from None


class ResultsStore(JsonlStore[EpisodeRecord]):
    """The store of episode records (``episodes.jsonl``, the harness's ``results.jsonl``)."""

    def __init__(
        self,
        path: Path,
        notify: Callable[[str], None] | None = None,
        *,
        read_only: bool = False,
    ) -> None:
        super().__init__(path, EpisodeRecord.from_json, notify, read_only=read_only)


def run_missing(
    indices: Sequence[int],
    key: Callable[[int], str],
    kept: JsonlStore[R] | None,
    run: Callable[[int], R],
    progress: Callable[[int], None] | None = None,
) -> list[R]:
    """The record of every index, in order: from ``kept`` where it holds one (``key``:
    the index's store key), else made by ``run`` and appended to ``kept`` at once, so that
    a run stopped at any point keeps what it made; ``progress(done)`` before each run."""
    done: dict[int, R] = {}
    if kept is not None:
        for index in indices:
            record = kept.get(key(index))
            if record is not None:
                done[index] = record
    for index in indices:
        if index in done:
            continue
        if progress is not None:
            progress(len(done))
        record = run(index)
        if kept is not None:
            kept.append(record)
        done[index] = record
    return [done[index] for index in indices]
