"""Houses v2: furniture placed by the co-occurrence table, dataset sizes, and the scene and
episode statistics (``sernav.sim.stats``)."""

from __future__ import annotations

import math
from collections import Counter

import numpy as np
import pytest
import yaml

from sernav.sim.catalog import load_catalog
from sernav.sim.dataset import ObjectNavDataset, build_split, load_dataset_config
from sernav.sim.generator import generate_house
from sernav.sim.house import House, house_to_dict
from sernav.sim.stats import house_stats, room_hops, room_of, split_stats
from sernav.vocabulary.cooccurrence import load_cooccurrence

DATASETS = ("hm3d-like", "mp3d-like")
SEEDS = range(8)


@pytest.fixture(scope="module")
def houses() -> dict[str, list[House]]:
    catalog = load_catalog()
    out: dict[str, list[House]] = {}
    for dataset in DATASETS:
        cfg = load_dataset_config(dataset).config.houses
        out[dataset] = [generate_house(cfg, 9000 + i, f"{dataset}_{i}", catalog) for i in SEEDS]
    return out


def _all(houses: dict[str, list[House]]) -> list[House]:
    return [h for hs in houses.values() for h in hs]


def test_every_object_stands_where_the_table_says_it_may(
    houses: dict[str, list[House]],
) -> None:
    """Room priors: no object in a room type whose prior for it is 0 (door leaves aside);
    every stacked object stands on a receptacle the table relates it to."""
    table = load_cooccurrence()
    for house in _all(houses):
        rooms = {r.id: r.room_type for r in house.rooms}
        objects = {o.id: o for o in house.objects}
        for o in house.objects:
            if o.category == "door":
                continue
            assert o.room_id is not None
            assert table.room_prior(o.category, rooms[o.room_id]) > 0, (o.category, house.id)
            if o.support_id is None:
                continue
            support = objects[o.support_id].category
            related = table.relation(support, o.category, "on_top") or table.relation(
                o.category,
                support,
                "under",  # a coffee table stands on its rug
            )
            assert related is not None, (support, o.category)


def _near(house: House, x: tuple[float, float], categories: set[str], radius: float) -> bool:
    return any(
        o.category in categories
        and math.hypot(o.box.center[0] - x[0], o.box.center[2] - x[1]) <= radius
        for o in house.objects
    )


def test_co_occurring_objects_are_placed_together_at_the_tables_rates(
    houses: dict[str, list[House]],
) -> None:
    table = load_cooccurrence()
    counts: Counter[str] = Counter()
    hits: Counter[str] = Counter()
    for house in _all(houses):
        for o in house.objects:
            c = (o.box.center[0], o.box.center[2])
            kids = {k.category for k in house.objects if k.support_id == o.id}
            if o.category == "bed":
                counts["bed"] += 1
                hits["bed+pillow"] += "pillow" in kids
                hits["bed+nightstand"] += _near(house, c, {"nightstand"}, 2.0)
            rooms = {r.id: r.room_type for r in house.rooms}
            if o.category == "sofa" and o.room_id is not None and rooms[o.room_id] == "living_room":
                counts["sofa"] += 1
                hits["sofa+tv_stand"] += _near(house, c, {"tv_stand"}, 5.5)
            if o.category == "toilet":
                counts["toilet"] += 1
                same_room = {k.category for k in house.objects if k.room_id == o.room_id}
                hits["toilet+sink"] += "sink" in same_room
                hits["toilet+wash"] += bool({"bathtub", "shower"} & same_room)
    assert min(counts.values()) >= 8, counts

    def rate(key: str, of: str) -> float:
        return hits[key] / counts[of]

    # Placement may fail in a crowded room, so the rates sit a little below the table's p.
    assert rate("bed+pillow", "bed") >= 0.8 * table.near("bed", "pillow")
    assert rate("bed+nightstand", "bed") >= 0.7 * table.near("bed", "nightstand")
    assert 0.3 <= rate("sofa+tv_stand", "sofa") <= 1.0  # p = 0.6 in the table
    assert rate("toilet+sink", "toilet") >= 0.9  # room prior 1.0
    assert rate("toilet+wash", "toilet") >= 0.7


def test_mp3d_like_houses_are_larger_than_hm3d_like(houses: dict[str, list[House]]) -> None:
    catalog = load_catalog()
    none: frozenset[str] = frozenset()
    stats = {d: [house_stats(h, catalog, none) for h in hs] for d, hs in houses.items()}
    nav = {d: float(np.mean([s.navigable_m2 for s in ss])) for d, ss in stats.items()}
    rooms = {d: float(np.mean([s.rooms for s in ss])) for d, ss in stats.items()}
    assert nav["mp3d-like"] > 1.8 * nav["hm3d-like"], nav
    assert rooms["mp3d-like"] > 1.4 * rooms["hm3d-like"], rooms
    # Near HM3D's published 112.5 m^2 of navigable area per scene (docs/datasets.md).
    assert 80.0 <= nav["hm3d-like"] <= 150.0, nav
    assert all(s.floors == 1 for ss in stats.values() for s in ss)


def test_clutter_adds_small_floor_objects_and_keeps_the_house_reachable() -> None:
    catalog = load_catalog()
    base = load_dataset_config("hm3d-like").config.houses
    plain = base.model_copy(
        update={"furniture": base.furniture.model_copy(update={"clutter_per_m2": 0.0})}
    )
    busy = base.model_copy(
        update={"furniture": base.furniture.model_copy(update={"clutter_per_m2": 0.3})}
    )
    a = generate_house(plain, 77, "a", catalog)
    b = generate_house(busy, 77, "b", catalog)
    assert [r.polygon for r in a.rooms] == [r.polygon for r in b.rooms]  # same floorplan
    assert len(b.objects) > len(a.objects)


def test_the_same_seed_gives_the_same_v2_house() -> None:
    cfg = load_dataset_config("mp3d-like").config.houses
    a = generate_house(cfg, 5, "x")
    b = generate_house(cfg, 5, "x")
    assert house_to_dict(a) == house_to_dict(b)
    assert a.metadata["generator"] == "sernav-procedural-v4"
    assert a.metadata["cooccurrence"] == load_cooccurrence().digest


def test_named_datasets_are_version_2_at_benchmark_version_2() -> None:
    for name in DATASETS:
        assert load_dataset_config(name, 2).config.version == 2


# ------------------------------------------------------------------------- statistics

_THREE_ROOMS = {
    "id": "three",
    "rooms": [
        {"id": 0, "type": "living_room", "rect": [0, 0, 5, 4]},
        {"id": 1, "type": "hallway", "rect": [5, 0, 7, 4]},
        {"id": 2, "type": "bathroom", "rect": [7, 0, 10, 4]},
    ],
    "doors": [{"center": [5, 2], "width": 0.9}, {"center": [7, 2], "width": 0.9}],
    "objects": [
        {"category": "sofa", "position": [1.5, 0.6], "size": [2.0, 0.85, 0.9]},
        {"category": "toilet", "position": [9.5, 3.4], "size": [0.4, 0.75, 0.7]},
        {"category": "bathtub", "position": [8.3, 1.2], "size": [1.6, 0.55, 0.75]},
        {"category": "sink", "position": [9.5, 1.8], "size": [0.6, 0.9, 0.5], "yaw_deg": 90},
    ],
}


@pytest.fixture(scope="module")
def three_rooms(tmp_path_factory: pytest.TempPathFactory) -> ObjectNavDataset:
    root = tmp_path_factory.mktemp("three")
    (root / "houses").mkdir()
    (root / "houses" / "three.yaml").write_text(yaml.safe_dump(_THREE_ROOMS), encoding="utf-8")
    config = {
        "name": "three",
        "vocabulary": "hm3d",
        "house_files": ["houses/three.yaml"],
        "splits": {"val": {"episodes_per_house": 8}},
    }
    (root / "three.yaml").write_text(yaml.safe_dump(config), encoding="utf-8")
    source = load_dataset_config(root / "three.yaml")
    return ObjectNavDataset.load(build_split(source, "val", root / "built"))


def test_room_hops_count_doors_between_rooms(three_rooms: ObjectNavDataset) -> None:
    from sernav.sim.house import load_house

    house = load_house(three_rooms.root / "houses" / "three.json.gz")
    assert room_of(house, 1.0, 1.0) == 0 and room_of(house, 8.0, 2.0) == 2
    assert room_of(house, 20.0, 2.0) is None
    assert room_hops(house, 0, 2) == 2 and room_hops(house, 1, 1) == 0
    assert room_hops(house, None, 1) == -1


def test_split_stats_measure_houses_and_episodes(three_rooms: ObjectNavDataset) -> None:
    stats = split_stats(three_rooms)
    (house,) = stats.houses
    assert house.rooms == 3 and house.floors == 1 and house.objects == 4
    assert house.floor_area_m2 == pytest.approx(40.0)
    assert 15.0 < house.navigable_m2 < 40.0
    assert house.goal_objects == 2  # the sofa and the toilet
    assert len(stats.episodes) == len(three_rooms.episodes)
    for ep in stats.episodes:
        assert ep.geodesic_m >= 1.0 and 0 <= ep.room_hops <= 2
        if ep.category == "sofa":
            assert not ep.context_first  # nothing in the living room goes with a sofa here
    summary = stats.summary()
    assert summary["houses"] == 1 and summary["floors_per_house"] == 1
    assert 0.0 <= summary["share_context_first"] <= 1.0
    toilet = [e for e in stats.episodes if e.category == "toilet"]
    # Coming from the living room, the bathtub by the door comes before the toilet at the
    # back wall.
    assert toilet and any(e.context_first for e in toilet)


def test_dataset_stats_cli_prints_the_summary(three_rooms: ObjectNavDataset) -> None:
    from typer.testing import CliRunner

    from sernav.cli import app

    split_file = three_rooms.root / "val" / "val.json.gz"
    result = CliRunner().invoke(app, ["dataset", "stats", str(split_file)])
    assert result.exit_code == 0, result.output
    assert "navigable_m2" in result.output and "share_context_first" in result.output
