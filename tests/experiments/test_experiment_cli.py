"""``sernav experiment`` on the command line: several configs in one command, one store."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from tests.experiments.harness_fixtures import SMALL
from typer.testing import CliRunner

from sernav.cli import app
from sernav.experiments.harness.run import STORE_FILE


def _config(folder: Path, name: str, text: str = SMALL) -> Path:
    path = folder / f"{name}.yaml"
    path.write_text(text.replace("name: small", f"name: {name}"))
    return path


@pytest.mark.slow
def test_several_configs_share_one_store_and_each_gets_a_report(tmp_path: Path) -> None:
    first = _config(tmp_path, "first")
    second = _config(tmp_path, "second")  # the same two cells under another name
    out = tmp_path / "results"
    result = CliRunner().invoke(
        app, ["experiment", str(first), str(second), "--out", str(out), "--episodes", "1"]
    )
    assert result.exit_code == 0, result.output
    for name in ("first", "second"):
        assert (out / name / "report.md").is_file()
        cells = json.loads((out / name / "summary.json").read_text())["cells"]
        assert [c["episodes"] for c in cells] == [1, 1]
    # Two cells with one episode each; the second experiment ran nothing new.
    assert len((out / STORE_FILE).read_text().splitlines()) == 2
    assert "## Small grid" in result.stdout

    asked_more = CliRunner().invoke(
        app, ["experiment", str(first), "--out", str(out), "--episodes", "2", "--report-only"]
    )
    assert asked_more.exit_code == 0, asked_more.output
    assert "report only: 2 of 4 episodes on record, none run" in asked_more.output
    assert (
        "incomplete: noise_scale=0 (1 of 2 episodes); noise_scale=1 (1 of 2 episodes)"
        in asked_more.stdout
    )


def test_a_bad_config_anywhere_stops_the_command_before_anything_runs(tmp_path: Path) -> None:
    good = _config(tmp_path, "good")
    bad = _config(tmp_path, "bad", SMALL.replace("noise_scale:", "noise_scael:"))
    out = tmp_path / "results"
    result = CliRunner().invoke(app, ["experiment", str(good), str(bad), "--out", str(out)])
    assert result.exit_code == 2
    assert "bad.yaml" in result.output
    assert not (out / STORE_FILE).exists()


def test_the_same_experiment_twice_is_refused(tmp_path: Path) -> None:
    one = _config(tmp_path, "one")
    result = CliRunner().invoke(
        app, ["experiment", str(one), str(one), "--out", str(tmp_path / "r")]
    )
    assert result.exit_code == 2
    assert "'one' is given twice" in result.output
