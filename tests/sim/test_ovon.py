"""ovon-like: splits over every goal category, written in HM3D-OVON's episode schema.

OVON's package is not on PyPI, so its dataset class cannot be a test dependency; this test
checks the files field by field against that class (``ovon/dataset/ovon_dataset.py`` of
naokiyokoyama/ovon: ``OVONEpisode``, ``OVONObjectViewLocation``, ``OVONDatasetV1.from_json``
and ``__deserialize_goal``) and habitat-lab's ``ObjectGoalNavEpisode`` / ``ObjectGoal`` it
builds on. ``scripts/check_ovon_loader.py`` runs OVON's own class on a split.
"""

from __future__ import annotations

import gzip
import json
import shutil
from pathlib import Path

import pytest
import yaml
from typer.testing import CliRunner

import sernav.sim.ovon as ovon_module
from sernav.cli import app
from sernav.errors import ConfigError
from sernav.sim.catalog import load_catalog
from sernav.sim.dataset import SplitConfig, build_split, load_dataset_config, with_seed
from sernav.sim.env import ObjectNavEnv
from sernav.sim.factory import resolve_dataset
from sernav.sim.ovon import (
    CONFIG_FILE,
    OVON_BENCHMARK_VERSION,
    OvonDatasetConfig,
    OvonSplitConfig,
    build_ovon_split,
    cached_ovon_split,
    load_ovon_config,
    load_ovon_split,
    ovon_dataset_key,
    split_categories,
)
from sernav.vocabulary.names import category_names

#: habitat-lab's ObjectGoalNavEpisode (NavigationEpisode + object_category) and OVON's
#: children_object_categories: every field OVONEpisode(**episode) accepts.
EPISODE_FIELDS = {
    "episode_id",
    "scene_id",
    "scene_dataset_config",
    "additional_obj_config_paths",
    "start_position",
    "start_rotation",
    "info",
    "goals",
    "start_room",
    "shortest_paths",
    "object_category",
    "children_object_categories",
}
#: habitat-lab's ObjectGoal: what ObjectGoal(**goal) accepts.
GOAL_FIELDS = {
    "position",
    "radius",
    "object_id",
    "object_name",
    "object_name_id",
    "object_category",
    "room_id",
    "room_name",
    "view_points",
}
#: OVONObjectViewLocation: ObjectViewLocation (agent_state, iou) + radius.
VIEW_FIELDS = {"agent_state", "iou", "radius"}


def tiny(split_cfg: OvonSplitConfig) -> OvonDatasetConfig:
    named = load_ovon_config("ovon-like")
    return named.model_copy(update={"splits": {"s": split_cfg}})


@pytest.fixture(scope="module")
def unseen(tmp_path_factory: pytest.TempPathFactory) -> Path:
    cfg = tiny(
        OvonSplitConfig(categories="unseen", names="canonical", num_houses=2, episodes_per_house=3)
    )
    return build_ovon_split(cfg, "s", tmp_path_factory.mktemp("ovon") / "unseen")


def test_split_categories_cover_every_goal_category():
    cfg = load_ovon_config("ovon-like")
    names = category_names()
    catalog = load_catalog()
    seen = split_categories(cfg, "val-seen", catalog, names)
    unseen = split_categories(cfg, "val-unseen", catalog, names)
    synonyms = split_categories(cfg, "val-seen-synonyms", catalog, names)
    assert len(seen) == 21 and len(unseen) == 33
    assert set(seen) | set(unseen) == set(names.goal_categories)
    assert not set(seen) & set(unseen)
    assert set(synonyms) == set(seen) and synonyms["sofa"] == "couch"
    assert seen["tv_monitor"] == "tv monitor"
    with pytest.raises(ConfigError, match="no split 'val'"):
        split_categories(cfg, "val", catalog, names)


def test_files_follow_the_ovon_schema(unseen: Path):
    top = json.loads(gzip.decompress(unseen.read_bytes()))
    assert top["episodes"] == []
    content = sorted((unseen.parent / "content").glob("*.json.gz"))
    assert len(content) == 2
    for f in content:
        data = json.loads(gzip.decompress(f.read_bytes()))
        assert set(data) == {"episodes", "goals_by_category"}
        for ep in data["episodes"]:
            assert set(ep) == EPISODE_FIELDS
            assert ep["goals"] == [] and ep["children_object_categories"] == []
            # OVONDatasetV1.from_json: episode.goals = goals_by_category[episode.goals_key]
            key = f"{Path(ep['scene_id']).name}_{ep['object_category']}"
            assert key in data["goals_by_category"]
        for key, goals in data["goals_by_category"].items():
            for g in goals:
                assert set(g) == GOAL_FIELDS
                assert key.endswith("_" + g["object_category"])
                # __deserialize_goal: int(g.object_id.split("_")[-1])
                assert isinstance(g["object_id"], str)
                assert int(g["object_id"].split("_")[-1]) == g["object_name_id"]
                for v in g["view_points"]:
                    assert set(v) == VIEW_FIELDS
                    assert set(v["agent_state"]) == {"position", "rotation"}


def test_loads_as_a_sernav_dataset_and_runs(unseen: Path):
    data = load_ovon_split(unseen)
    assert data.vocabulary == "mp3d" and data.success_distance == 0.2
    assert len(data.episodes) == 6
    unseen_phrases = set(
        split_categories(
            load_ovon_config("ovon-like"), "val-unseen", load_catalog(), category_names()
        ).values()
    )
    for ep in data.episodes:
        assert ep.object_category in unseen_phrases
        assert data.goals_for(ep)
        assert all(g.object_category == ep.object_category for g in data.goals_for(ep))
    env = ObjectNavEnv(data)
    obs = env.reset(episode_index=0)
    assert (
        int(obs["objectgoal"][0])
        == data.category_to_task_category_id[env.current_episode.object_category]
    )
    env.close()


def test_seen_and_synonym_splits_pair_their_episodes(tmp_path: Path):
    seen = tiny(
        OvonSplitConfig(categories="seen", names="canonical", num_houses=1, episodes_per_house=3)
    )
    syn = tiny(
        OvonSplitConfig(categories="seen", names="synonym", num_houses=1, episodes_per_house=3)
    )
    syn = syn.model_copy(update={"splits": {"other": syn.splits["s"]}})
    a = load_ovon_split(build_ovon_split(seen, "s", tmp_path / "a"))
    b = load_ovon_split(build_ovon_split(syn, "other", tmp_path / "b"))
    names = category_names()
    for x, y in zip(a.episodes, b.episodes, strict=True):
        assert x.start_position == y.start_position
        category = names.category_named(x.object_category)
        assert category is not None and y.object_category == names.synonyms(category)[0]
        assert [g.object_id for g in a.goals_for(x)] == [g.object_id for g in b.goals_for(y)]


# ------------------------------------------------ manifest and dataset seed, as the others


def test_a_built_split_is_checked_against_its_manifest(unseen: Path, tmp_path: Path):
    root = tmp_path / "copy"
    shutil.copytree(unseen.parent.parent, root)
    split_file = root / "s" / "s.json.gz"
    manifest = json.loads((root / "s" / "manifest.json").read_text("utf-8"))
    # the split file, two content files, two houses
    assert manifest["episodes"] == 6 and len(manifest["files"]) == 1 + 2 + 2
    assert len(resolve_dataset(str(split_file), check=True).episodes) == 6
    content = sorted((root / "s" / "content").glob("*.json.gz"))
    data = json.loads(gzip.decompress(content[0].read_bytes()))
    data["episodes"] = data["episodes"][1:]
    content[0].write_bytes(gzip.compress(json.dumps(data).encode()))
    with pytest.raises(ConfigError, match="changed since the split was built") as info:
        resolve_dataset(str(split_file), check=True)
    assert str(content[0]) in str(info.value) and "\n" not in str(info.value)
    content[0].write_bytes(b"not gzip")
    with pytest.raises(ConfigError, match=r"cannot read|damaged"):
        resolve_dataset(str(split_file), check=True)


def test_a_cached_split_without_a_manifest_is_adopted_then_checked(
    unseen: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
):
    cfg = tiny(
        OvonSplitConfig(categories="unseen", names="canonical", num_houses=2, episodes_per_house=3)
    )
    monkeypatch.setattr("sernav.sim.ovon.load_ovon_config", lambda name: cfg)
    folder = tmp_path / "datasets" / f"ovon-like-s-{ovon_dataset_key(cfg, 's')}"
    shutil.copytree(unseen.parent.parent, folder)
    (folder / "s" / "manifest.json").unlink()  # as built before ovon-like had manifests
    data = resolve_dataset("ovon-like", "s", cache_dir=tmp_path, check=True)
    assert len(data.episodes) == 6 and (folder / "s" / "manifest.json").is_file()
    house = folder / data.episodes[0].scene_id
    house.write_bytes(gzip.compress(gzip.decompress(house.read_bytes()) + b" "))
    with pytest.raises(ConfigError) as info:
        resolve_dataset("ovon-like", "s", cache_dir=tmp_path, check=True)
    message = str(info.value)
    assert str(house) in message and "changed since the split was built" in message
    assert message.endswith("sernav dataset build ovon-like --split s --force")


def test_a_dataset_seed_gives_the_seeded_houses_and_a_cache_of_its_own(tmp_path: Path):
    cfg = tiny(
        OvonSplitConfig(categories="unseen", names="canonical", num_houses=1, episodes_per_house=2)
    )
    assert ovon_dataset_key(cfg, "s", None) == ovon_dataset_key(cfg, "s")
    assert ovon_dataset_key(cfg, "s", 12) != ovon_dataset_key(cfg, "s")
    plain = load_ovon_split(build_ovon_split(cfg, "s", tmp_path / "plain"))
    seeded = load_ovon_split(build_ovon_split(cfg, "s", tmp_path / "seeded", seed=12))
    house = plain.episodes[0].scene_id
    assert house == seeded.episodes[0].scene_id  # same id, other house
    assert (tmp_path / "plain" / house).read_bytes() != (tmp_path / "seeded" / house).read_bytes()
    assert plain.episodes[0].start_position != seeded.episodes[0].start_position
    stored = yaml.safe_load((tmp_path / "seeded" / CONFIG_FILE).read_text("utf-8"))
    assert stored["houses_seed"] == 12
    # the seeded houses are those of hm3d-like val built with the same dataset seed
    source = with_seed(load_dataset_config(cfg.houses_from, OVON_BENCHMARK_VERSION), 12)
    one = source.config.model_copy(
        update={"splits": {cfg.house_split: SplitConfig(num_houses=1, episodes_per_house=1)}}
    )
    build_split(type(source)(config=one, base_dir=source.base_dir), "val", tmp_path / "hm3d")
    assert (tmp_path / "hm3d" / house).read_bytes() == (tmp_path / "seeded" / house).read_bytes()
    with pytest.raises(ConfigError, match="--dataset-seed applies to a named dataset"):
        resolve_dataset(str(tmp_path / "seeded" / "s" / "s.json.gz"), seed=3)


def test_cached_split_files_are_keyed_by_the_seed(tmp_path: Path, monkeypatch: pytest.MonkeyPatch):
    cfg = tiny(
        OvonSplitConfig(categories="seen", names="synonym", num_houses=1, episodes_per_house=1)
    )
    monkeypatch.setattr("sernav.sim.ovon.load_ovon_config", lambda name: cfg)
    a = cached_ovon_split("ovon-like", "s", tmp_path, seed=5)
    b = cached_ovon_split("ovon-like", "s", tmp_path)
    assert a != b and a.parent.parent.name.endswith(ovon_dataset_key(cfg, "s", 5))
    assert cached_ovon_split("ovon-like", "s", tmp_path, seed=5) == a


@pytest.mark.slow
def test_cli_builds_a_seeded_split_with_its_manifest(tmp_path: Path):
    out = tmp_path / "d"
    args = ["dataset", "build", "ovon-like", "--split", "val-unseen-mini", "--out", str(out)]
    result = CliRunner().invoke(app, [*args, "--dataset-seed", "7"])
    assert result.exit_code == 0, result.output
    split = out / "val-unseen-mini"
    manifest = json.loads((split / "manifest.json").read_text("utf-8"))
    assert manifest["episodes"] == 24
    assert yaml.safe_load((out / CONFIG_FILE).read_text("utf-8"))["houses_seed"] == 7
    gone = sorted((split / "content").glob("*.json.gz"))[2]
    gone.unlink()
    stats = CliRunner().invoke(app, ["dataset", "stats", str(split / "val-unseen-mini.json.gz")])
    assert stats.exit_code == 2 and "Traceback" not in stats.output
    assert "missing" in stats.stderr and gone.name in stats.stderr


def test_ovon_houses_are_version_2s_whatever_the_default_version(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # Its houses and its calibration check are version 2's: a change of the default
    # benchmark version must not move the open-vocabulary world.
    asked: list[object] = []
    real = ovon_module.load_dataset_config

    def recording(name: str, *args: object) -> object:
        asked.append(args)
        return real(name, *args)

    monkeypatch.setattr(ovon_module, "load_dataset_config", recording)
    houses = ovon_module.houses_config(load_ovon_config("ovon-like"))
    assert asked == [(OVON_BENCHMARK_VERSION,)] and OVON_BENCHMARK_VERSION == 2
    assert houses == load_dataset_config("hm3d-like", 2).config
    with pytest.raises(ConfigError, match="has no benchmark version 3"):
        resolve_dataset("ovon-like", "val-unseen", benchmark_version=3)
