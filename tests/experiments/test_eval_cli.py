"""``sernav eval`` and ``sernav bench`` from the command line: summary.json, the printed
table, the error for a folder of another run, pictures, and the per-stage timing.

Tiny runs: hm3d-like val-mini, the frontier agent with oracle perception, a 160x120 camera.
"""

from __future__ import annotations

import json
import math
import re
import shutil
from pathlib import Path
from typing import Any

import pytest
import typer
import yaml
from PIL import Image
from typer.testing import CliRunner

from sernav.cli import app
from sernav.cli.bench import bench_command
from sernav.experiments.bench import StageClock
from sernav.experiments.selection import pick_episodes
from sernav.sim.dataset import ObjectNavDataset
from sernav.sim.factory import resolve_dataset
from sernav.timing import STAGES

pytestmark = pytest.mark.slow

EPISODES = 3
SMALL_CONFIG: dict[str, Any] = {
    "dataset": "hm3d-like",
    "split": "val-mini",
    "agent": {"name": "frontier"},
    "perception": {"noise": "oracle"},
    "env": {"width": 160, "height": 120, "max_episode_steps": 150},
}
SUMMARY_FRACTIONS = ("success", "spl", "soft_spl")


def write_config(folder: Path, data: dict[str, Any]) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "eval.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    return path


def records_of(out_dir: Path) -> list[dict[str, Any]]:
    lines = (out_dir / "episodes.jsonl").read_text(encoding="utf-8").splitlines()
    return [json.loads(line) for line in lines if line.strip()]


def table_rows(text: str) -> dict[str, str]:
    """``metric -> value`` of the rich table printed by ``sernav eval``."""
    rows: dict[str, str] = {}
    for line in text.splitlines():
        cells = [c.strip() for c in re.split(r"[│┃|]", line) if c.strip()]
        if len(cells) == 2:
            rows[cells[0]] = cells[1]
    return rows


@pytest.fixture(scope="module")
def config_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_config(tmp_path_factory.mktemp("config"), SMALL_CONFIG)


@pytest.fixture(scope="module")
def finished_run(config_file: Path, tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str]:
    out = tmp_path_factory.mktemp("eval") / "run"
    args = ["eval", "--config", str(config_file), "--episodes", str(EPISODES), "--out", str(out)]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    return out, result.stdout


# --------------------------------------------------------------------- summary, table


def test_summary_holds_habitat_fractions_and_means(finished_run: tuple[Path, str]) -> None:
    out, _ = finished_run
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    records = records_of(out)
    assert len(records) == EPISODES
    assert summary["num_episodes"] == EPISODES
    metrics = [r["metrics"] for r in records]
    for key in SUMMARY_FRACTIONS:
        assert 0.0 <= summary[key] <= 1.0
        assert summary[key] == pytest.approx(sum(m[key] for m in metrics) / EPISODES)
    assert summary["distance_to_goal"] == pytest.approx(
        sum(m["distance_to_goal"] for m in metrics) / EPISODES
    )
    assert summary["steps_mean"] == pytest.approx(sum(r["steps"] for r in records) / EPISODES)
    assert summary["seconds_per_episode"] == pytest.approx(
        sum(r["seconds"] for r in records) / EPISODES
    )
    assert summary["seconds_per_episode"] > 0.0


def test_printed_table_is_in_percent(finished_run: tuple[Path, str]) -> None:
    out, stdout = finished_run
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    rows = table_rows(stdout)
    assert rows["episodes"] == str(EPISODES)
    assert rows["SR"] == f"{100 * summary['success']:.1f}"
    assert rows["SPL"] == f"{100 * summary['spl']:.1f}"
    assert rows["SoftSPL"] == f"{100 * summary['soft_spl']:.1f}"
    assert rows["DTG (m)"] == f"{summary['distance_to_goal']:.2f}"
    assert rows["steps"] == f"{summary['steps_mean']:.1f}"


def test_the_table_title_is_one_line(finished_run: tuple[Path, str]) -> None:
    _, stdout = finished_run
    assert stdout.splitlines()[0] == "frontier | hm3d-like val-mini | noise oracle x1"


def test_rerun_with_another_config_is_a_one_line_error(
    finished_run: tuple[Path, str], tmp_path: Path
) -> None:
    out, _ = finished_run
    copy = tmp_path / "run"
    shutil.copytree(out, copy)
    before = (copy / "episodes.jsonl").read_bytes()
    args = ["eval", "--agent", "frontier", "--noise", "gdino", "--out", str(copy)]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 2
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("error: ")
    assert "different run configuration" in lines[0]
    assert (copy / "episodes.jsonl").read_bytes() == before


def test_rerun_with_another_config_is_refused(
    finished_run: tuple[Path, str], tmp_path: Path
) -> None:
    out, _ = finished_run
    copy = tmp_path / "run"
    shutil.copytree(out, copy)
    before = (copy / "episodes.jsonl").read_bytes()
    result = CliRunner().invoke(app, ["eval", "--noise", "gdino", "--out", str(copy)])
    assert result.exit_code == 2
    assert "error:" in result.stderr
    assert "different run configuration" in " ".join(result.stderr.split())
    assert "Traceback" not in result.output
    assert (copy / "episodes.jsonl").read_bytes() == before


# -------------------------------------------------------------------------- pictures


@pytest.fixture(scope="module")
def short_config(tmp_path_factory: pytest.TempPathFactory) -> Path:
    data = {**SMALL_CONFIG, "env": {**SMALL_CONFIG["env"], "max_episode_steps": 30}}
    return write_config(tmp_path_factory.mktemp("short"), data)


def run_with(options: list[str], config: Path, out: Path) -> list[dict[str, Any]]:
    args = ["eval", "--config", str(config), "--episodes", "2", "--out", str(out), *options]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    return records_of(out)


def test_save_viz_writes_a_png_per_episode(short_config: Path, tmp_path: Path) -> None:
    out = tmp_path / "viz"
    records = run_with(["--save-viz"], short_config, out)
    pictures = sorted((out / "viz").iterdir())
    assert [p.name for p in pictures] == sorted(f"{r['episode_id']}.png" for r in records)
    for path in pictures:
        with Image.open(path) as im:
            assert im.format == "PNG"
            assert im.width >= 100 and im.height >= 100
            im.verify()


def test_no_save_viz_writes_no_pictures(short_config: Path, tmp_path: Path) -> None:
    out = tmp_path / "none"
    run_with(["--no-save-viz"], short_config, out)
    assert not (out / "viz").exists()


def test_video_writes_a_gif_per_episode(short_config: Path, tmp_path: Path) -> None:
    out = tmp_path / "video"
    records = run_with(["--video"], short_config, out)
    for r in records:
        assert (out / "viz" / f"{r['episode_id']}.png").is_file()
        with Image.open(out / "viz" / f"{r['episode_id']}.gif") as im:
            assert im.format == "GIF"
            # One frame per step (identical consecutive frames may be merged).
            frames = int(getattr(im, "n_frames", 1))
            assert 1 < frames <= r["steps"]


# ------------------------------------------------------------------------------ bench


def bench_app() -> typer.Typer:
    """A CLI holding only ``bench``, registered the way the main CLI registers it."""
    bench = typer.Typer()

    @bench.callback()
    def main() -> None:
        """Test CLI."""

    bench.command("bench")(bench_command)
    return bench


def test_bench_json_times_every_stage_of_the_same_episodes(
    config_file: Path, finished_run: tuple[Path, str]
) -> None:
    out, _ = finished_run
    args = ["bench", "--config", str(config_file), "--episodes", "2", "--json"]
    result = CliRunner().invoke(bench_app(), args)
    assert result.exit_code == 0, result.output
    report = json.loads(result.stdout)
    # The same episodes as `sernav eval` with this config, with the same outcome: the timing
    # proxies do not change what the agent does.
    evaluated = records_of(out)[:2]
    assert [e["episode_id"] for e in report["episodes"]] == [r["episode_id"] for r in evaluated]
    assert [e["steps"] for e in report["episodes"]] == [r["steps"] for r in evaluated]
    assert [e["spl"] for e in report["episodes"]] == [r["metrics"]["spl"] for r in evaluated]
    assert report["steps"] == sum(r["steps"] for r in evaluated)
    stages = report["stages_ms"]
    assert set(stages) == {*STAGES, "map_plan", "total"}
    # The stages of every step are timed on every step; the frontier, planning and decision
    # stages on the steps that explore or approach (not during the initial spin; how many
    # steps explore depends on the episode).
    for stage in ("render", "perception", "mapping", "objects"):
        assert stages[stage]["median_ms"] > 0.0, stage
    for stage in ("frontiers", "planning", "decision"):
        assert stages[stage]["mean_ms"] > 0.0, stage
    # Exclusive stage times add up to the whole step.
    assert sum(stages[s]["mean_ms"] for s in STAGES) == pytest.approx(
        stages["total"]["mean_ms"], rel=1e-6
    )
    assert report["setup"]["agent"] == "frontier"
    assert report["setup"]["image"] == [160, 120]


def test_bench_prints_a_table(config_file: Path) -> None:
    args = ["bench", "--config", str(config_file), "--episodes", "1"]
    result = CliRunner().invoke(bench_app(), args)
    assert result.exit_code == 0, result.output
    rows = {line.split("│")[1].strip() for line in result.stdout.splitlines() if "│" in line}
    assert set(STAGES) <= rows


def test_bench_spread_times_the_episodes_eval_would_spread_over_houses(
    config_file: Path,
) -> None:
    args = ["bench", "--config", str(config_file), "--episodes", "2", "--pick", "spread"]
    result = CliRunner().invoke(bench_app(), [*args, "--json"])
    assert result.exit_code == 0, result.output
    report = json.loads(result.stdout)
    data = resolve_dataset("hm3d-like", "val-mini")
    dataset = ObjectNavDataset.load(data.root / data.split / f"{data.split}.json.gz")
    order = pick_episodes([e.scene_id for e in dataset.episodes], 2, "spread")
    chosen = [dataset.episodes[i] for i in order]
    assert [e["episode_id"] for e in report["episodes"]] == [e.episode_id for e in chosen]
    # One episode in each of two houses (the first two of the split share a house).
    assert len({e.scene_id for e in chosen}) == 2
    assert report["setup"]["pick"] == "spread"


def test_bench_bad_option_is_an_error() -> None:
    result = CliRunner().invoke(bench_app(), ["bench", "--agent", "nope"])
    assert result.exit_code == 2
    assert "agent.name" in result.stderr


class FakeClock:
    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now


def test_stage_clock_subtracts_nested_stages() -> None:
    t = FakeClock()
    clock = StageClock(t)
    with clock.stage("other"):
        t.now += 1.0
        with clock.stage("planning"):
            t.now += 2.0
            with clock.stage("decision"):
                t.now += 4.0
        with clock.stage("planning"):
            t.now += 8.0
    with clock.stage("render"):
        t.now += 16.0
    step = clock.take_step()
    assert step == {
        **dict.fromkeys(STAGES, 0.0),
        "other": 1.0,
        "planning": 10.0,
        "decision": 4.0,
        "render": 16.0,
    }
    assert math.fsum(step.values()) == t.now
    assert clock.take_step() == dict.fromkeys(STAGES, 0.0)


def test_stage_clock_timed_wrapper_counts_calls_and_keeps_results() -> None:
    t = FakeClock()
    clock = StageClock(t)

    def work(x: int, *, y: int) -> int:
        t.now += 0.5
        return x + y

    timed = clock.timed("mapping", work)
    assert timed(1, y=2) == 3
    assert timed(3, y=4) == 7
    assert clock.take_step()["mapping"] == 1.0


def test_eval_targets_runs_only_their_episodes(config_file: Path, tmp_path: Path) -> None:
    out = tmp_path / "run"
    args = ["eval", "--config", str(config_file), "--targets", "bed, toilet", "--episodes", "2"]
    result = CliRunner().invoke(app, [*args, "--pick", "spread", "--out", str(out)])
    assert result.exit_code == 0, result.output
    categories = [r["object_category"] for r in records_of(out)]
    assert len(categories) == 2 and set(categories) <= {"bed", "toilet"}


def test_eval_with_a_target_no_episode_has_exits_2_before_any_episode(
    config_file: Path, tmp_path: Path
) -> None:
    out = tmp_path / "run"
    args = ["eval", "--config", str(config_file), "--targets", "bathtub", "--out", str(out)]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 2
    assert "targets: 'bathtub' is no episode's goal in hm3d-like val-mini" in result.output
    assert not (out / "episodes.jsonl").exists()
