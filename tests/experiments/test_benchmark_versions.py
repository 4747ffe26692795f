"""Benchmark versions 2 and 3 (``--benchmark-version``): version 3 is the default and its own
world (datasets, profiles, cells, folders); version 2 keeps every identity it had."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from typer.testing import CliRunner

from sernav.cli.app import app
from sernav.config import (
    DEFAULT_BENCHMARK_VERSION,
    IMPLICIT_BENCHMARK_VERSION,
    apply_overrides,
    asked_benchmark_version,
    benchmark_data_path,
    benchmark_version,
    validate_model,
)
from sernav.errors import ConfigError
from sernav.experiments.config import EvalConfig, PerceptionConfig
from sernav.experiments.harness.cells import cell_id_for, expand_cells, portable_identity
from sernav.experiments.harness.spec import Experiment
from sernav.experiments.preflight import default_out_dir
from sernav.policy.config import AgentConfig
from sernav.sim.dataset import load_dataset_config
from sernav.sim.factory import rebuild_command, resolve_dataset
from sernav.sim.generator import generate_house

ROOT = Path(__file__).resolve().parents[2]


def test_version_2_identities_are_those_of_before_versions_were_selectable():
    # Pinned from main before this option existed: the cell ids and default folders of
    # version 2 runs are unchanged, so every earlier store and folder resumes, whichever
    # version is the default (IMPLICIT_BENCHMARK_VERSION, not the default, is left unsaid).
    assert IMPLICIT_BENCHMARK_VERSION == 2
    default = EvalConfig(benchmark_version=2)
    vlfm = EvalConfig(
        benchmark_version=2,
        dataset="mp3d-like",
        split="val",
        agent=AgentConfig(name="vlfm"),
        perception=PerceptionConfig(noise="yolo+gdino"),
    )
    assert "benchmark_version" not in default.run_identity()
    assert cell_id_for(default, portable_identity(default)) == "sernav-hm3d-like-val-mini-663f7f05"
    assert cell_id_for(vlfm, portable_identity(vlfm)) == "vlfm-mp3d-like-val-eec62ac7"
    assert default_out_dir(vlfm) == Path("out/mp3d-like-val-vlfm-yolo_gdino")


def test_version_3_is_another_world_and_another_identity():
    v2 = EvalConfig(benchmark_version=2, perception=PerceptionConfig(noise="yolo+gdino"))
    v3 = v2.model_copy(update={"benchmark_version": 3})
    assert v2.versions() == {"noise_profile": 2, "dataset": 2}
    assert v3.versions() == {"noise_profile": 3, "dataset": 3}
    assert v3.run_identity()["benchmark_version"] == 3
    assert cell_id_for(v3, portable_identity(v3)) != cell_id_for(v2, portable_identity(v2))
    assert default_out_dir(v3) == Path("out/hm3d-like-val-mini-sernav-yolo_gdino-v3")


@pytest.mark.parametrize("name", ["hm3d-like", "mp3d-like"])
def test_named_datasets_at_each_version(name):
    v2 = load_dataset_config(name, 2).config
    v3 = load_dataset_config(name, 3).config
    assert (v2.version, v3.version) == (2, 3)
    assert v2.seed == v3.seed and v2.splits == v3.splits  # the same houses' seeds
    # v3 draws more rooms (HM3DSem / MP3D rooms per scene, docs/datasets.md)
    assert v3.houses.room_count_range[0] > v2.houses.room_count_range[0]
    assert v3.houses.room_count_range[1] > v2.houses.room_count_range[1]
    assert benchmark_data_path("datasets", name, 2).name == f"{name}.yaml"
    assert benchmark_data_path("datasets", name, 3).parent.name == "v3"


def test_version_3_houses_have_more_rooms_than_version_2s():
    v2 = load_dataset_config("hm3d-like", 2).config.houses
    v3 = load_dataset_config("hm3d-like", 3).config.houses
    rooms = [
        (len(generate_house(v2, s, "h").rooms), len(generate_house(v3, s, "h").rooms))
        for s in range(3)
    ]
    assert all(b > a for a, b in rooms), rooms


def test_a_version_that_does_not_exist_is_a_one_line_error():
    assert benchmark_version(None) == DEFAULT_BENCHMARK_VERSION == 3
    assert benchmark_version(2) == 2 and asked_benchmark_version(None) is None
    with pytest.raises(ConfigError, match="no such benchmark version"):
        benchmark_version(4)
    result = CliRunner().invoke(app, ["dataset", "build", "hm3d-like", "--benchmark-version", "4"])
    assert result.exit_code == 2
    assert "--benchmark-version 4: no such benchmark version (2, 3)" in result.output
    with pytest.raises(ConfigError, match="field 'benchmark_version': Input should be 2 or 3"):
        validate_model(EvalConfig, {"benchmark_version": 1}, "eval.yaml")


def test_ovon_like_has_only_version_2_and_runs_there_when_none_is_named():
    with pytest.raises(ConfigError, match="has no benchmark version 3"):
        resolve_dataset("ovon-like", "val-unseen", benchmark_version=3)
    assert EvalConfig().benchmark_version == 3
    ovon = EvalConfig(dataset="ovon-like")
    assert ovon.benchmark_version == 2 and ovon.versions()["noise_profile"] == 2
    # a default that follows the dataset follows it through a command-line override too
    assert apply_overrides(EvalConfig(), {"dataset": "ovon-like"}).benchmark_version == 2
    assert apply_overrides(ovon, {"dataset": "mp3d-like"}).benchmark_version == 3
    with pytest.raises(ConfigError, match="ovon-like exists only at benchmark version 2"):
        apply_overrides(EvalConfig(), {"dataset": "ovon-like", "benchmark_version": 3})
    with pytest.raises(ConfigError, match="ovon-like exists only at benchmark version 2"):
        validate_model(EvalConfig, {"dataset": "ovon-like", "benchmark_version": 3}, "e.yaml")


def test_the_rebuild_command_names_the_version():
    assert rebuild_command("hm3d-like", "val", 7, benchmark_version=3) == (
        "sernav dataset build hm3d-like --split val --dataset-seed 7 --benchmark-version 3 --force"
    )
    assert rebuild_command("hm3d-like", "val", benchmark_version=2) == (
        "sernav dataset build hm3d-like --split val --benchmark-version 2 --force"
    )
    assert (
        rebuild_command("hm3d-like", "val") == "sernav dataset build hm3d-like --split val --force"
    )
    # ovon-like has one version: naming it is not needed to rebuild
    assert rebuild_command("ovon-like", "val-seen", benchmark_version=2) == (
        "sernav dataset build ovon-like --split val-seen --force"
    )


def test_the_harness_takes_the_version_as_a_pin():
    experiment = Experiment.load(ROOT / "configs" / "table1_main.yaml")
    pins: dict[str, object] = {"agent": "vlfm", "dataset": "hm3d-like", "noise": "yolo+gdino"}
    (v3,) = expand_cells(experiment, pins)
    (v2,) = expand_cells(experiment, {**pins, "benchmark_version": 2})
    assert v2.config.benchmark_version == 2 and v3.config.benchmark_version == 3
    assert v2.id != v3.id
    assert v3.identity["versions"] == {"noise_profile": 3, "dataset": 3}


@pytest.mark.slow
def test_dataset_build_at_version_3(tmp_path: Path):
    out = tmp_path / "v3"
    args = ["dataset", "build", "hm3d-like", "--split", "val-mini", "--benchmark-version", "3"]
    result = CliRunner().invoke(app, [*args, "--out", str(out)])
    assert result.exit_code == 0, result.output
    written = yaml.safe_load((out / "dataset.yaml").read_text(encoding="utf-8"))
    assert written["version"] == 3 and written["houses"]["room_count_range"] == [10, 19]
    config = EvalConfig(dataset=str(out / "val-mini" / "val-mini.json.gz"))
    assert config.versions()["dataset"] == 3  # a built split says its version
