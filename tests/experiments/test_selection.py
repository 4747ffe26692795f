"""Episode selection: the first N of a split, or N spread round-robin over its houses, among
the episodes of some goal categories."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st
from pydantic import ValidationError

from sernav.experiments.config import EvalConfig
from sernav.experiments.selection import check_targets, pick_episodes, select_episodes

SPLIT = ["a"] * 3 + ["b"] * 3 + ["c"] * 2  # episodes listed house by house


def test_first_keeps_the_split_order() -> None:
    assert pick_episodes(SPLIT, 4, "first") == [0, 1, 2, 3]
    assert pick_episodes(SPLIT, None, "first") == list(range(8))


def test_spread_takes_every_house_before_a_second_episode_of_any() -> None:
    assert pick_episodes(SPLIT, None, "spread") == [0, 3, 6, 1, 4, 7, 2, 5]
    assert pick_episodes(SPLIT, 3, "spread") == [0, 3, 6]
    assert sorted({SPLIT[i] for i in pick_episodes(SPLIT, 5, "spread")}) == ["a", "b", "c"]


@given(st.lists(st.integers(0, 6), max_size=40), st.integers(0, 45))
def test_spread_is_a_deterministic_prefix_of_a_permutation(houses: list[int], n: int) -> None:
    scenes = [f"h{h}" for h in sorted(houses)]
    full = pick_episodes(scenes, None, "spread")
    assert sorted(full) == list(range(len(scenes)))
    part = pick_episodes(scenes, n, "spread")
    assert part == full[:n] == pick_episodes(scenes, n, "spread")
    # The first min(n, houses) picks are all different houses.
    k = min(n, len(set(scenes)))
    assert len({scenes[i] for i in part[:k]}) == k


CATEGORIES = ["bed", "chair", "bed", "chair", "chair", "bed", "chair", "bed"]


def test_targets_keep_their_episodes_then_pick_among_them_by_whole_split_index() -> None:
    assert select_episodes(SPLIT, CATEGORIES, None, "first", ("bed",)) == [0, 2, 5, 7]
    # spread over the houses that have bed episodes: a (0, 2), b (5), c (7)
    assert select_episodes(SPLIT, CATEGORIES, None, "spread", ("bed",)) == [0, 5, 7, 2]
    assert select_episodes(SPLIT, CATEGORIES, 2, "spread", ("bed",)) == [0, 5]
    everyone = select_episodes(SPLIT, CATEGORIES, 3, "spread", None)
    assert everyone == pick_episodes(SPLIT, 3, "spread")


def test_a_target_no_episode_asks_for_is_named_with_the_goals_there() -> None:
    check_targets(("bed", "chair"), CATEGORIES, "x val")
    check_targets(None, CATEGORIES, "x val")
    with pytest.raises(ValueError, match=r"targets: 'sofa' is no episode's goal in x val "
                       r"\(goals there: bed, chair\)"):  # fmt: skip
        check_targets(("bed", "sofa"), CATEGORIES, "x val")


def test_targets_are_a_selection_not_part_of_the_run_identity() -> None:
    plain = EvalConfig()
    chosen = EvalConfig(targets=("bed",))
    assert chosen.run_identity() == plain.run_identity()
    with pytest.raises(ValidationError, match="goal and targets: give one"):
        EvalConfig(targets=("bed",), goal="couch")
    with pytest.raises(ValidationError, match="targets"):
        EvalConfig(targets=())
