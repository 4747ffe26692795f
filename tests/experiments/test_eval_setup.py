"""``sernav eval`` never turns a setup or I/O problem into "failed episodes".

A problem found before the run (relations, noise profile, dataset, results folder, seeds)
is one line on stderr, exit status 2, and nothing is created or changed. An episode that
errors is not done: the run prints the first error and exits 1, and the same command runs
it again. Pictures that cannot be written cost no episode its metrics. A malformed line of
``episodes.jsonl`` is reported by its number and its episode runs again. The default
results folder follows the settings, and a folder of another run names the setting that
differs.

Tiny runs: hm3d-like val-mini, the frontier agent with oracle perception, a 160x120 camera,
30 steps, two episodes, one in-process worker.
"""

from __future__ import annotations

import json
import os
import shutil
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
import yaml
from typer.testing import CliRunner, Result

from sernav.cli import app
from sernav.errors import ConfigError
from sernav.experiments.config import EvalConfig
from sernav.experiments.harness import runner as runner_module
from sernav.experiments.harness.evaluate import prepare_run
from sernav.experiments.preflight import default_out_dir
from sernav.policy.config import AgentConfig
from sernav.policy.registry import build_agent
from sernav.policy.sernav.params import SerNavAgentParams, SerNavParams
from sernav.sim import factory
from sernav.sim.factory import resolve_dataset

pytestmark = pytest.mark.slow

SMALL: dict[str, Any] = {
    "agent": {"name": "frontier"},
    "perception": {"noise": "oracle"},
    "env": {"width": 160, "height": 120, "max_episode_steps": 30},
}


# ----------------------------------------------------------------------------- helpers


@pytest.fixture(scope="module")
def config_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("config") / "eval.yaml"
    path.write_text(yaml.safe_dump(SMALL), encoding="utf-8")
    return path


def run_eval(config: Path, out: Path, *options: str) -> Result:
    args = ["eval", "--config", str(config), "--episodes", "2", "--out", str(out), *options]
    return CliRunner().invoke(app, args)


def error_lines(result: Result) -> list[str]:
    return [line for line in result.stderr.splitlines() if line.startswith("error:")]


def assert_one_line_error(result: Result, *needles: str) -> str:
    """Exit 2, stderr is exactly one ``error:`` line holding every needle, no traceback."""
    assert result.exit_code == 2, result.output
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("error: ")
    for needle in needles:
        assert needle in lines[0], lines[0]
    assert "Traceback" not in result.output
    return lines[0]


def records(out: Path) -> list[dict[str, Any]]:
    text = (out / "episodes.jsonl").read_text(encoding="utf-8")
    return [json.loads(line) for line in text.splitlines() if line.strip()]


def latest(out: Path) -> dict[str, dict[str, Any]]:
    by_key: dict[str, dict[str, Any]] = {}
    for r in records(out):
        by_key[r["key"]] = r
    return by_key


@pytest.fixture(scope="module")
def finished(config_file: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("finished") / "run"
    result = run_eval(config_file, out, "--no-save-viz")
    assert result.exit_code == 0, result.output
    assert all(r["error"] is None for r in records(out))
    return out


def copy_of(run: Path, tmp_path: Path) -> Path:
    out = tmp_path / "run"
    shutil.copytree(run, out)
    return out


# ------------------------------------------------------------- 1. setup before episodes


@pytest.mark.parametrize(
    ("make_source", "needle"),
    [
        (lambda tmp: "random:abc", "random:abc"),
        (lambda tmp: str(tmp / "missing.yaml"), "missing.yaml"),
        (lambda tmp: _write(tmp / "broken.yaml", "targets: [unclosed\n"), "invalid YAML"),
        (lambda tmp: _write(tmp / "empty.yaml", "vocabulary: hm3d\n"), "empty.yaml"),
    ],
    ids=["bad-random-seed", "missing-file", "malformed-file", "inconsistent-file"],
)
def test_a_bad_relation_source_stops_the_run_before_any_episode(
    config_file: Path, tmp_path: Path, make_source: Callable[[Path], str], needle: str
) -> None:
    out = tmp_path / "out"
    source = make_source(tmp_path)
    result = run_eval(config_file, out, "--agent", "sernav", "--relations", source)
    assert_one_line_error(result, needle)
    assert not out.exists()  # no claimed, empty folder from a failed start


def _write(path: Path, text: str) -> str:
    path.write_text(text, encoding="utf-8")
    return str(path)


def test_a_missing_noise_profile_stops_the_run(config_file: Path, tmp_path: Path) -> None:
    out = tmp_path / "out"
    result = run_eval(config_file, out, "--noise", str(tmp_path / "nope.yaml"))
    assert_one_line_error(result, "nope.yaml")
    assert not out.exists()


def test_a_relation_file_broken_after_a_first_run_changes_nothing(
    config_file: Path, tmp_path: Path
) -> None:
    from sernav.vocabulary.relations import default_relations_path

    relations = tmp_path / "relations.yaml"
    shutil.copyfile(default_relations_path("hm3d"), relations)
    out = tmp_path / "out"
    options = ["--agent", "sernav", "--relations", str(relations), "--no-save-viz"]
    assert run_eval(config_file, out, *options).exit_code == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    relations.write_text("vocabulary: hm3d\ntargets: {}\n", encoding="utf-8")
    result = run_eval(config_file, out, *options)
    assert_one_line_error(result, str(relations))
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before


@pytest.fixture
def private_cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A copy of the built hm3d-like val-mini in a cache folder of this test."""
    data = resolve_dataset("hm3d-like", "val-mini")
    cache = tmp_path / "cache"
    shutil.copytree(data.root, cache / "datasets" / data.root.name)
    monkeypatch.setattr(factory, "default_cache_dir", lambda: cache)
    return cache / "datasets" / data.root.name


def _damage(path: Path) -> None:
    """Overwrite the middle of a compressed file: a corrupted stream, not a missing file."""
    data = bytearray(path.read_bytes())
    middle = len(data) // 2
    data[middle : middle + 64] = bytes(64)
    path.write_bytes(bytes(data))


def test_a_damaged_cached_house_is_one_error_and_dataset_build_force_repairs_it(
    config_file: Path, private_cache: Path, tmp_path: Path
) -> None:
    house = private_cache / "houses" / "val-mini_0000.json.gz"
    _damage(house)
    out = tmp_path / "out"
    result = run_eval(config_file, out)
    line = assert_one_line_error(result, str(house), "damaged house file")
    assert "sernav dataset build hm3d-like --split val-mini --benchmark-version 3 --force" in line
    assert not out.exists()

    rebuilt = CliRunner().invoke(app, ["dataset", "build", "hm3d-like", "--force"])
    assert rebuilt.exit_code == 0, rebuilt.output
    again = run_eval(config_file, out)
    assert again.exit_code == 0, again.output
    assert [r["error"] for r in records(out)] == [None, None]


def test_a_damaged_cached_episode_file_is_one_error(
    config_file: Path, private_cache: Path, tmp_path: Path
) -> None:
    content = private_cache / "val-mini" / "content" / "val-mini_0003.json.gz"
    _damage(content)
    result = run_eval(config_file, tmp_path / "out")
    line = assert_one_line_error(result, str(content))
    assert "rebuild the cached dataset: sernav dataset build hm3d-like" in line


def test_a_viz_folder_that_is_a_file_stops_the_run_and_keeps_the_results(
    config_file: Path, finished: Path, tmp_path: Path
) -> None:
    out = copy_of(finished, tmp_path)
    (out / "viz").write_text("not a folder", encoding="utf-8")
    before = (out / "episodes.jsonl").read_bytes()
    result = run_eval(config_file, out, "--save-viz")
    assert_one_line_error(result, f"{out / 'viz'}: is a file, not a folder")
    assert (out / "episodes.jsonl").read_bytes() == before


def test_pictures_that_cannot_be_written_cost_no_metrics(
    config_file: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import sernav.viz.output

    def refuse(*args: object, **kwargs: object) -> list[Path]:
        raise PermissionError(13, "Permission denied", "viz/x.png")

    monkeypatch.setattr(sernav.viz.output, "save_episode_pictures", refuse)
    out = tmp_path / "out"
    result = run_eval(config_file, out, "--save-viz")
    assert result.exit_code == 0, result.output
    got = records(out)
    assert [r["error"] for r in got] == [None, None]
    assert all(r["metrics"] is not None and r["steps"] > 0 for r in got)
    warnings = [line for line in result.stderr.splitlines() if "pictures not saved" in line]
    assert len(warnings) == 2 and "its results are kept" in warnings[0]


class FailSecond:
    """``build_agent`` whose second agent raises at its first step."""

    def __init__(self) -> None:
        self.calls = 0

    def __call__(self, *args: Any) -> Any:
        self.calls += 1
        agent = build_agent(*args)
        if self.calls == 2:

            def act(observations: object) -> int:
                raise RuntimeError("boom")

            agent.act = act  # type: ignore[method-assign]
        return agent


def test_an_errored_episode_fails_the_run_and_runs_again_on_resume(
    config_file: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    out = tmp_path / "out"
    failing = FailSecond()
    monkeypatch.setattr(runner_module, "build_agent", failing)
    result = run_eval(config_file, out)
    assert result.exit_code == 1, result.output
    lines = error_lines(result)
    assert len(lines) == 1, result.stderr
    assert "1 of 2 episodes failed" in lines[0]
    assert "val-mini_0000_1: RuntimeError: boom" in lines[0]
    assert "run the same command again" in lines[0]
    first = latest(out)
    assert first["val-mini_0000_0"]["error"] is None
    assert first["val-mini_0000_1"]["error"] == "RuntimeError: boom"

    counting = FailSecond()
    counting.calls = 10  # never fails
    monkeypatch.setattr(runner_module, "build_agent", counting)
    again = run_eval(config_file, out)
    assert again.exit_code == 0, again.output
    assert counting.calls == 11  # only the errored episode ran again
    now = latest(out)
    assert now["val-mini_0000_0"] == first["val-mini_0000_0"]  # nothing lost
    assert now["val-mini_0000_1"]["error"] is None
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert summary["num_episodes"] == 2 and summary["num_errors"] == 0


# ------------------------------------------------------------------ 2. one-line errors


def test_out_that_is_a_file_is_one_line(config_file: Path, tmp_path: Path) -> None:
    target = tmp_path / "results.txt"
    target.write_text("x", encoding="utf-8")
    assert_one_line_error(run_eval(config_file, target), f"{target}: is a file, not a folder")
    under = target / "run"
    assert_one_line_error(run_eval(config_file, under), f"{target} is a file")
    assert target.read_text(encoding="utf-8") == "x"


@pytest.mark.skipif(os.geteuid() == 0, reason="root may write into any folder")
def test_out_that_is_not_writable_is_one_line(config_file: Path, tmp_path: Path) -> None:
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    try:
        assert_one_line_error(run_eval(config_file, locked / "run"), "cannot write there")
    finally:
        locked.chmod(0o700)
    assert not (locked / "run").exists()


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["eval", "--seed", "-1"], "field 'seed'"),
        (["eval", "--dataset-seed", "-3"], "field 'dataset_seed'"),
        (["dataset", "build", "hm3d-like", "--dataset-seed", "-3"], "dataset seed -3"),
        (["render", "--dataset-seed", "-3"], "dataset seed -3"),
        (["render", "--episode", "60"], "--episode 60: hm3d-like val-mini has 60 episodes"),
        (["render", "--episode", "-1"], "--episode -1: hm3d-like val-mini has 60 episodes"),
        (["viz", "fields", "--episode", "99"], "--episode 99: hm3d-like val-mini has 60"),
    ],
)
def test_ordinary_bad_input_is_one_line(tmp_path: Path, args: list[str], needle: str) -> None:
    out = tmp_path / "out"
    result = CliRunner().invoke(app, [*args, "--out", str(out)])
    assert_one_line_error(result, needle)
    assert not out.exists()


def test_malformed_records_are_reported_by_line_and_run_again(
    config_file: Path, finished: Path, tmp_path: Path
) -> None:
    out = copy_of(finished, tmp_path)
    lines = (out / "episodes.jsonl").read_text(encoding="utf-8").splitlines()
    bad_metrics = {**json.loads(lines[0]), "metrics": "abc"}
    only_key = {"key": json.loads(lines[1])["key"]}
    (out / "episodes.jsonl").write_text(
        json.dumps(bad_metrics) + "\n" + json.dumps(only_key) + "\n", encoding="utf-8"
    )
    result = run_eval(config_file, out, "--no-save-viz")
    assert result.exit_code == 0, result.output
    warnings = [line for line in result.stderr.splitlines() if "episodes.jsonl line" in line]
    assert len(warnings) == 2, result.stderr
    assert "line 1: malformed record" in warnings[0] and "field 'metrics'" in warnings[0]
    assert "line 2: malformed record" in warnings[1] and "missing field" in warnings[1]
    assert all("runs again" in w for w in warnings)
    now = latest(out)
    assert len(now) == 2 and all(r["error"] is None for r in now.values())
    assert len(records(out)) == 4  # the malformed lines are kept, the reruns appended
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert summary["num_episodes"] == 2


# ------------------------------------------------------------ 3. folders match settings


def test_the_default_folder_follows_every_result_defining_setting() -> None:
    base = EvalConfig()
    # the default version (3) is spelt out; version 2, the implicit one, is not
    assert default_out_dir(base) == Path("out/hm3d-like-val-mini-sernav-gdino-v3")
    assert default_out_dir(EvalConfig(benchmark_version=2)) == Path(
        "out/hm3d-like-val-mini-sernav-gdino"
    )
    variations = {
        "noise scale": {"perception": {"noise_scale": 2.0}},
        "relations": {"agent": {"name": "sernav", "sernav": {"relations": "random:7"}}},
        "seed": {"seed": 3},
        "dataset seed": {"dataset_seed": 5},
        "env": {"env": {"max_episode_steps": 100}},
        "agent parameter": {"agent": {"name": "sernav", "sernav": {"decision": {"theta": 0.3}}}},
        "relation file": {"agent": {"name": "sernav", "sernav": {"relations": "my/rel.yaml"}}},
    }
    names = {default_out_dir(EvalConfig.model_validate(v)).name for v in variations.values()}
    assert len(names) == len(variations) and default_out_dir(base).name not in names
    assert default_out_dir(EvalConfig.model_validate(variations["noise scale"])).name == (
        "hm3d-like-val-mini-sernav-gdino-x2-v3"
    )
    assert default_out_dir(EvalConfig.model_validate(variations["relations"])).name == (
        "hm3d-like-val-mini-sernav-gdino-rel-random7-v3"
    )
    # issue 31's world axis and oracle rows are spelt out, oracles as oracles
    marked = {
        "context_strength": ({"context_strength": "positive"}, "-ctx-positive"),
        "oracle goal": (
            {"agent": {"name": "sernav", "sernav": {"oracle_goal_hypothesis": True}}},
            "-oracle-goal",
        ),
        "world truth": (
            {"agent": {"name": "sernav", "sernav": {"relations": "oracle:world-truth"}}},
            "-rel-oracleworld-truth",
        ),
        "unseen space": (
            {"agent": {"sernav": {"decision": {"hypothesis_placement": "unseen_space"}}}},
            "-psi-unseen-space",
        ),
    }
    for data, part in marked.values():
        assert part in default_out_dir(EvalConfig.model_validate(data)).name
    # Settings that do not define results do not change the name; a baseline's name does
    # not depend on SER-Nav's parameters.
    same = EvalConfig(workers=7, episodes=3, save_viz=True)
    assert default_out_dir(same) == default_out_dir(base)
    frontier = EvalConfig(agent=AgentConfig(name="frontier"))
    # (Validation rejects such a config; a copy without validation still has one.)
    theta = SerNavAgentParams(decision=SerNavParams(theta=0.3))
    frontier_theta = frontier.model_copy(
        update={"agent": frontier.agent.model_copy(update={"sernav": theta})}
    )
    assert default_out_dir(frontier_theta) == default_out_dir(frontier)
    with pytest.raises(ConfigError, match=r"agent\.sernav\.decision\.theta does not apply"):
        EvalConfig.model_validate(
            {"agent": {"name": "frontier", "sernav": {"decision": {"theta": 0.3}}}}
        )


def test_the_readme_options_each_get_their_own_default_folder(
    config_file: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    args = ["eval", "--config", str(config_file), "--episodes", "1", "--no-save-viz"]
    for extra in ([], ["--noise-scale", "2"], ["--seed", "4"]):
        result = CliRunner().invoke(app, [*args, *extra])
        assert result.exit_code == 0, result.output
    folders = sorted(p.name for p in (tmp_path / "out").iterdir())
    assert len(folders) == 3, folders


def test_a_folder_of_another_run_names_the_differing_setting(
    config_file: Path, finished: Path, tmp_path: Path
) -> None:
    out = copy_of(finished, tmp_path)
    before = (out / "episodes.jsonl").read_bytes()
    result = run_eval(config_file, out, "--noise-scale", "2")
    assert_one_line_error(result, "perception.noise_scale: 1.0 there, 2.0 now")
    assert (out / "episodes.jsonl").read_bytes() == before


def test_run_json_is_written_after_the_checks_and_too_many_episodes_are_named(
    tmp_path: Path,
) -> None:
    config = EvalConfig.model_validate({**SMALL, "episodes": 100})
    notices: list[str] = []
    out = tmp_path / "out"
    data = prepare_run(config, out, notify=notices.append)
    assert len(data.episodes) == 60
    assert notices == [
        "hm3d-like val-mini has 60 episodes, fewer than the 100 asked for: running all 60"
    ]
    assert json.loads((out / "run.json").read_text(encoding="utf-8"))["identity"] == (
        config.run_identity()
    )
    bad = EvalConfig.model_validate({**SMALL, "perception": {"noise": "nope"}})
    with pytest.raises(Exception, match="unknown noise profile"):
        prepare_run(bad, tmp_path / "other")
    assert not (tmp_path / "other").exists()
