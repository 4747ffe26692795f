"""The context-strength world axis (issue 31): the scaled co-occurrence table, its levels,
that the default level is today's world, and the ground-truth context statistics."""

from __future__ import annotations

import hashlib
import json
import math
import re

import numpy as np
import pytest
from typer.testing import CliRunner

from sernav.cli import app
from sernav.config import BenchmarkVersion
from sernav.sim.catalog import load_catalog
from sernav.sim.context_stats import EpisodeContext, shortest_path, summarize_context
from sernav.sim.dataset import dataset_key, load_dataset_config, with_context_strength
from sernav.sim.generator import HouseGenConfig, generate_house
from sernav.sim.generator.context import (
    CONTEXT_LEVELS,
    POSITIVE_CONTEXT_GENERATOR,
    arrangement_share,
    context_level_name,
    scaled_cooccurrence,
)
from sernav.sim.generator.program import CORRIDOR_ZONE, make_program
from sernav.sim.house import STRUCTURAL_CATEGORIES, House, house_to_dict
from sernav.sim.navmesh import NavGrid
from sernav.sim.scene import Scene
from sernav.vocabulary.cooccurrence import load_cooccurrence
from sernav.vocabulary.relations import RelationSet, load_relations


def test_the_default_level_is_the_table_itself() -> None:
    table = load_cooccurrence()
    assert scaled_cooccurrence(table, CONTEXT_LEVELS["default"]) is table


def test_level_none_makes_placement_independent_of_what_stands_where() -> None:
    table = load_cooccurrence()
    flat = scaled_cooccurrence(table, 0.0)
    ps = {r.p for r in flat.relations}
    assert len(ps) == 1  # every near relation alike
    for category in ("toilet", "bed", "sofa"):
        priors = {flat.room_prior(category, room) for room in flat.room_types}
        assert len(priors) == 1  # every room type draws the same mix
    assert flat.digest != table.digest


def test_the_positive_level_exaggerates_typical_pairings() -> None:
    table = load_cooccurrence()
    strong = scaled_cooccurrence(table, CONTEXT_LEVELS["positive"])
    pbar = float(np.mean([r.p for r in table.relations] + [
        r.p_reverse for r in table.relations if r.p_reverse is not None
    ]))  # fmt: skip
    for old, new in zip(table.relations, strong.relations, strict=True):
        if old.p > pbar:
            assert new.p >= old.p
        else:
            assert new.p <= old.p
    assert strong.room_prior("toilet", "bathroom") >= table.room_prior("toilet", "bathroom")
    assert strong.room_prior("toilet", "kitchen") == 0.0


def test_levels_by_name_or_number_and_one_line_errors() -> None:
    assert HouseGenConfig.model_validate({"context_strength": "positive"}).context_strength == 3.0
    assert HouseGenConfig.model_validate({"context_strength": 0.5}).context_strength == 0.5
    assert context_level_name(0.0) == "none" and context_level_name(1.5) == "1.5"
    with pytest.raises(ValueError, match="not a number nor one of none, default, positive"):
        HouseGenConfig.model_validate({"context_strength": "strong"})
    with pytest.raises(ValueError, match="less than or equal to 10"):
        HouseGenConfig.model_validate({"context_strength": 11})


def test_the_default_world_keeps_its_hashes_and_cache_keys() -> None:
    config = HouseGenConfig()
    assert "context_strength" not in config.model_dump()
    explicit = HouseGenConfig(context_strength=1.0)
    assert explicit.config_hash() == config.config_hash()
    source = load_dataset_config("hm3d-like")
    key = dataset_key(source, "val-mini")
    assert dataset_key(with_context_strength(source, 1.0), "val-mini") == key
    assert dataset_key(with_context_strength(source, 0.0), "val-mini") != key
    assert dataset_key(with_context_strength(source, None), "val-mini") == key


def test_another_level_furnishes_other_houses_from_the_same_seed() -> None:
    default = generate_house(HouseGenConfig(), 7, "h")
    same = generate_house(HouseGenConfig(context_strength="default"), 7, "h")  # type: ignore[arg-type]
    flat = generate_house(HouseGenConfig(context_strength=0.0), 7, "h")
    assert same == default
    assert [r.polygon for r in flat.rooms] == [r.polygon for r in default.rooms]  # same plan
    assert sorted(o.category for o in flat.objects) != sorted(o.category for o in default.objects)
    assert flat.metadata["cooccurrence"] != default.metadata["cooccurrence"]


def test_the_cli_rejects_a_bad_level_in_one_line() -> None:
    result = CliRunner().invoke(app, ["dataset", "build", "hm3d-like", "--context-strength", "x"])
    assert result.exit_code == 2
    assert "--context-strength" in result.output and len(result.output.strip().splitlines()) == 1


def ctx(near: int, ctx_n: int, other_near: int, other: int, goal: float | None,
        informative: float | None, category: str = "bed") -> EpisodeContext:  # fmt: skip
    return EpisodeContext("e", "s", category, ctx_n, near, other, other_near, goal, informative)


def test_the_summary_reads_lift_and_how_far_ahead_informative_context_shows() -> None:
    rows = [
        ctx(3, 4, 1, 10, 6.0, 2.0),  # 4 m ahead
        ctx(1, 4, 1, 10, 5.0, 5.0),  # with the goal
        ctx(0, 2, 2, 20, 3.0, None),  # never
    ]
    s = summarize_context(rows)
    assert s.context_near_goal_share == pytest.approx(4 / 10)
    assert s.other_near_goal_share == pytest.approx(4 / 40)
    assert s.lift == pytest.approx(4.0)
    assert s.early_share == pytest.approx(1 / 3)
    assert s.same_point_share == pytest.approx(1 / 3)
    assert s.never_share == pytest.approx(1 / 3)
    assert rows[0].lead_m == pytest.approx(4.0) and rows[2].lead_m is None
    toilet = ctx(1, 2, 1, 10, 8.0, 5.0, category="toilet")  # 3 m ahead
    by_target = summarize_context([*rows, toilet]).early_by_target
    assert by_target == {"bed": pytest.approx(1 / 3), "toilet": 1.0}


def test_context_stats_pools_the_episodes_of_chosen_targets() -> None:
    args = ["dataset", "context-stats", "hm3d-like", "--split", "val-mini", "--levels", "default"]
    result = CliRunner().invoke(app, [*args, "--targets", "toilet,bed", "--episodes", "4"])
    assert result.exit_code == 0, result.output
    assert "episodes of toilet, bed" in result.output
    assert re.search(r"episodes\s+4\n", result.output)
    named = re.search(r"lift by target\s+(.*)\n", result.output)
    assert named is not None
    assert {part.split()[0] for part in named.group(1).split(", ")} <= {"bed", "toilet"}
    bad = CliRunner().invoke(app, [*args, "--targets", "bathtub"])
    assert bad.exit_code == 2
    assert "--targets: 'bathtub' is no episode's goal in hm3d-like val-mini" in bad.output


def test_the_shortest_path_walks_through_the_door(two_rooms: House) -> None:
    grid = NavGrid.from_scene(Scene(two_rooms, load_catalog()))
    path = shortest_path(grid, (4.0, 3.0), np.array([[10.0, 3.0]]))
    assert path.shape[0] > 2
    assert math.hypot(*(path[-1] - np.array([10.0, 3.0]))) < 0.1
    length = float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())
    assert 6.0 <= length < 6.6  # a straight walk through the door at z = 3 (8-neighbour steps)
    crossing = path[np.argmin(np.abs(path[:, 0] - 8.0))]
    assert abs(crossing[1] - 3.0) < 0.45  # through the 0.9 m door


def _digest(house: House) -> str:
    text = json.dumps(house_to_dict(house), sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


#: Houses of seeds 7 and 11 at the levels none and default, per benchmark version, as the
#: generator made them before the levels above the default changed (main at fd7450c).
PINNED = {
    (2, 0.0): ["f8083e2fa74e3a86", "1757232179ad0299"],
    (2, 1.0): ["c1a26c3503eacedb", "c4e36bc08f3ccfd8"],
    (3, 0.0): ["bb2ecdcda45a7127", "fc3cb49d436089e4"],
    (3, 1.0): ["2df19c11cf92d58f", "046307b38851a81b"],
}


@pytest.mark.parametrize(("version", "strength"), sorted(PINNED))
def test_none_and_default_houses_are_byte_for_byte_as_before(
    version: BenchmarkVersion, strength: float
) -> None:
    houses = load_dataset_config("hm3d-like", benchmark_version=version).config.houses
    config = houses.model_copy(update={"context_strength": strength})
    goals = frozenset(load_catalog().vocabulary("hm3d"))
    got = [_digest(generate_house(config, seed, "h", goal_categories=goals)) for seed in (7, 11)]
    assert got == PINNED[(version, strength)]
    if strength == 1.0:  # the level-less config is the same world
        assert [_digest(generate_house(houses, seed, "h")) for seed in (7, 11)] == got


#: Houses of seeds 7 and 11 at the positive level, version 3, as generator
#: POSITIVE_CONTEXT_GENERATOR makes them: a change to the positive world changes these and
#: must bump the generator's name (its datasets are cached under it).
PINNED_POSITIVE = ("sernav-context-v3", ["d2331177c3458cc4", "b69691321bd12fca"])


def test_the_positive_houses_are_pinned_with_their_generator_name() -> None:
    houses = load_dataset_config("hm3d-like", benchmark_version=3).config.houses
    config = houses.model_copy(update={"context_strength": CONTEXT_LEVELS["positive"]})
    goals = frozenset(load_catalog().vocabulary("hm3d"))
    got = [_digest(generate_house(config, seed, "h", goal_categories=goals)) for seed in (7, 11)]
    assert (POSITIVE_CONTEXT_GENERATOR, got) == PINNED_POSITIVE


def test_the_arrangement_grows_from_the_default_to_the_positive_level() -> None:
    assert arrangement_share(0.0) == arrangement_share(1.0) == 0.0
    assert arrangement_share(2.0) == pytest.approx(0.5)
    assert arrangement_share(CONTEXT_LEVELS["positive"]) == arrangement_share(6.0) == 1.0


def _corridors(strength: float, draws: int = 400) -> int:
    catalog = load_catalog()
    houses = load_dataset_config("hm3d-like", benchmark_version=3).config.houses
    config = houses.model_copy(update={"context_strength": strength})
    return sum(
        room.zone == CORRIDOR_ZONE
        for seed in range(draws)
        for room in make_program(config, catalog, np.random.default_rng(seed)).rooms
    )


def test_corridors_give_way_to_rooms_above_the_default() -> None:
    default, half, positive = _corridors(1.0), _corridors(2.0), _corridors(3.0)
    assert positive == 0  # the positive world has no corridor
    assert 0 < half < default  # in between, their weight is halved
    assert _corridors(0.0) == default  # below the default the room program is untouched


def _house_context(
    house: House, relations: RelationSet, goals: frozenset[str]
) -> tuple[float, int]:
    """Over the targets: the lift of the relation set's context near a goal instance (R =
    2.3 m) against every other object, and how many context instances stand within R of a
    goal instance in another room than it (seen before it, through the door)."""
    objs = [o for o in house.objects if o.category not in STRUCTURAL_CATEGORIES]
    xy = np.array([[o.box.center[0], o.box.center[2]] for o in objs])
    rooms = np.array([-1 if o.room_id is None else o.room_id for o in objs])
    counts = np.zeros(4)
    beyond = 0
    for target in sorted(goals):
        goal = np.array([o.category == target for o in objs])
        if not goal.any():
            continue
        close = np.linalg.norm(xy[:, None] - xy[goal][None], axis=2) <= 2.3
        near = close.any(axis=1)
        ctx = np.array([o.category in relations.for_target(target).context for o in objs])
        other = ~ctx & ~goal
        counts += [ctx.sum(), (ctx & near).sum(), other.sum(), (other & near).sum()]
        beyond += int((ctx & (close & (rooms[:, None] != rooms[goal][None])).any(axis=1)).sum())
    return float((counts[1] / counts[0]) / (counts[3] / counts[2])), beyond


def test_context_follows_the_goal_more_and_is_placed_beyond_its_door_above_the_default() -> None:
    catalog = load_catalog()
    goals = frozenset(catalog.vocabulary("hm3d"))
    relations = load_relations("default", "hm3d")
    # version 2's houses: the four the thresholds were set on (on four houses a lift is noisy)
    houses = load_dataset_config("hm3d-like", 2).config.houses
    by_level = {}
    for level in ("none", "default", "positive"):
        config = houses.model_copy(update={"context_strength": CONTEXT_LEVELS[level]})
        lifts, beyond = zip(
            *(
                _house_context(generate_house(config, s, "h", catalog, goal_categories=goals),
                               relations, goals)
                for s in range(4)
            ),
            strict=True,
        )  # fmt: skip
        by_level[level] = (float(np.mean(lifts)), sum(beyond))
    assert by_level["none"][0] < 1.4 < by_level["default"][0] < by_level["positive"][0]
    assert by_level["positive"][0] >= 3.0  # the positive control's lift, on these houses
    assert by_level["positive"][1] >= 1.5 * by_level["default"][1]


def test_context_stats_takes_the_benchmark_version() -> None:
    result = CliRunner().invoke(
        app, ["dataset", "context-stats", "hm3d-like", "--benchmark-version", "4"]
    )
    assert result.exit_code != 0
    assert "--benchmark-version 4: no such benchmark version" in result.output


def test_a_goal_site_behind_the_door_wall_is_out_of_sight_from_beyond_the_door() -> None:
    from sernav.sim.generator.companions import behind_door_wall, seen_through_doors

    # A 0.9 m door at x = 0, z = 3 in the room's west wall; the room lies at x > 0.
    door = [((0.0, 3.0), 0.9, (1, 0))]
    ahead = np.array([[0.3, 3.0]])  # just inside the opening
    beside = np.array([[0.6, 4.8]])  # against the door's wall, 1.8 m to the side
    far_side = np.array([[5.0, 6.5]])  # across the room, off the door's axis
    seen = seen_through_doors(np.vstack([ahead, beside, far_side]), door)
    assert seen[0] > 0.8 and seen[0] > seen[2] > seen[1]
    assert seen[1] < 0.1  # the wall hides it from (almost) every eye beyond the door
    assert seen_through_doors(ahead, []).tolist() == [0.0]
    order = behind_door_wall(np.vstack([beside, far_side]), door)
    assert order[0] < order[1]  # the site beside the door comes first
