"""Running experiments end to end on a tiny dataset: every config, resume, workers."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
from tests.experiments.harness_fixtures import TINY_PINS, comparable, small_experiment

from sernav.episode.records import EpisodeRecord
from sernav.errors import EpisodeError
from sernav.experiments.harness.backends import LocalBackend
from sernav.experiments.harness.run import STORE_FILE, run_experiment
from sernav.experiments.harness.spec import Experiment
from sernav.experiments.harness.worker import CellTask
from sernav.experiments.store import ResultsStore

CONFIGS = Path(__file__).resolve().parents[2] / "configs"
NAMES = (
    "table1_main",
    "table2_ablation",
    "table3_detectors",
    "table4_efficiency",
    "table5_relations",
    "fig_sensitivity",
    "robustness_noise",
)

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def shared_out(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One results folder for all configs, as a user running every table would have."""
    return tmp_path_factory.mktemp("experiments")


@pytest.mark.parametrize("name", NAMES)
def test_config_runs_tiny(shared_out: Path, name: str) -> None:
    exp = Experiment.load(CONFIGS / f"{name}.yaml")
    notes: list[str] = []
    outcome = run_experiment(
        exp, shared_out, episodes=1, workers=2, pins=TINY_PINS, notify=notes.append
    )
    ran = [s for s in outcome.summaries if s.cell.unavailable is None]
    assert ran, "every config has cells the frontier agent can run"
    for s in ran:
        assert s.n == s.wanted == 1
        assert s.errors == 0, s.records[0].error
        assert s.records[0].agent == "frontier"
    for s in outcome.summaries:
        if s.cell.unavailable is not None:
            assert any(s.cell.id in note and "not run" in note for note in notes)
    report = (outcome.report_dir / "report.md").read_text()
    assert "## Results" in report and "## Failure taxonomy" in report
    for plot in exp.spec.plots:
        assert (outcome.report_dir / "plots" / f"{plot.name}.png").exists(), plot.name
    assert json.loads((outcome.report_dir / "summary.json").read_text())["experiment"] == name


def test_shared_cells_run_once(shared_out: Path) -> None:
    """Table 4's frontier cell is Table 1's: rerunning it adds nothing to the store."""
    before = ResultsStore(shared_out / STORE_FILE).keys()
    exp = Experiment.load(CONFIGS / "table4_efficiency.yaml")
    outcome = run_experiment(exp, shared_out, episodes=1, pins=TINY_PINS)
    assert outcome.new_episodes == 0
    assert ResultsStore(shared_out / STORE_FILE).keys() == before
    lines = (shared_out / STORE_FILE).read_text().splitlines()
    assert len(lines) == len(before)  # no key written twice


class SimulatedInterruptError(Exception):
    pass


@pytest.fixture(scope="module")
def pooled_run(tmp_path_factory: pytest.TempPathFactory) -> dict[str, dict[str, Any]]:
    """The small grid, 2 episodes per cell, on a 2-process pool."""
    folder = tmp_path_factory.mktemp("pooled")
    run_experiment(small_experiment(folder), folder / "out", episodes=2, workers=2)
    return comparable(ResultsStore(folder / "out" / STORE_FILE).records())


def test_interrupted_experiment_resumes_without_repeating(
    tmp_path: Path, pooled_run: dict[str, dict[str, Any]]
) -> None:
    exp = small_experiment(tmp_path)
    out = tmp_path / "out"
    calls: list[int] = []

    def stop_after_two(done: int, total: int) -> None:
        calls.append(done)
        if done == 2:
            raise SimulatedInterruptError

    with pytest.raises(SimulatedInterruptError):
        run_experiment(exp, out, episodes=2, progress=stop_after_two)
    first = ResultsStore(out / STORE_FILE).records()
    assert len(first) == 2
    first_lines = (out / STORE_FILE).read_text().splitlines()

    notices: list[str] = []
    progressed: list[int] = []
    partial = run_experiment(
        exp,
        out,
        episodes=2,
        report_only=True,
        notify=notices.append,
        progress=lambda done, total: progressed.append(done),
    )
    assert partial.new_episodes == 0 and sum(s.n for s in partial.summaries) == 2
    assert progressed == []  # nothing runs, so no "0 of 4 to run (4 on record)"
    assert "report only: 2 of 4 episodes on record, none run" in notices
    report = (partial.report_dir / "report.md").read_text()
    assert "incomplete (2 to go)" in report
    assert "1 of 2 cells have results (2 episodes; asked for first 2 episodes" in report

    outcome = run_experiment(exp, out, episodes=2)
    assert outcome.new_episodes == 2  # only the two missing episodes ran
    lines = (out / STORE_FILE).read_text().splitlines()
    assert len(lines) == 4 and lines[:2] == first_lines  # earlier episodes untouched
    store = ResultsStore(out / STORE_FILE)
    # one process resumed == two processes in one go
    assert comparable(store.records()) == pooled_run

    again = run_experiment(exp, out, episodes=2)
    assert again.new_episodes == 0

    short = run_experiment(exp, out, episodes=3, report_only=True)
    header = (short.report_dir / "report.md").read_text().splitlines()[2]
    assert header.startswith(
        "2 of 2 cells have results (4 episodes; asked for first 3 episodes of each cell's "
        "split; 2 of these cells incomplete)."
    )
    more = run_experiment(exp, out, episodes=3)  # asking for more extends the cells
    assert more.new_episodes == 2
    assert all(s.n == 3 for s in more.summaries)


def test_a_worker_without_the_split_file_builds_the_dataset_itself(tmp_path: Path) -> None:
    """As on another node of a Ray cluster: same record from the worker's own cache build."""
    from sernav.experiments.harness.cells import expand_cells
    from sernav.experiments.harness.worker import CellTask, CellWorker
    from sernav.sim.factory import resolve_dataset

    cell = expand_cells(small_experiment(tmp_path))[0]
    data = resolve_dataset("hm3d-like", "val-mini")
    here = str(data.root / data.split / f"{data.split}.json.gz")
    elsewhere = str(tmp_path / "not-on-this-node" / "val-mini.json.gz")
    local, remote = CellWorker(), CellWorker()
    try:
        a = local.run(CellTask(cell.id, cell.config.model_dump_json(), here, 0))
        b = remote.run(CellTask(cell.id, cell.config.model_dump_json(), elsewhere, 0))
    finally:
        local.close()
        remote.close()
    assert comparable([a]) == comparable([b])


def crash_first_time(task: CellTask) -> EpisodeRecord:
    """A pool target whose process dies abruptly the first time it sees episode 1."""
    import os

    marker = Path(task.split_file).with_name(f"crashed-{task.index}")
    if task.index == 1 and not marker.exists():
        marker.write_text("")
        os._exit(1)
    return EpisodeRecord(
        key=f"{task.cell_id}/{task.index}",
        episode_index=task.index,
        episode_id=str(task.index),
        scene_id="scene",
        object_category="sofa",
        agent="frontier",
        variant="full",
        metrics={"success": 0.0},
        steps=0,
        failure_reason="timeout_exploring",
        cell=task.cell_id,
    )


def test_a_dead_worker_process_is_replaced(tmp_path: Path) -> None:
    tasks = [CellTask("cell", "{}", str(tmp_path / "split.json.gz"), i) for i in range(4)]
    backend = LocalBackend(workers=2, target=crash_first_time)
    records = list(backend.run(tasks))
    assert sorted(r.episode_index for r in records) == [0, 1, 2, 3]  # each once
    assert (tmp_path / "crashed-1").exists()


def test_a_worker_that_keeps_dying_is_a_one_line_error(tmp_path: Path) -> None:
    tasks = [CellTask("cell", "{}", str(tmp_path / "split.json.gz"), i) for i in range(3)]
    backend = LocalBackend(workers=2, restarts=0, target=crash_first_time)
    with pytest.raises(EpisodeError, match=r"died 1 time\(s\)") as err:
        list(backend.run(tasks))
    assert "\n" not in str(err.value)


def _one_cell_experiment(folder: Path, base_extra: str) -> Experiment:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "chosen.yaml"
    path.write_text(
        "name: chosen\ntitle: Chosen goals\nbase:\n  dataset: hm3d-like\n  split: val-mini\n"
        "  agent: {name: frontier}\n  env: {max_episode_steps: 24}\n"
        f"{base_extra}grids: [{{noise_scale: [0.0]}}]\n"
        "table: {rows: [agent], columns: [noise_scale], metrics: [success]}\n"
    )
    return Experiment.load(path)


def test_targets_in_an_experiment_run_only_their_episodes(tmp_path: Path) -> None:
    from sernav.sim.factory import resolve_dataset

    data = resolve_dataset("hm3d-like", "val-mini")
    toilets = [e.episode_id for e in data.episodes if e.object_category == "toilet"]
    assert 2 <= len(toilets) < len(data.episodes)
    exp = _one_cell_experiment(tmp_path, "  targets: [toilet]\n")
    out = run_experiment(exp, tmp_path / "out", episodes=2, pick="first")
    (summary,) = out.summaries
    assert [r.object_category for r in summary.records] == ["toilet", "toilet"]
    assert sorted(r.episode_id for r in summary.records) == sorted(toilets[:2])


def test_an_experiment_target_no_episode_has_is_a_one_line_error(tmp_path: Path) -> None:
    from sernav.errors import ConfigError

    exp = _one_cell_experiment(tmp_path, "  targets: [bathtub]\n")
    with pytest.raises(ConfigError, match="targets: 'bathtub' is no episode's goal in hm3d-like"):
        run_experiment(exp, tmp_path / "out", episodes=1)
