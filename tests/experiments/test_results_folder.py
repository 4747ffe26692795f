"""A results folder that cannot lie (issue 33): one owner, records checked against the run
that resumes them, a dataset checked against its manifest, a store that a failed write
leaves whole, non-finite settings refused, SIGTERM handled as Ctrl-C.

Tiny runs: hm3d-like val-mini, the frontier agent with oracle perception, a 160x120 camera,
30 steps, two episodes.
"""

from __future__ import annotations

import json
import os
import resource
import shutil
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path
from typing import Any

import pytest
import yaml
from typer.testing import CliRunner, Result

from sernav.cli import app
from sernav.episode.records import EpisodeRecord
from sernav.experiments.store import ResultsStore
from sernav.sim import factory
from sernav.sim.factory import resolve_dataset

pytestmark = pytest.mark.slow

SMALL: dict[str, Any] = {
    "agent": {"name": "frontier"},
    "perception": {"noise": "oracle"},
    "env": {"width": 160, "height": 120, "max_episode_steps": 30},
}


@pytest.fixture(scope="module")
def config_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("config") / "eval.yaml"
    path.write_text(yaml.safe_dump(SMALL), encoding="utf-8")
    return path


EXPERIMENT: dict[str, Any] = {
    "name": "one",
    "title": "One cell",
    "base": {"dataset": "hm3d-like", "split": "val-mini", **SMALL},
    "grids": [{"noise_scale": [0.0]}],
    "table": {"rows": ["agent"], "columns": ["noise_scale"], "metrics": ["success"]},
}


def run_eval(config: Path, out: Path, *options: str, episodes: int = 2) -> Result:
    args = ["eval", "--config", str(config), "--episodes", str(episodes), "--out", str(out)]
    return CliRunner().invoke(app, [*args, "--no-save-viz", *options])


def eval_argv(config: Path, out: Path, *options: str, episodes: int = 2) -> list[str]:
    return [
        sys.executable,
        "-m",
        "sernav",
        "eval",
        "--config",
        str(config),
        "--episodes",
        str(episodes),
        "--no-save-viz",
        "--out",
        str(out),
        *options,
    ]


def one_error_line(result: Result, code: int, *needles: str) -> str:
    assert result.exit_code == code, result.output
    lines = [line for line in result.stderr.splitlines() if line.startswith("error:")]
    assert len(lines) == 1, result.stderr
    for needle in needles:
        assert needle in lines[0], lines[0]
    assert "Traceback" not in result.output
    return lines[0]


def lines_of(out: Path) -> list[dict[str, Any]]:
    data = (out / "episodes.jsonl").read_text(encoding="utf-8")
    assert data == "" or data.endswith("\n")
    return [json.loads(line) for line in data.splitlines() if line.strip()]


@pytest.fixture(scope="module")
def finished(config_file: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("finished") / "run"
    result = run_eval(config_file, out)
    assert result.exit_code == 0, result.output
    return out


def copy_of(run: Path, tmp_path: Path) -> Path:
    out = tmp_path / "run"
    shutil.copytree(run, out)
    return out


# ------------------------------------------- 1. records carry their run, checked on resume


def test_every_record_names_the_run_that_wrote_it(finished: Path) -> None:
    run = json.loads((finished / "run.json").read_text(encoding="utf-8"))
    records = lines_of(finished)
    assert len(records) == 2
    assert len({r["run"] for r in records}) == 1
    assert records[0]["run"].startswith("sha256:")
    assert records[0]["agent"] == run["identity"]["agent"]["name"] == "frontier"


def test_a_deleted_run_json_does_not_let_another_agent_take_the_records(
    config_file: Path, finished: Path, tmp_path: Path
) -> None:
    out = copy_of(finished, tmp_path)
    before = (out / "episodes.jsonl").read_bytes()
    (out / "run.json").unlink()
    result = run_eval(config_file, out, "--agent", "vlfm")
    one_error_line(result, 2, "holds results of a different run", "agent: frontier there, vlfm now")
    assert (out / "episodes.jsonl").read_bytes() == before
    assert not (out / "run.json").exists()


def test_a_deleted_run_json_does_not_let_other_settings_take_the_records(
    config_file: Path, finished: Path, tmp_path: Path
) -> None:
    out = copy_of(finished, tmp_path)
    (out / "run.json").unlink()
    result = run_eval(config_file, out, "--noise", "gdino")
    one_error_line(result, 2, "holds results of a different run", "run identity differs")


def test_an_edited_run_json_does_not_let_another_run_take_the_records(
    config_file: Path, finished: Path, tmp_path: Path
) -> None:
    out = copy_of(finished, tmp_path)
    # run.json rewritten to claim the noise of the run that now resumes.
    run = json.loads((out / "run.json").read_text(encoding="utf-8"))
    run["identity"]["perception"]["noise"] = "gdino"
    (out / "run.json").write_text(json.dumps(run), encoding="utf-8")
    result = run_eval(config_file, out, "--noise", "gdino")
    one_error_line(result, 2, "holds results of a different run")


def test_a_missing_run_json_is_rebuilt_when_every_record_agrees(
    config_file: Path, finished: Path, tmp_path: Path
) -> None:
    out = copy_of(finished, tmp_path)
    run_before = json.loads((out / "run.json").read_text(encoding="utf-8"))
    (out / "run.json").unlink()
    result = run_eval(config_file, out)
    assert result.exit_code == 0, result.output
    assert "run.json was missing; rebuilt it" in result.stderr
    assert "0 of 2 episodes to run" in result.stderr
    assert json.loads((out / "run.json").read_text(encoding="utf-8")) == run_before
    assert len(lines_of(out)) == 2


def test_records_without_a_run_and_no_run_json_are_refused(
    config_file: Path, finished: Path, tmp_path: Path
) -> None:
    out = copy_of(finished, tmp_path)
    (out / "run.json").unlink()
    stripped = [{k: v for k, v in r.items() if k != "run"} for r in lines_of(out)]
    (out / "episodes.jsonl").write_text(
        "".join(json.dumps(r) + "\n" for r in stripped), encoding="utf-8"
    )
    result = run_eval(config_file, out)
    one_error_line(result, 2, "run.json is missing", "do not say which run wrote them")


# ------------------------------------------------------------------ 2. one owner


def _wait_for(path: Path, proc: subprocess.Popen[str], timeout: float = 240.0) -> None:
    deadline = time.monotonic() + timeout
    while not path.exists():
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline, f"{path} never appeared"
        time.sleep(0.05)


def test_a_second_run_on_a_folder_in_use_fails_at_once_and_a_dead_owner_is_replaced(
    tmp_path: Path,
) -> None:
    # Long episodes, so the first run still owns the folder while the second one starts.
    config = tmp_path / "long.yaml"
    config.write_text(
        yaml.safe_dump({**SMALL, "env": {**SMALL["env"], "max_episode_steps": 400}}),
        encoding="utf-8",
    )
    out = tmp_path / "run"
    first = subprocess.Popen(
        eval_argv(config, out, episodes=3),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    try:
        _wait_for(out / "run.json", first)  # past its checks: it owns the folder
        t0 = time.monotonic()
        second = subprocess.run(
            eval_argv(config, out, "--agent", "vlfm", episodes=3),
            capture_output=True,
            text=True,
            timeout=120,
        )
        took = time.monotonic() - t0
        assert first.poll() is None, "the first run ended before the second one was refused"
        os.killpg(first.pid, signal.SIGKILL)
        first.wait(timeout=30)
    finally:
        if first.poll() is None:
            os.killpg(first.pid, signal.SIGKILL)
    assert second.returncode == 2, second.stderr
    errors = [line for line in second.stderr.splitlines() if line.strip()]
    assert len(errors) == 1, second.stderr
    assert errors[0].startswith("error: ")
    assert f"in use by another run (pid {first.pid})" in errors[0]
    assert took < 60.0
    run = json.loads((out / "run.json").read_text(encoding="utf-8"))
    assert run["identity"]["agent"]["name"] == "frontier"
    if (out / "episodes.jsonl").exists():
        assert all(r["agent"] == "frontier" for r in lines_of(out))
    # The killed owner's lock is taken over: the same command resumes and finishes.
    again = subprocess.run(
        eval_argv(config, out, episodes=3), capture_output=True, text=True, timeout=600
    )
    assert again.returncode == 0, again.stderr
    keys = [r["key"] for r in lines_of(out)]
    assert len(keys) == len(set(keys)) == 3
    assert not (out / ".lock").exists()


def test_the_harness_store_has_one_owner(tmp_path: Path) -> None:
    from sernav.errors import ConfigError
    from sernav.experiments.harness.run import run_experiment
    from sernav.experiments.harness.spec import Experiment

    spec = tmp_path / "exp.yaml"
    spec.write_text(
        yaml.safe_dump(EXPERIMENT, sort_keys=False),
        encoding="utf-8",
    )
    out = tmp_path / "results"
    holder = subprocess.Popen(
        [
            sys.executable,
            "-c",
            textwrap.dedent(
                f"""
                import sys, time
                from pathlib import Path
                from sernav.experiments.lock import folder_lock
                with folder_lock(Path({str(out)!r})):
                    print("held", flush=True)
                    time.sleep(120)
                """
            ),
        ],
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert holder.stdout is not None and holder.stdout.readline().strip() == "held"
        with pytest.raises(ConfigError, match=f"in use by another run \\(pid {holder.pid}\\)"):
            run_experiment(Experiment.load(spec), out, episodes=1)
        assert not (out / "cells.json").exists() and not (out / "results.jsonl").exists()
    finally:
        holder.kill()
        holder.wait()
    outcome = run_experiment(Experiment.load(spec), out, episodes=1)
    assert outcome.new_episodes == 1


# ------------------------------------------------- 3. the dataset checked against its manifest


@pytest.fixture
def private_cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A copy of the built hm3d-like val-mini in a cache folder of this test."""
    data = resolve_dataset("hm3d-like", "val-mini")
    cache = tmp_path / "cache"
    shutil.copytree(data.root, cache / "datasets" / data.root.name)
    monkeypatch.setattr(factory, "default_cache_dir", lambda: cache)
    return cache / "datasets" / data.root.name


def test_a_deleted_episode_file_stops_the_run_and_dataset_stats(
    config_file: Path, private_cache: Path, tmp_path: Path
) -> None:
    gone = private_cache / "val-mini" / "content" / "val-mini_0004.json.gz"
    gone.unlink()
    out = tmp_path / "out"
    line = one_error_line(run_eval(config_file, out), 2, str(gone), "missing")
    assert "sernav dataset build hm3d-like --split val-mini --benchmark-version 3 --force" in line
    assert not out.exists()
    stats = CliRunner().invoke(app, ["dataset", "stats", "hm3d-like"])
    one_error_line(stats, 2, str(gone))
    rebuilt = CliRunner().invoke(app, ["dataset", "build", "hm3d-like", "--force"])
    assert rebuilt.exit_code == 0, rebuilt.output
    assert (private_cache / "val-mini" / "manifest.json").is_file()
    assert run_eval(config_file, out).exit_code == 0


def test_a_file_deleted_or_changed_after_the_manifest_is_named(
    config_file: Path, private_cache: Path, tmp_path: Path
) -> None:
    assert run_eval(config_file, tmp_path / "a").exit_code == 0
    manifest = json.loads((private_cache / "val-mini" / "manifest.json").read_text("utf-8"))
    assert manifest["episodes"] == 60 and len(manifest["files"]) == 1 + 10 + 10
    content = private_cache / "val-mini" / "content"
    extra = content / "val-mini_0099.json.gz"
    shutil.copy(content / "val-mini_0001.json.gz", extra)
    one_error_line(
        run_eval(config_file, tmp_path / "b"), 2, str(extra), "not in the split's manifest"
    )
    extra.unlink()
    (content / "val-mini_0002.json.gz").unlink()
    one_error_line(run_eval(config_file, tmp_path / "c"), 2, "val-mini_0002.json.gz: missing")


def test_a_built_split_has_a_manifest_of_its_episodes(tmp_path: Path) -> None:
    result = CliRunner().invoke(
        app, ["dataset", "build", "hm3d-like", "--split", "val-mini", "--out", str(tmp_path / "d")]
    )
    assert result.exit_code == 0, result.output
    manifest = json.loads((tmp_path / "d" / "val-mini" / "manifest.json").read_text("utf-8"))
    assert manifest["episodes"] == 60
    content = tmp_path / "d" / "val-mini" / "content" / "val-mini_0003.json.gz"
    content.unlink()
    split = tmp_path / "d" / "val-mini" / "val-mini.json.gz"
    stats = CliRunner().invoke(app, ["dataset", "stats", str(split)])
    one_error_line(stats, 2, str(content), "missing")


# ------------------------------------------------- 4. a complete last record is never dropped


def test_a_complete_last_record_without_its_newline_is_kept_on_resume(
    config_file: Path, finished: Path, tmp_path: Path
) -> None:
    out = copy_of(finished, tmp_path)
    jsonl = out / "episodes.jsonl"
    jsonl.write_bytes(jsonl.read_bytes().rstrip(b"\n"))
    result = run_eval(config_file, out)
    assert result.exit_code == 0, result.output
    assert "0 of 2 episodes to run" in result.stderr
    assert len(lines_of(out)) == 2


def test_a_read_only_store_changes_nothing_and_says_what_it_skipped(tmp_path: Path) -> None:
    path = tmp_path / "episodes.jsonl"
    good = EpisodeRecord(
        key="a",
        episode_index=0,
        episode_id="a",
        scene_id="s",
        object_category="bed",
        agent="frontier",
        variant="full",
        metrics={"success": 1.0},
        steps=3,
        failure_reason="success",
    )
    line = json.dumps(good.to_json())
    data = (line + "\n" + line[:40] + "\n" + line.replace('"a"', '"b"') + "\n" + line[:30]).encode()
    path.write_bytes(data)
    notes: list[str] = []
    store = ResultsStore(path, notify=notes.append, read_only=True)
    assert path.read_bytes() == data
    assert store.keys() == {"a", "b"}
    assert len(notes) == 2 and "line 2" in notes[0] and "line 4" in notes[1]
    with pytest.raises(ValueError, match="read-only"):
        store.append(good)


# --------------------------------------------------------- 5. a failed write loses nothing


def test_a_record_that_cannot_be_written_stops_the_run_with_exit_1_and_loses_nothing(
    config_file: Path, tmp_path: Path
) -> None:
    out = tmp_path / "run"
    probe = tmp_path / "probe"
    assert run_eval(config_file, probe, episodes=1).exit_code == 0
    one_record = (probe / "episodes.jsonl").stat().st_size
    # A file size limit that run.json fits and the second record does not: the store
    # starts with blank lines (which readers skip) up to half a record below the limit.
    limit = (probe / "run.json").stat().st_size + 4 * one_record
    out.mkdir()
    (out / "episodes.jsonl").write_bytes(b"\n" * (limit - one_record - one_record // 2))

    def limited() -> None:
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

    proc = subprocess.run(
        eval_argv(config_file, out, "--workers", "1", episodes=4),
        capture_output=True,
        text=True,
        timeout=600,
        preexec_fn=limited,
    )
    assert proc.returncode == 1, proc.stderr
    errors = [line for line in proc.stderr.splitlines() if line.startswith("error:")]
    assert len(errors) == 1, proc.stderr
    jsonl = out / "episodes.jsonl"
    assert str(jsonl) in errors[0] and "File too large" in errors[0]
    assert "1 of 4 episodes are saved" in errors[0]
    assert "run the same command again to resume" in errors[0]
    assert "Traceback" not in proc.stderr
    assert jsonl.read_bytes().endswith(b"\n") and len(lines_of(out)) == 1
    assert not list(out.glob("*.tmp")) and not (out / ".lock").exists()
    again = subprocess.run(eval_argv(config_file, out, episodes=4), capture_output=True, text=True)
    assert again.returncode == 0, again.stderr
    keys = [r["key"] for r in lines_of(out)]
    assert len(keys) == len(set(keys)) == 4


# ----------------------------------------------------- 8. non-finite settings are refused


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["eval", "--noise-scale", "inf"], "field 'perception.noise_scale'"),
        (["eval", "--noise-scale", "nan"], "field 'perception.noise_scale'"),
    ],
)
def test_non_finite_options_are_one_line(tmp_path: Path, args: list[str], needle: str) -> None:
    out = tmp_path / "out"
    result = CliRunner().invoke(app, [*args, "--out", str(out)])
    one_error_line(result, 2, needle, "finite")
    assert not out.exists()


def test_an_infinity_in_a_config_is_one_line(tmp_path: Path) -> None:
    config = tmp_path / "eval.yaml"
    config.write_text(
        "agent: {name: frontier}\nperception: {noise: gdino, noise_scale: .inf}\n",
        encoding="utf-8",
    )
    out = tmp_path / "out"
    result = CliRunner().invoke(app, ["eval", "--config", str(config), "--out", str(out)])
    one_error_line(result, 2, "perception.noise_scale", "finite")
    assert not out.exists()


def test_an_infinity_pinned_in_an_experiment_is_one_line(tmp_path: Path) -> None:
    spec = tmp_path / "exp.yaml"
    spec.write_text(
        yaml.safe_dump(EXPERIMENT),
        encoding="utf-8",
    )
    out = tmp_path / "results"
    args = ["experiment", str(spec), "--out", str(out), "--set", "perception.noise_scale=.inf"]
    result = CliRunner().invoke(app, args)
    one_error_line(result, 2, "noise_scale", "finite")
    assert not (out / "results.jsonl").exists()


# ------------------------------------------------------- 10. SIGTERM, --out "", Ray missing


def test_sigterm_stops_like_ctrl_c_and_says_how_to_resume(
    config_file: Path, tmp_path: Path
) -> None:
    out = tmp_path / "run"
    proc = subprocess.Popen(
        eval_argv(config_file, out, "--workers", "2", episodes=6),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    jsonl = out / "episodes.jsonl"
    try:
        deadline = time.monotonic() + 240.0
        while not (jsonl.exists() and jsonl.read_bytes().count(b"\n") >= 1):
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < deadline
            time.sleep(0.05)
        os.kill(proc.pid, signal.SIGTERM)
        _, stderr = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode == 143, stderr
    assert f"episodes are saved in {jsonl}; run the same command again to resume" in stderr
    assert "Traceback" not in stderr and "leaked" not in stderr
    assert jsonl.read_bytes().endswith(b"\n")


def test_an_empty_out_is_refused(
    config_file: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    result = CliRunner().invoke(app, ["eval", "--config", str(config_file), "--out", ""])
    one_error_line(result, 2, "--out", "name a results folder")
    assert list(tmp_path.iterdir()) == []


def test_the_ray_backend_without_ray_is_refused_before_anything_is_written(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray fails, as where it is missing
    spec = tmp_path / "exp.yaml"
    spec.write_text(
        yaml.safe_dump(EXPERIMENT),
        encoding="utf-8",
    )
    out = tmp_path / "results"
    args = ["experiment", str(spec), "--out", str(out), "--backend", "ray"]
    result = CliRunner().invoke(app, args)
    one_error_line(result, 2, "the ray backend needs Ray")
    assert not out.exists()


# ------------------------------------------ 11. the running episodes' steps reach the display


def test_pool_workers_report_the_steps_of_their_running_episodes(tmp_path: Path) -> None:
    import threading

    from sernav.experiments.config import EvalConfig
    from sernav.experiments.harness.evaluate import evaluate
    from sernav.experiments.harness.steps import StepBoard

    config = EvalConfig.model_validate({**SMALL, "episodes": 3, "workers": 2, "save_viz": False})
    board = StepBoard(2)
    seen: list[int] = []
    running = True

    def poll() -> None:
        while running:
            seen.append(board.total())
            time.sleep(0.02)

    watcher = threading.Thread(target=poll)
    watcher.start()
    try:
        evaluate(config, tmp_path / "run", steps=board)
    finally:
        running = False
        watcher.join()
    assert 0 < max(seen) <= 2 * 30  # two episodes at most, 30 steps each
    assert board.total() == 0  # nothing runs any more
