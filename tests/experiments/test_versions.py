"""Benchmark versions: the noise profile's and the dataset's are part of every run's identity
(so a results store never mixes them) and of every summary."""

from __future__ import annotations

from pathlib import Path

import yaml

from sernav.config import package_data_path
from sernav.episode.records import EpisodeRecord
from sernav.experiments.config import EvalConfig, PerceptionConfig
from sernav.experiments.harness.cells import cell_id_for, portable_identity
from sernav.experiments.summary import summarize


def _record() -> EpisodeRecord:
    return EpisodeRecord(
        key="ep0",
        episode_index=0,
        episode_id="ep0",
        scene_id="houses/h.json.gz",
        object_category="chair",
        agent="frontier",
        variant="full",
        metrics={"success": 1.0, "spl": 0.5, "soft_spl": 0.5},
        steps=100,
        failure_reason="success",
    )


def test_versions_are_part_of_the_run_identity(tmp_path: Path):
    cfg = EvalConfig(perception=PerceptionConfig(noise="yolo+gdino"))
    versions = cfg.run_identity()["versions"]
    assert isinstance(versions, dict)
    assert versions["noise_profile"] >= 2 and versions["dataset"] >= 1
    data = yaml.safe_load(package_data_path("noise", "gdino.yaml").read_text())
    data["version"] = 7
    path = tmp_path / "mine.yaml"
    path.write_text(yaml.safe_dump(data))
    mine = EvalConfig(perception=PerceptionConfig(noise=str(path)))
    assert portable_identity(mine)["versions"]["noise_profile"] == 7
    assert EvalConfig(perception=PerceptionConfig(noise="nope")).versions()["noise_profile"] is None


def test_another_version_is_another_cell():
    cfg = EvalConfig()
    identity = portable_identity(cfg)
    bumped = {**identity, "versions": {**identity["versions"], "noise_profile": 99}}
    assert cell_id_for(cfg, identity) != cell_id_for(cfg, bumped)


def test_summaries_carry_the_versions():
    versions = {"noise_profile": 2, "dataset": 2}
    assert summarize([_record()], versions)["versions"] == versions
    assert "versions" not in summarize([])


def test_phrase_goals_carry_the_wording_version() -> None:
    """A run that asks by phrase depends on sernav/data/wording.yaml: its version is part of
    the identity (a store never mixes cells of two wordings); a category-id run's identity
    does not name it, so it stays as before."""
    wording = yaml.safe_load(package_data_path("wording.yaml").read_text())["version"]
    by_phrase = EvalConfig(goal="couch", perception=PerceptionConfig(noise="gdino"))
    assert by_phrase.versions()["wording"] == wording
    ovon = EvalConfig(dataset="ovon-like", split="val-seen")
    assert ovon.run_identity()["versions"] == ovon.versions()
    assert ovon.versions()["wording"] == wording
    assert "wording" not in EvalConfig().versions()
    assert "wording" not in EvalConfig(dataset="mp3d-like").versions()
    identity = portable_identity(ovon)
    older = {**identity, "versions": {**ovon.versions(), "wording": wording - 1}}
    assert cell_id_for(ovon, identity) != cell_id_for(ovon, older)
