"""How much a split's world tells about where the goal is: the context statistics of issue
31, read from ground truth (``sernav dataset context-stats``).

For every episode, with the relation set's context categories of its target (the default
set unless told otherwise):

- **lift**: the share of context instances that have a goal instance (an object of the
  target category) within ``radius_m`` (R = 2.3 m, the kernel's) against the same share
  of every other non-structural, non-target object; their ratio over all episodes (and per
  target). About 1: context says nothing about where the goal is.
- **early informative context**: walking the shortest path from the start to the nearest
  goal view point, the path length at which an *informative* context instance (one within
  R of a goal instance) first comes into view, against the length at which a goal
  instance does. Visible means within ``sight_m`` (5 m) with no wall cell on the straight
  line (360 degrees, furniture ignored), from a path point. The episode counts when the
  lead is at least ``lead_m`` (2 m); the share of such episodes is the statistic, beside
  the share where both come into view at the same point.

These are world facts for choosing and reporting context-strength levels
(:mod:`sernav.sim.generator.context`); no agent reads them.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from sernav.sim.catalog import Catalog, load_catalog
from sernav.sim.dataset import ObjectNavDataset
from sernav.sim.house import STRUCTURAL_CATEGORIES, load_house
from sernav.sim.navmesh import NavGrid
from sernav.sim.scene import Scene
from sernav.vocabulary.relations import RelationSet

FloatArray = NDArray[np.float64]
#: Path points are tested for sight every this many metres of path.
_SIGHT_STEP_M = 0.25
#: Wall samples per metre of line of sight.
_WALL_SAMPLES_PER_M = 20


@dataclass(frozen=True)
class EpisodeContext:
    """One episode's ground-truth context facts."""

    episode_id: str
    scene_id: str
    category: str
    context_instances: int
    #: Context instances with a goal instance within R.
    context_near_goal: int
    other_instances: int
    other_near_goal: int
    #: Path length (m) at which a goal instance first comes into view (None: never).
    goal_seen_m: float | None
    #: Path length (m) at which informative context first comes into view (None: never).
    informative_seen_m: float | None

    @property
    def lead_m(self) -> float | None:
        """How much path earlier informative context is seen than the goal."""
        if self.informative_seen_m is None:
            return None
        goal = self.goal_seen_m if self.goal_seen_m is not None else math.inf
        return goal - self.informative_seen_m


@dataclass(frozen=True)
class ContextSummary:
    episodes: int
    #: Share of context instances with a goal within R, and of other objects.
    context_near_goal_share: float
    other_near_goal_share: float
    lift: float
    lift_by_target: dict[str, float]
    #: Episodes where informative context is in view >= lead_m of path before the goal.
    early_share: float
    early_by_target: dict[str, float]
    #: Episodes where it first comes into view at the same path point as the goal.
    same_point_share: float
    #: Episodes with no informative context in view before the goal is reached.
    never_share: float


def _ratio(a: int, b: int) -> float:
    return a / b if b else math.nan


def summarize_context(episodes: list[EpisodeContext], lead_m: float = 2.0) -> ContextSummary:
    """The lift and the visibility shares over episodes."""

    def lift(rows: list[EpisodeContext]) -> float:
        ctx = _ratio(sum(r.context_near_goal for r in rows), sum(r.context_instances for r in rows))
        other = _ratio(sum(r.other_near_goal for r in rows), sum(r.other_instances for r in rows))
        return ctx / other if other and not math.isnan(other) else math.nan

    def early(rows: list[EpisodeContext]) -> float:
        return _ratio(sum(r.lead_m is not None and r.lead_m >= lead_m for r in rows), len(rows))

    targets = sorted({e.category for e in episodes})
    n = len(episodes)
    leads = [e.lead_m for e in episodes]
    return ContextSummary(
        episodes=n,
        context_near_goal_share=_ratio(
            sum(e.context_near_goal for e in episodes), sum(e.context_instances for e in episodes)
        ),
        other_near_goal_share=_ratio(
            sum(e.other_near_goal for e in episodes), sum(e.other_instances for e in episodes)
        ),
        lift=lift(episodes),
        lift_by_target={t: lift([e for e in episodes if e.category == t]) for t in targets},
        early_share=early(episodes),
        early_by_target={t: early([e for e in episodes if e.category == t]) for t in targets},
        same_point_share=_ratio(sum(d is not None and abs(d) < 1e-9 for d in leads), n),
        never_share=_ratio(sum(d is None or d < 0 for d in leads), n),
    )


def _visible(
    grid: NavGrid, eye: FloatArray, points: FloatArray, sight_m: float
) -> NDArray[np.bool_]:
    """Which ``points`` are within ``sight_m`` of ``eye`` with no wall cell between."""
    out = np.zeros(points.shape[0], dtype=bool)
    d = np.linalg.norm(points - eye, axis=1)
    for k in np.flatnonzero(d <= sight_m):
        n = max(2, math.ceil(d[k] * _WALL_SAMPLES_PER_M))
        # The object's own last 15 cm are not tested: it may stand against a wall.
        t = np.linspace(0.0, max(0.0, 1.0 - 0.15 / max(d[k], 1e-9)), n)[:, None]
        seg = eye + t * (points[k] - eye)
        cells = grid.spec.to_cell(seg)
        inside = grid.spec.contains(cells)
        hit = grid.walls[cells[inside, 0], cells[inside, 1]]
        out[k] = not bool(hit.any())
    return out


def shortest_path(grid: NavGrid, start: tuple[float, float], goals: FloatArray) -> FloatArray:
    """Plan points from ``start`` to the nearest of ``goals`` down the geodesic field (8-
    neighbour steepest descent; empty when the start cannot reach any)."""
    field = grid.geodesic_field(goals).distance
    r, c = grid.cell_of(*start)
    h, w = field.shape
    if not (0 <= r < h and 0 <= c < w) or not np.isfinite(field[r, c]):
        return np.zeros((0, 2))
    cells = [(r, c)]
    for _ in range(h * w):
        best = (field[r, c], r, c)
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                rr, cc = r + dr, c + dc
                if 0 <= rr < h and 0 <= cc < w and field[rr, cc] < best[0]:
                    best = (field[rr, cc], rr, cc)
        if best[1:] == (r, c):
            break
        r, c = best[1], best[2]
        cells.append((r, c))
    pts = grid.spec.to_point(np.asarray(cells))
    return np.vstack([np.asarray([start], dtype=np.float64), pts])


def _first_seen(
    grid: NavGrid, path: FloatArray, along: FloatArray, points: FloatArray, sight_m: float
) -> float | None:
    if points.shape[0] == 0:
        return None
    last = -math.inf
    for p, s in zip(path, along, strict=True):
        if s - last < _SIGHT_STEP_M and s < along[-1]:
            continue
        last = s
        if _visible(grid, p, points, sight_m).any():
            return float(s)
    return None


def episode_contexts(
    data: ObjectNavDataset,
    relations: RelationSet,
    *,
    radius_m: float = 2.3,
    sight_m: float = 5.0,
    catalog: Catalog | None = None,
    indices: Sequence[int] | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> list[EpisodeContext]:
    """The ground-truth context facts of the episodes ``indices`` (None: every episode)
    of a loaded split."""
    catalog = catalog or load_catalog()
    by_scene: dict[str, list[int]] = {}
    for i in range(len(data.episodes)) if indices is None else indices:
        by_scene.setdefault(data.episodes[i].scene_id, []).append(i)
    out: list[EpisodeContext] = []
    for n, (scene_id, indices) in enumerate(sorted(by_scene.items())):
        house = load_house(data.root / scene_id)
        grid = NavGrid.from_scene(Scene(house, catalog))
        objects = [o for o in house.objects if o.category not in STRUCTURAL_CATEGORIES]
        xy = np.array([[o.box.center[0], o.box.center[2]] for o in objects]).reshape(-1, 2)
        for i in indices:
            ep = data.episodes[i]
            target = ep.object_category
            entry = relations.for_target(target)
            is_goal = np.array([o.category == target for o in objects], dtype=bool)
            accepted = {target, *entry.synonyms}
            is_ctx = np.array([o.category in entry.context for o in objects], dtype=bool)
            is_other = ~is_ctx & np.array([o.category not in accepted for o in objects])
            goal_xy = xy[is_goal]
            if goal_xy.shape[0]:
                d = np.linalg.norm(xy[:, None, :] - goal_xy[None, :, :], axis=2).min(axis=1)
                near = d <= radius_m
            else:
                near = np.zeros(len(objects), dtype=bool)
            views = [
                (vp.position[0], vp.position[2]) for g in data.goals_for(ep) for vp in g.view_points
            ]
            x, _, z = ep.start_position
            path = shortest_path(grid, (x, z), np.asarray(views)) if views else np.zeros((0, 2))
            goal_seen = informative_seen = None
            if path.shape[0]:
                steps = np.linalg.norm(np.diff(path, axis=0), axis=1)
                along = np.concatenate([[0.0], np.cumsum(steps)])
                goal_seen = _first_seen(grid, path, along, goal_xy, sight_m)
                informative_seen = _first_seen(grid, path, along, xy[is_ctx & near], sight_m)
            out.append(
                EpisodeContext(
                    episode_id=ep.episode_id,
                    scene_id=scene_id,
                    category=target,
                    context_instances=int(is_ctx.sum()),
                    context_near_goal=int((is_ctx & near).sum()),
                    other_instances=int(is_other.sum()),
                    other_near_goal=int((is_other & near).sum()),
                    goal_seen_m=goal_seen,
                    informative_seen_m=informative_seen,
                )
            )
        if progress is not None:
            progress(n + 1, len(by_scene))
    return out


def format_context_summary(title: str, s: ContextSummary, lead_m: float = 2.0) -> str:
    lines = [
        title,
        f"  episodes                          {s.episodes:8d}",
        f"  context instances with goal <= R  {s.context_near_goal_share:8.3f}",
        f"  other objects with goal <= R      {s.other_near_goal_share:8.3f}",
        f"  lift                              {s.lift:8.2f}",
        "  lift by target                    "
        + ", ".join(f"{t} {v:.2f}" for t, v in s.lift_by_target.items()),
        f"  informative context >= {lead_m:g} m ahead  {s.early_share:8.3f}",
        "  ... by target                     "
        + ", ".join(f"{t} {v:.3f}" for t, v in s.early_by_target.items()),
        f"  ... first seen with the goal      {s.same_point_share:8.3f}",
        f"  ... not seen before the goal      {s.never_share:8.3f}",
    ]
    return "\n".join(lines)


__all__ = [
    "ContextSummary",
    "EpisodeContext",
    "episode_contexts",
    "format_context_summary",
    "shortest_path",
    "summarize_context",
]
