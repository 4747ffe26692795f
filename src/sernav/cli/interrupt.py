"""How a run of episodes stops early: on Ctrl-C or SIGTERM, and when a record cannot be saved.

SIGTERM (``kill``, a job scheduler, ``timeout``) is handled as Ctrl-C: the run stops its
workers, keeps every saved record and says how to resume, then exits 143 (130 for Ctrl-C),
instead of dying mid-way with no word and the pool's semaphores left behind. A record that
cannot be saved (disk full, read-only file, size limit) stops the run with exit status 1,
naming the file and the error, and how to resume once it is fixed.
"""

from __future__ import annotations

import contextlib
import signal
from collections.abc import Iterator
from types import FrameType, TracebackType
from typing import NoReturn

import typer
from rich.markup import escape

from sernav.cli.options import console, fail
from sernav.errors import SernavError
from sernav.experiments.store import ResultsWriteError

#: Exit status after SIGTERM (128 + 15), as a shell reports a process ended by it.
EXIT_TERMINATED = 143
#: Exit status after Ctrl-C (128 + 2).
EXIT_INTERRUPTED = 130


class StopSignals:
    """While active, SIGTERM raises KeyboardInterrupt like Ctrl-C; :attr:`exit_code` says
    which of the two stopped the run."""

    def __init__(self) -> None:
        self.terminated = False
        self._previous: object = None

    def _on_term(self, signum: int, frame: FrameType | None) -> None:
        self.terminated = True
        raise KeyboardInterrupt

    def __enter__(self) -> StopSignals:
        self._previous = signal.signal(signal.SIGTERM, self._on_term)
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        previous = self._previous
        if callable(previous) or previous in (signal.SIG_DFL, signal.SIG_IGN):
            signal.signal(signal.SIGTERM, previous)  # type: ignore[arg-type]

    @property
    def exit_code(self) -> int:
        return EXIT_TERMINATED if self.terminated else EXIT_INTERRUPTED


def write_failed(message: str, saved: str) -> NoReturn:
    """``error: <message>; <saved>; fix that ... to resume`` on one line, exit status 1."""
    console.print(
        f"[red]error:[/red] {escape(message)}; {escape(saved)}; fix that (free disk space, "
        "make the file writable) and run the same command again to resume",
        highlight=False,
    )
    raise typer.Exit(code=1)


@contextlib.contextmanager
def command_outcome(interrupted: str, saved: str | None = None) -> Iterator[None]:
    """The one ending of a command's body, so that every command ends alike.

    A :class:`~sernav.errors.SernavError` is one ``error:`` line and exit status 2; Ctrl-C
    or SIGTERM prints ``interrupted`` (the line the command gives, e.g. how to resume) and
    exits 130 or 143, after the body's own clean-up (a run's worker pool is shut down on
    the way out). With ``saved`` (what a results store keeps), a record that cannot be
    written ends as :func:`write_failed` does, with status 1.
    """
    stop = StopSignals()
    try:
        with stop:
            yield
    except ResultsWriteError as exc:
        if saved is None:
            fail(exc)
        write_failed(str(exc), saved)
    except SernavError as exc:
        fail(exc)
    except KeyboardInterrupt:
        console.print(escape(interrupted), highlight=False)
        raise typer.Exit(code=stop.exit_code) from None
