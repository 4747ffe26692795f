"""Which episodes of a split a run evaluates (``--episodes N``, ``--pick``).

A split lists its episodes house by house (ten per house in the embedded datasets), so its
first N episodes are its first N/10 houses: episodes of one house share rooms, objects and
detector quirks, and such a subset stands for few houses. ``spread`` picks round-robin over
the houses instead: first every house's first episode (in split order), then every house's
second, and so on, so N episodes cover min(N, houses) houses and the order is
deterministic. ``first`` keeps the split's order. ``targets`` (a run's ``targets:``,
``--targets``) keeps only the episodes of some goal categories before picking, so N spread
episodes of the toilets are spread over the houses that have toilet episodes.
"""

from __future__ import annotations

from collections.abc import Collection, Sequence
from typing import Literal

Pick = Literal["first", "spread"]


def pick_episodes(scene_ids: Sequence[str], count: int | None, pick: Pick = "first") -> list[int]:
    """Indices (into the split) of the episodes to run, in the order they are run.

    ``scene_ids``: each episode's house in split order; ``count``: how many (None: all).
    """
    n = len(scene_ids)
    if pick == "first":
        order = list(range(n))
    else:
        houses: dict[str, list[int]] = {}
        for i, scene in enumerate(scene_ids):
            houses.setdefault(scene, []).append(i)
        rank = {i: r for members in houses.values() for r, i in enumerate(members)}
        house_order = {scene: k for k, scene in enumerate(houses)}
        order = sorted(range(n), key=lambda i: (rank[i], house_order[scene_ids[i]]))
    return order if count is None else order[:count]


def select_episodes(
    scene_ids: Sequence[str],
    categories: Sequence[str],
    count: int | None,
    pick: Pick = "first",
    targets: Collection[str] | None = None,
) -> list[int]:
    """:func:`pick_episodes` among the episodes whose goal category (``categories``, one per
    episode in split order) is in ``targets`` (None: every episode); indices into the
    whole split, so that a subset's records are the whole split's."""
    if targets is None:
        return pick_episodes(scene_ids, count, pick)
    kept = [i for i, category in enumerate(categories) if category in targets]
    return [kept[j] for j in pick_episodes([scene_ids[i] for i in kept], count, pick)]


def parse_targets(text: str | None) -> tuple[str, ...] | None:
    """``--targets "bed, toilet"`` as a tuple of names (None: not given)."""
    if text is None:
        return None
    return tuple(t.strip() for t in text.split(",") if t.strip())


def check_targets(targets: Collection[str] | None, categories: Sequence[str], where: str) -> None:
    """Raise ValueError naming ``targets`` entries that are no episode's goal in ``where``."""
    if targets is None:
        return
    if not targets:
        raise ValueError("targets: name at least one goal category")
    present = sorted(set(categories))
    unknown = [t for t in targets if t not in present]
    if unknown:
        raise ValueError(
            f"targets: {', '.join(map(repr, unknown))} is no episode's goal in {where} "
            f"(goals there: {', '.join(present)})"
        )
