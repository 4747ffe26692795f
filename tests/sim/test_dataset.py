"""Dataset configs, building (generated and hand-written houses), the ObjectNav-v1 schema,
the cache and the ``sernav dataset build`` command."""

from __future__ import annotations

import copy
import gzip
import hashlib
import json
import math
import os
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from tests.houses import two_rooms_dict
from typer.testing import CliRunner

from sernav.cli import app
from sernav.config import package_data_path
from sernav.errors import ConfigError
from sernav.geometry import quaternion_to_yaw, yaw_forward_plan
from sernav.sim.catalog import load_catalog
from sernav.sim.dataset import (
    ObjectNavDataset,
    build_split,
    cached_split,
    dataset_key,
    load_dataset_config,
    with_seed,
)
from sernav.sim.episodes import distance_to_footprint, view_point_array
from sernav.sim.house import load_house, save_house
from sernav.sim.navmesh import NavGrid
from sernav.sim.scene import Scene

EPISODE_KEYS = {
    "episode_id", "scene_id", "scene_dataset_config", "additional_obj_config_paths",
    "start_position", "start_rotation", "info", "goals", "object_category", "start_room",
    "shortest_paths",
}  # fmt: skip
GOAL_KEYS = {
    "position", "radius", "object_id", "object_name", "object_name_id", "object_category",
    "room_id", "room_name", "view_points",
}  # fmt: skip


def _l_house() -> dict[str, Any]:
    """An L of three rooms with a bed, a toilet and a sofa (the HM3D goals present)."""
    return {
        "id": "l_house",
        "rooms": [
            {"type": "living_room", "rect": [0, 0, 6, 5]},
            {"type": "bedroom", "rect": [6, 0, 10, 5]},
            {"type": "bathroom", "rect": [0, 5, 3, 8]},
        ],
        "doors": [{"center": [6, 4.0], "width": 0.9}, {"center": [1.5, 5], "width": 0.8}],
        "objects": [
            {"category": "sofa", "position": [3.0, 0.6], "size": [2.0, 0.85, 0.9]},
            {"category": "bed", "position": [8.5, 1.2], "size": [1.4, 0.6, 2.0]},
            {"category": "toilet", "position": [2.5, 7.5], "size": [0.4, 0.75, 0.7]},
            {"category": "plant", "position": [9.6, 4.6], "size": [0.4, 1.0, 0.4]},
        ],
    }


@pytest.fixture(scope="module")
def hand_written(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A dataset config over two hand-written house files (one YAML, one JSON)."""
    root = tmp_path_factory.mktemp("hand")
    (root / "houses").mkdir()
    (root / "houses" / "two_rooms.yaml").write_text(yaml.safe_dump(two_rooms_dict()))
    save_house(load_house_dict(_l_house(), root / "tmp.yaml"), root / "houses" / "l_house.json.gz")
    config = {
        "name": "hand",
        "vocabulary": "hm3d",
        "seed": 3,
        "success_distance": 0.1,
        "house_files": ["houses/two_rooms.yaml", "houses/l_house.json.gz"],
        "splits": {"val": {"episodes_per_house": 5}},
    }
    (root / "hand.yaml").write_text(yaml.safe_dump(config))
    return root / "hand.yaml"


def load_house_dict(data: dict[str, Any], path: Path) -> Any:
    path.write_text(yaml.safe_dump(data))
    house = load_house(path)
    path.unlink()
    return house


@pytest.fixture(scope="module")
def built(hand_written: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("built") / "hand"
    return build_split(load_dataset_config(hand_written), "val", out)


# ------------------------------------------------------------------------------ schema


def test_a_dataset_can_be_made_from_hand_written_houses(built: Path) -> None:
    data = ObjectNavDataset.load(built)
    assert data.success_distance == 0.1 and data.vocabulary == "hm3d"
    scenes = {e.scene_id for e in data.episodes}
    assert scenes == {"houses/two_rooms.json.gz", "houses/l_house.json.gz"}
    assert len(data.episodes) == 10
    assert {e.object_category for e in data.episodes if "l_house" in e.scene_id} <= {
        "sofa", "bed", "toilet", "plant",
    }  # fmt: skip
    for ep in data.episodes:
        assert (data.root / ep.scene_id).is_file()


def test_split_files_follow_objectnav_v1(built: Path) -> None:
    top = json.loads(gzip.decompress(built.read_bytes()))
    assert set(top) >= {
        "episodes", "category_to_task_category_id", "category_to_scene_annotation_category_id",
    }  # fmt: skip
    assert top["category_to_task_category_id"] == load_catalog().vocabulary("hm3d")
    content = sorted((built.parent / "content").glob("*.json.gz"))
    assert [p.name for p in content] == ["l_house.json.gz", "two_rooms.json.gz"]
    for path in content:
        data = json.loads(gzip.decompress(path.read_bytes()))
        assert data["episodes"]
        for ep in data["episodes"]:
            assert set(ep) == EPISODE_KEYS
            assert len(ep["start_position"]) == 3 and len(ep["start_rotation"]) == 4
            assert set(ep["info"]) == {
                "geodesic_distance", "euclidean_distance", "closest_goal_object_id",
            }  # fmt: skip
            key = f"{os.path.basename(ep['scene_id'])}_{ep['object_category']}"
            assert key in data["goals_by_category"]
        for goals in data["goals_by_category"].values():
            for goal in goals:
                assert set(goal) == GOAL_KEYS
                assert goal["view_points"]
                vp = goal["view_points"][0]
                assert set(vp) == {"agent_state", "iou"}
                assert set(vp["agent_state"]) == {"position", "rotation"}


def test_view_points_are_navigable_near_the_object_and_face_it(built: Path) -> None:
    data = ObjectNavDataset.load(built)
    catalog = load_catalog()
    for scene_id in sorted({e.scene_id for e in data.episodes}):
        house = load_house(data.root / scene_id)
        grid = NavGrid.from_scene(Scene(house, catalog))
        key = os.path.basename(scene_id)
        for goals_key, goals in data.goals_by_category.items():
            if not goals_key.startswith(key):
                continue
            for goal in goals:
                obj = house.object(goal.object_id)
                assert goal.object_category == obj.category
                pts = np.array([(v.position[0], v.position[2]) for v in goal.view_points])
                dist, _ = distance_to_footprint(pts, obj)
                assert float(dist.max()) <= 1.0 + 1e-9
                for vp in goal.view_points:
                    assert grid.is_navigable(vp.position[0], vp.position[2])
                    fx, fz = yaw_forward_plan(quaternion_to_yaw(vp.rotation))
                    to_obj = np.array([obj.box.center[0], obj.box.center[2]]) - np.array(
                        [vp.position[0], vp.position[2]]
                    )
                    cos = (fx * to_obj[0] + fz * to_obj[1]) / max(np.linalg.norm(to_obj), 1e-9)
                    assert cos > 0.999


def test_starts_follow_habitats_distance_rules(built: Path) -> None:
    data = ObjectNavDataset.load(built)
    catalog = load_catalog()
    for ep in data.episodes:
        house = load_house(data.root / ep.scene_id)
        grid = NavGrid.from_scene(Scene(house, catalog))
        x, _, z = ep.start_position
        assert grid.is_navigable(x, z)
        vps = view_point_array(list(data.goals_for(ep)))
        geo = grid.geodesic_field(vps).at(x, z)
        assert geo == pytest.approx(ep.info["geodesic_distance"], rel=1e-9)
        assert 1.0 <= geo <= 30.0
        euclid = float(np.linalg.norm(vps - np.array([x, z]), axis=1).min())
        assert ep.info["euclidean_distance"] == pytest.approx(euclid)
        assert geo / euclid >= 1.05
        goal_ids = {g.object_id for g in data.goals_for(ep)}
        assert ep.info["closest_goal_object_id"] in goal_ids
        assert math.isfinite(quaternion_to_yaw(ep.start_rotation))


# ----------------------------------------------------------------------- named datasets


@pytest.mark.parametrize("name", ["hm3d-like", "mp3d-like"])
def test_named_datasets_have_the_required_splits(name: str) -> None:
    cfg = load_dataset_config(name).config
    assert cfg.vocabulary == name.split("-")[0]
    val, mini = cfg.splits["val"], cfg.splits["val-mini"]
    assert val.num_houses is not None and val.num_houses >= 100
    assert val.num_houses * val.episodes_per_house >= 1000
    assert mini.num_houses is not None and mini.num_houses * mini.episodes_per_house >= 50
    assert cfg.version == 3  # the default benchmark version
    lo, hi = cfg.houses.area_range_m2
    assert 60.0 <= lo < hi <= 1000.0 and cfg.houses.room_count_range[0] >= 4


def test_a_named_val_mini_builds_with_every_episode(tmp_path: Path) -> None:
    source = load_dataset_config("mp3d-like")
    split_file = cached_split(source, "val-mini", tmp_path)
    data = ObjectNavDataset.load(split_file)
    mini = source.config.splits["val-mini"]
    assert mini.num_houses is not None
    assert len(data.episodes) == mini.num_houses * mini.episodes_per_house >= 50
    assert len({e.scene_id for e in data.episodes}) == mini.num_houses
    vocabulary = load_catalog().vocabulary("mp3d")
    assert data.category_to_task_category_id == vocabulary
    assert {e.object_category for e in data.episodes} <= set(vocabulary)
    assert len({e.object_category for e in data.episodes}) >= 8


# ------------------------------------------------------------------------------ caching


def test_the_cache_is_keyed_by_config_and_reused(hand_written: Path, tmp_path: Path) -> None:
    source = load_dataset_config(hand_written)
    first = cached_split(source, "val", tmp_path)
    stamp = first.stat().st_mtime_ns
    assert cached_split(source, "val", tmp_path) == first
    assert first.stat().st_mtime_ns == stamp  # not rebuilt
    assert first.is_relative_to(tmp_path / "datasets")
    other = with_seed(source, 4)
    assert dataset_key(other, "val") != dataset_key(source, "val")


def test_editing_a_house_file_changes_the_cache_key(tmp_path: Path) -> None:
    (tmp_path / "h.yaml").write_text(yaml.safe_dump(two_rooms_dict()))
    (tmp_path / "d.yaml").write_text(
        yaml.safe_dump(
            {
                "name": "d",
                "vocabulary": "hm3d",
                "house_files": ["h.yaml"],
                "splits": {"val": {"episodes_per_house": 1}},
            }
        )
    )
    before = dataset_key(load_dataset_config(tmp_path / "d.yaml"), "val")
    (tmp_path / "h.yaml").write_text(yaml.safe_dump(two_rooms_dict(door=False)))
    assert dataset_key(load_dataset_config(tmp_path / "d.yaml"), "val") != before


def _tree_digest(root: Path) -> dict[str, str]:
    return {
        str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(root.rglob("*"))
        if p.is_file()
    }


_TINY = {
    "name": "tiny",
    "vocabulary": "mp3d",
    "seed": 11,
    "houses": {"area_range_m2": [60, 90], "room_count_range": [4, 6]},
    "splits": {"val": {"num_houses": 2, "episodes_per_house": 3}},
}

_CHILD = """
import hashlib, sys
from pathlib import Path
from sernav.sim.dataset import build_split, load_dataset_config
out = Path(sys.argv[2])
build_split(load_dataset_config(sys.argv[1]), "val", out)
for p in sorted(out.rglob("*")):
    if p.is_file():
        print(p.relative_to(out), hashlib.sha256(p.read_bytes()).hexdigest())
"""


def test_builds_are_byte_identical_across_processes_and_hash_seeds(tmp_path: Path) -> None:
    cfg = tmp_path / "tiny.yaml"
    cfg.write_text(yaml.safe_dump(_TINY))
    build_split(load_dataset_config(cfg), "val", tmp_path / "here")
    expected = sorted(f"{k} {v}" for k, v in _tree_digest(tmp_path / "here").items())
    assert any("content" in line for line in expected)
    root = Path(__file__).resolve().parents[2]
    for hash_seed in ("0", "977"):
        out = subprocess.run(
            [sys.executable, "-c", _CHILD, str(cfg), str(tmp_path / f"child{hash_seed}")],
            env={**os.environ, "PYTHONHASHSEED": hash_seed},
            cwd=root,
            capture_output=True,
            text=True,
            check=True,
            timeout=300,
        )
        assert sorted(out.stdout.splitlines()) == expected, f"PYTHONHASHSEED={hash_seed}"


# ------------------------------------------------------------------------- bad configs


Mutation = Callable[[dict[str, Any]], None]


def _set(path: str, value: object) -> Mutation:
    def apply(d: dict[str, Any]) -> None:
        *parents, last = path.split(".")
        node = d
        for p in parents:
            node = node.setdefault(p, {})
        node[last] = value

    return apply


def _drop(path: str) -> Mutation:
    def apply(d: dict[str, Any]) -> None:
        *parents, last = path.split(".")
        node = d
        for p in parents:
            node = node[p]
        del node[last]

    return apply


@pytest.mark.parametrize(
    ("mutation", "field"),
    [
        (_set("vocabulary", "gibson"), "vocabulary"),
        (_drop("name"), "name"),
        (_set("success_distance", -0.1), "success_distance"),
        (_set("houses.area_range_m2", [300, 100]), "houses.area_range_m2"),
        (_set("houses.room_count_range", [2, 6]), "houses.room_count_range"),
        (_set("houses.rooms", 5), "houses.rooms"),
        (_set("houses.floorplan.corner_cuts", [3, 1]), "houses.floorplan.corner_cuts"),
        (_set("houses.doors.height_m", 2.7), "houses.doors.height_m"),
        (
            _set("houses.program.optional_rooms.attic", {"weight": 1, "max_count": 1}),
            "houses.program.optional_rooms.attic",
        ),
        (_set("episodes.min_geodesic", 40.0), "episodes.min_geodesic"),
        (_set("splits.val.episodes_per_house", 0), "splits.val.episodes_per_house"),
        (_drop("splits.val.num_houses"), "splits.val.num_houses"),
        (_set("splits", {}), "splits"),
        (_set("house_files", ["missing.yaml"]), "house_files.0"),
    ],
)
def test_a_bad_config_gets_one_line_naming_the_field(
    tmp_path: Path, mutation: Mutation, field: str
) -> None:
    data = copy.deepcopy(
        yaml.safe_load(package_data_path("datasets", "hm3d-like.yaml").read_text())
    )
    mutation(data)
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError) as info:
        load_dataset_config(path)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(f"{path}: field '{field}'"), message


def test_unknown_names_and_splits_are_one_line_errors(hand_written: Path, tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match=r"no such dataset.*hm3d-like"):
        load_dataset_config("gibson-like")
    with pytest.raises(ConfigError, match=r"no split 'test'.*available: val"):
        build_split(load_dataset_config(hand_written), "test", tmp_path / "x")


# ---------------------------------------------------------------------------------- CLI


def test_cli_builds_a_config_into_a_folder_and_seed_changes_the_houses(tmp_path: Path) -> None:
    cfg = tmp_path / "tiny.yaml"
    tiny = copy.deepcopy(_TINY)
    tiny["splits"]["val"]["num_houses"] = 1
    cfg.write_text(yaml.safe_dump(tiny))
    runner = CliRunner()
    outs = []
    for seed in (None, 12):
        out = tmp_path / f"out{seed}"
        args = ["dataset", "build", str(cfg), "--split", "val", "--out", str(out)]
        result = runner.invoke(app, args + ([] if seed is None else ["--dataset-seed", str(seed)]))
        assert result.exit_code == 0, result.output
        split_file = out / "val" / "val.json.gz"
        assert split_file.is_file() and str(split_file) in result.output
        outs.append(_tree_digest(out / "houses"))
    assert list(outs[0]) == list(outs[1]) and outs[0] != outs[1]


def test_cli_reports_a_bad_config_without_a_traceback(tmp_path: Path) -> None:
    cfg = tmp_path / "bad.yaml"
    cfg.write_text(yaml.safe_dump({**_TINY, "vocabulary": "gibson"}))
    result = CliRunner().invoke(app, ["dataset", "build", str(cfg), "--split", "val"])
    assert result.exit_code == 2
    assert "Traceback" not in result.output
    # The message is one line; the terminal may wrap it.
    text = "".join(line.strip() for line in result.output.splitlines())
    assert text.startswith("error:") and "field 'vocabulary'" in text


def _hand_dataset(tmp_path: Path, houses: list[dict[str, Any]]) -> Path:
    names = []
    for i, house in enumerate(houses):
        (tmp_path / f"h{i}.yaml").write_text(yaml.safe_dump(house))
        names.append(f"h{i}.yaml")
    config = {
        "name": "d",
        "vocabulary": "hm3d",
        "house_files": names,
        "splits": {"val": {"episodes_per_house": 1}},
    }
    (tmp_path / "d.yaml").write_text(yaml.safe_dump(config))
    return tmp_path / "d.yaml"


def test_an_unknown_category_in_a_house_file_names_file_and_field(tmp_path: Path) -> None:
    house = two_rooms_dict()
    house["objects"].append({"category": "unicorn", "position": [5, 5], "size": [1, 1, 1]})
    source = load_dataset_config(_hand_dataset(tmp_path, [house]))
    with pytest.raises(ConfigError) as info:
        build_split(source, "val", tmp_path / "out")
    message = str(info.value)
    assert "h0.yaml" in message and "field 'objects.2.category'" in message
    assert "unicorn" in message and "\n" not in message
    assert not (tmp_path / "out").exists()  # nothing half-written


def test_two_house_files_with_one_id_are_refused(tmp_path: Path) -> None:
    source = load_dataset_config(_hand_dataset(tmp_path, [two_rooms_dict(), two_rooms_dict()]))
    with pytest.raises(ConfigError, match=r"h1\.yaml: field 'id': house id 'two_rooms'"):
        build_split(source, "val", tmp_path / "out")
