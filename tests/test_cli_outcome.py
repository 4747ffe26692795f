"""Every command ends alike, on stderr (``sernav.cli.interrupt.command_outcome``): an error
is one line and exit 2, Ctrl-C exits 130, SIGTERM 143 (after the body's clean-up), a failed
record write exits 1 and says what is kept."""

from __future__ import annotations

import os
import signal
import time
from pathlib import Path

import pytest
import typer

from sernav.cli.interrupt import command_outcome
from sernav.errors import ConfigError
from sernav.experiments.store import ResultsWriteError, write_text_atomic


def test_an_error_is_one_line_and_exit_2(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(typer.Exit) as ended, command_outcome("interrupted"):
        raise ConfigError("--episodes must be at least 1, got 0")
    assert ended.value.exit_code == 2
    out = capsys.readouterr().err
    assert out.strip() == "error: --episodes must be at least 1, got 0"


def test_ctrl_c_exits_130_with_the_commands_line(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(typer.Exit) as ended, command_outcome("interrupted: rerun to resume"):
        raise KeyboardInterrupt
    assert ended.value.exit_code == 130
    assert capsys.readouterr().err.strip() == "interrupted: rerun to resume"


def test_sigterm_exits_143_after_the_bodys_clean_up(capsys: pytest.CaptureFixture[str]) -> None:
    cleaned = []
    previous = signal.getsignal(signal.SIGTERM)
    with pytest.raises(typer.Exit) as ended, command_outcome("interrupted"):
        try:
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(5.0)  # the handler raises long before this ends
        finally:
            cleaned.append(True)
    assert ended.value.exit_code == 143
    assert cleaned == [True]
    assert capsys.readouterr().err.strip() == "interrupted"
    assert signal.getsignal(signal.SIGTERM) == previous  # the handler is put back


def test_a_failed_write_says_what_is_kept(capsys: pytest.CaptureFixture[str]) -> None:
    with (
        pytest.raises(typer.Exit) as ended,
        command_outcome("interrupted", saved="every episode finished before is saved"),
    ):
        raise ResultsWriteError("cannot write runs/results.jsonl: No space left on device")
    assert ended.value.exit_code == 1
    out = " ".join(capsys.readouterr().err.split())
    assert out.startswith("error: cannot write runs/results.jsonl: No space left on device;")
    assert "every episode finished before is saved" in out
    assert "run the same command again to resume" in out


def test_a_failed_write_without_a_store_is_a_plain_error(
    capsys: pytest.CaptureFixture[str],
) -> None:
    with pytest.raises(typer.Exit) as ended, command_outcome("interrupted"):
        raise ResultsWriteError("cannot write x.json")
    assert ended.value.exit_code == 2
    assert capsys.readouterr().err.strip() == "error: cannot write x.json"


def test_a_report_that_cannot_be_written_is_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A report's folder that cannot be made (a file stands where it should be) is a
    one-line error through the store's writer, not a traceback; nothing is left behind."""
    blocker = tmp_path / "runs"
    blocker.write_text("not a folder")
    target = blocker / "calibration.json"
    with pytest.raises(typer.Exit) as ended, command_outcome("interrupted"):
        write_text_atomic(target, "{}\n", parents=True)
    assert ended.value.exit_code == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"error: {target}: cannot write it (")
    assert "\n" not in err
    assert blocker.read_text() == "not a folder"
