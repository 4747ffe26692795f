"""The speed work of issue 14 changes no result: each optimised piece against the code it
replaced (kept here, verbatim, as the reference) on random inputs.

- frontier clustering (labels read at frontier cells only; clusters kept while the cells
  and the known window's corner parity stay the same);
- A* (flat per-cell bookkeeping, the heuristic inlined);
- the planner's reuse of unchanged coarse grids and of their cost fields, and the
  navigation map's reuse of unchanged planning grids.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Sequence

import cv2
import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from numpy.typing import NDArray

from sernav.geometry import GridSpec
from sernav.mapping import FrontierConfig, FrontierMap, ObstacleConfig, ObstacleMap, Window
from sernav.mapping.frontiers import Frontier, make_frontier, split_cluster
from sernav.planning.astar import OCTILE_OVER_EUCLID, SQRT2, SearchResult, astar
from sernav.planning.config import PlannerConfig
from sernav.planning.planner import GridPlanner
from sernav.policy.sernav.agent import explored_fraction

CROSS = np.array([[0, 1, 0], [1, 1, 1], [0, 1, 0]], dtype=np.uint8)

# ------------------------------------------------------------------------- references


def reference_cluster(cells: NDArray[np.uint8], known: Window, spec: GridSpec,
                      config: FrontierConfig) -> list[Frontier]:  # fmt: skip
    """``FrontierMap._cluster`` before issue 14."""
    if known.empty:
        return []
    crop = cells[known.slices]
    count, labels, stats, _ = cv2.connectedComponentsWithStats(crop, connectivity=8)
    keep = np.nonzero(stats[1:, cv2.CC_STAT_AREA] >= config.min_cells)[0] + 1
    if keep.size == 0:
        return []
    kept = np.zeros(count, dtype=bool)
    kept[keep] = True
    rows, cols = np.nonzero(kept[labels])
    lab = labels[rows, cols]
    order = np.argsort(lab, kind="stable")
    found = np.stack([rows[order] + known.r0, cols[order] + known.c0], axis=1)
    bounds = np.cumsum(np.bincount(lab[order])[keep])
    result: list[Frontier] = []
    for group in np.split(found, bounds[:-1]):
        for part in split_cluster(group, spec, config.split_radius_m):
            if part.shape[0] >= config.min_cells:
                result.append(make_frontier(part, spec))
    return result


def reference_astar(
    codes: NDArray[np.uint8],
    cost_per_code: Sequence[float],
    start: tuple[int, int],
    goal_cells: NDArray[np.int64],
    goal_point: tuple[float, float],
    goal_radius_cells: float,
    node_budget: int,
) -> SearchResult:
    """``sernav.planning.astar.astar`` before issue 14."""
    h_rows, w_cols = codes.shape
    if not (0 <= start[0] < h_rows and 0 <= start[1] < w_cols) or codes[start] == 0:
        return SearchResult("unreachable", None, math.inf, 0)
    wp = w_cols + 2
    padded = np.zeros((h_rows + 2, wp), dtype=np.uint8)
    padded[1:-1, 1:-1] = codes
    grid = padded.tobytes()
    costs = tuple(float(c) for c in cost_per_code)
    min_cost = min(costs[1:]) if len(costs) > 1 else 1.0
    goals = {
        (int(r) + 1) * wp + int(c) + 1
        for r, c in np.asarray(goal_cells, dtype=np.int64).reshape(-1, 2)
        if 0 <= r < h_rows and 0 <= c < w_cols and codes[int(r), int(c)] != 0
    }
    if not goals:
        return SearchResult("unreachable", None, math.inf, 0)
    gr = goal_point[0] + 1.0
    gc = goal_point[1] + 1.0
    slack = OCTILE_OVER_EUCLID * goal_radius_cells
    diag_gain = SQRT2 - 2.0

    def heuristic(index: int) -> float:
        r, c = divmod(index, wp)
        dr = abs(r - gr)
        dc = abs(c - gc)
        octile = dr + dc + diag_gain * (dr if dr < dc else dc)
        return (octile - slack) * min_cost if octile > slack else 0.0

    straight = ((-wp, 1.0), (wp, 1.0), (-1, 1.0), (1, 1.0))
    diagonal = ((-wp - 1, -wp, -1), (-wp + 1, -wp, 1), (wp - 1, wp, -1), (wp + 1, wp, 1))
    source = (start[0] + 1) * wp + start[1] + 1
    g_score = {source: 0.0}
    parent = {source: -1}
    closed: set[int] = set()
    h0 = heuristic(source)
    open_heap: list[tuple[float, float, int]] = [(h0, h0, source)]
    expanded = 0
    reached = -1
    while open_heap:
        _, _, node = heapq.heappop(open_heap)
        if node in closed:
            continue
        if node in goals:
            reached = node
            break
        if expanded >= node_budget:
            return SearchResult("budget", None, math.inf, expanded)
        closed.add(node)
        expanded += 1
        g_node = g_score[node]
        for offset, length in straight:
            nb = node + offset
            code = grid[nb]
            if code == 0 or nb in closed:
                continue
            g_new = g_node + length * costs[code]
            if g_new < g_score.get(nb, math.inf):
                g_score[nb] = g_new
                parent[nb] = node
                h = heuristic(nb)
                heapq.heappush(open_heap, (g_new + h, h, nb))
        for offset, side_a, side_b in diagonal:
            nb = node + offset
            code = grid[nb]
            if code == 0 or grid[node + side_a] == 0 or grid[node + side_b] == 0:
                continue
            if nb in closed:
                continue
            g_new = g_node + SQRT2 * costs[code]
            if g_new < g_score.get(nb, math.inf):
                g_score[nb] = g_new
                parent[nb] = node
                h = heuristic(nb)
                heapq.heappush(open_heap, (g_new + h, h, nb))
    if reached < 0:
        return SearchResult("unreachable", None, math.inf, expanded)
    chain: list[int] = []
    node = reached
    while node != -1:
        chain.append(node)
        node = parent[node]
    chain.reverse()
    flat = np.asarray(chain, dtype=np.int64)
    cells = np.stack([flat // wp - 1, flat % wp - 1], axis=1)
    return SearchResult("found", cells, g_score[reached], expanded)


def same_frontiers(a: list[Frontier], b: list[Frontier]) -> bool:
    return len(a) == len(b) and all(
        x.size == y.size
        and np.array_equal(x.points, y.points)
        and np.array_equal(x.waypoint, y.waypoint)
        for x, y in zip(a, b, strict=True)
    )


def same_search(a: SearchResult, b: SearchResult) -> bool:
    cells_equal = (a.cells is None and b.cells is None) or (
        a.cells is not None and b.cells is not None and np.array_equal(a.cells, b.cells)
    )
    return a.status == b.status and a.expanded == b.expanded and a.cost == b.cost and cells_equal


# -------------------------------------------------------------------------- frontiers

SPEC = GridSpec(origin=(-2.0, -2.0), resolution=0.05, shape=(48, 48))


@st.composite
def frontier_layers(draw: st.DrawFn) -> tuple[NDArray[np.uint8], Window, FrontierConfig]:
    """Random frontier cells inside a random known window (any corner parity)."""
    h, w = SPEC.shape
    r0, c0 = draw(st.integers(0, 12)), draw(st.integers(0, 12))
    r1, c1 = draw(st.integers(r0 + 1, h)), draw(st.integers(c0 + 1, w))
    density = draw(st.floats(0.02, 0.6))
    seed = draw(st.integers(0, 2**31 - 1))
    rng = np.random.default_rng(seed)
    cells = np.zeros(SPEC.shape, dtype=np.uint8)
    cells[r0:r1, c0:c1] = rng.random((r1 - r0, c1 - c0)) < density
    split = draw(st.one_of(st.none(), st.floats(0.1, 1.5)))
    config = FrontierConfig(min_cells=draw(st.integers(1, 6)), split_radius_m=split)
    return cells, Window(r0, r1, c0, c1), config


def frontier_map(cells: NDArray[np.uint8], known: Window, config: FrontierConfig) -> FrontierMap:
    obstacles = ObstacleMap(SPEC, ObstacleConfig())
    obstacles.known = known
    fmap = FrontierMap(obstacles, config)
    fmap.cells[:] = cells
    return fmap


@given(frontier_layers())
def test_frontier_clustering_equals_the_reference(
    layer: tuple[NDArray[np.uint8], Window, FrontierConfig],
) -> None:
    cells, known, config = layer
    got = frontier_map(cells, known, config).frontiers()
    assert same_frontiers(got, reference_cluster(cells, known, SPEC, config))


@given(frontier_layers(), st.integers(0, 3), st.integers(0, 3), st.integers(0, 3))
def test_kept_clusters_equal_reclustering_when_the_known_window_grows(
    layer: tuple[NDArray[np.uint8], Window, FrontierConfig], top: int, left: int, other: int
) -> None:
    cells, known, config = layer
    fmap = frontier_map(cells, known, config)
    fmap.frontiers()  # clusters cached for this window
    grown = Window(known.r0 - top, known.r1 + other, known.c0 - left, known.c1 + other)
    fmap.obstacles.known = grown.clip(SPEC.shape)
    expected = reference_cluster(cells, fmap.obstacles.known, SPEC, config)
    assert same_frontiers(fmap.frontiers(), expected)


@given(st.integers(0, 2**31 - 1), st.integers(2, 12))
def test_incremental_frontiers_equal_a_from_scratch_computation(seed: int, updates: int) -> None:
    """Random map edits in windows, each followed by ``refresh``: the kept or recomputed
    clusters always equal clustering the frontier cells of the whole map afresh."""
    rng = np.random.default_rng(seed)
    om = ObstacleMap(SPEC, ObstacleConfig())
    config = FrontierConfig(min_cells=2, split_radius_m=0.6)
    fmap = FrontierMap(om, config)
    for _ in range(updates):
        r0, c0 = (int(x) for x in rng.integers(0, 40, 2))
        win = Window(r0, r0 + int(rng.integers(1, 9)), c0, c0 + int(rng.integers(1, 9)))
        win = win.clip(SPEC.shape)
        if rng.random() < 0.3:
            pass  # a view that changes nothing
        else:
            om.explored[win.slices] |= (rng.random(win.shape) < 0.8).astype(np.uint8)
            om.obstacle[win.slices] |= (rng.random(win.shape) < 0.1).astype(np.uint8)
            om.inflated[win.slices] = cv2.dilate(om.obstacle, CROSS)[win.slices]
            om.known = om.known.union(win)
        fmap.refresh(win.grow(1, SPEC.shape))
        got = fmap.frontiers()
        near_unknown = cv2.dilate((om.explored == 0).astype(np.uint8), CROSS) > 0
        cells = (om.free() & (om.inflated == 0) & near_unknown).astype(np.uint8)
        assert np.array_equal(fmap.cells, cells)
        assert same_frontiers(got, reference_cluster(cells, om.known, SPEC, config))


# ------------------------------------------------------------------------------- A*

COSTS = (math.inf, 1.0, 3.0, 2.0, 6.0)


@st.composite
def searches(draw: st.DrawFn) -> tuple[object, ...]:
    h, w = draw(st.integers(2, 28)), draw(st.integers(2, 28))
    rng = np.random.default_rng(draw(st.integers(0, 2**31 - 1)))
    blocked = draw(st.floats(0.0, 0.45))
    codes = rng.integers(1, 5, size=(h, w)).astype(np.uint8)
    codes[rng.random((h, w)) < blocked] = 0
    start = (draw(st.integers(-1, h)), draw(st.integers(-1, w)))
    gr, gc = draw(st.integers(0, h - 1)), draw(st.integers(0, w - 1))
    radius = draw(st.sampled_from([0.0, 0.5, 1.5, 3.0]))
    rows, cols = np.nonzero(np.ones((h, w), dtype=bool))
    near = (rows - gr) ** 2 + (cols - gc) ** 2 <= max(radius, 0.5) ** 2
    goals = np.stack([rows[near], cols[near]], axis=1).astype(np.int64)
    budget = draw(st.sampled_from([5, 50, 10_000]))
    return codes, COSTS, start, goals, (float(gr), float(gc)), radius, budget


@given(searches())
def test_astar_equals_the_reference(args: tuple[object, ...]) -> None:
    assert same_search(astar(*args), reference_astar(*args))  # type: ignore[arg-type]


# ----------------------------------------------------------------- planner reuse


@st.composite
def map_sequences(draw: st.DrawFn) -> list[tuple[NDArray[np.bool_], NDArray[np.bool_]]]:
    """A few (blocked, unknown) grids, each often equal to (or a small edit of) the last."""
    h, w = draw(st.integers(8, 40)), draw(st.integers(8, 40))
    rng = np.random.default_rng(draw(st.integers(0, 2**31 - 1)))
    blocked = rng.random((h, w)) < 0.15
    unknown = rng.random((h, w)) < 0.3
    out = [(blocked.copy(), unknown.copy())]
    for _ in range(draw(st.integers(1, 5))):
        if rng.random() < 0.5:
            r, c = int(rng.integers(0, h)), int(rng.integers(0, w))
            blocked[r, c] = not blocked[r, c]
            unknown[max(r - 1, 0) : r + 1, c] = False
        out.append((blocked.copy(), unknown.copy()))
    return out


@given(map_sequences(), st.integers(0, 2**31 - 1))
def test_reused_grids_and_fields_equal_a_fresh_planner(
    sequence: list[tuple[NDArray[np.bool_], NDArray[np.bool_]]], seed: int
) -> None:
    config = PlannerConfig()
    kept = GridPlanner(config)
    rng = np.random.default_rng(seed)
    for blocked, unknown in sequence:
        spec = GridSpec(origin=(0.0, 0.0), resolution=0.05, shape=blocked.shape)
        extent = np.array(blocked.shape, dtype=np.float64) * spec.resolution
        starts = rng.uniform(0.0, 1.0, size=(3, 2)) * extent
        goals = rng.uniform(0.0, 1.0, size=(6, 2)) * extent
        grids = kept.prepare(blocked, unknown, spec)
        fresh = GridPlanner(config)
        for start in (*starts, starts[0]):  # the same start twice: a kept field
            got = kept.path_costs_on(grids, start, goals)
            want = fresh.path_costs(blocked, unknown, spec, start, goals)
            assert np.array_equal(got, want)
            path = kept.plan_on(grids, start, goals[0], 0.1)
            ref = fresh.plan(blocked, unknown, spec, start, goals[0], 0.1)
            assert (path is None) == (ref is None)
            if path is not None and ref is not None:
                assert np.array_equal(path.points, ref.points) and path.cost == ref.cost


# ------------------------------------------------ explored fraction around a hypothesis node


def _explored_fraction_as_written(
    explored: NDArray[np.uint8], spec: GridSpec, center: tuple[float, float], radius: float
) -> float:
    """The explored fraction as first written: the disc built on every call."""
    r_cells = int(np.ceil(radius / spec.resolution))
    c = spec.to_cell(np.asarray(center, dtype=np.float64))[0]
    r0, r1 = max(int(c[0]) - r_cells, 0), min(int(c[0]) + r_cells + 1, spec.shape[0])
    c0, c1 = max(int(c[1]) - r_cells, 0), min(int(c[1]) + r_cells + 1, spec.shape[1])
    if r0 >= r1 or c0 >= c1:
        return 0.0
    rows = np.arange(r0, r1)[:, None] - int(c[0])
    cols = np.arange(c0, c1)[None, :] - int(c[1])
    disc = rows**2 + cols**2 <= r_cells**2
    total = int(disc.sum())
    if total == 0:
        return 0.0
    return float((explored[r0:r1, c0:c1][disc] > 0).sum()) / total


@given(
    seed=st.integers(0, 2**31 - 1),
    x=st.floats(-4.0, 4.0),
    y=st.floats(-4.0, 4.0),
    radius=st.sampled_from([0.05, 0.5, 1.0, 2.3, 3.0]),
)
def test_explored_fraction_with_a_cached_disc_is_the_fraction_as_written(
    seed: int, x: float, y: float, radius: float
) -> None:
    rng = np.random.default_rng(seed)
    explored = (rng.random(SPEC.shape) < rng.random()).astype(np.uint8)
    # Centres inside, on the border of and outside the map, and discs wider than it.
    got = explored_fraction(explored, SPEC, (x, y), radius)
    assert got == _explored_fraction_as_written(explored, SPEC, (x, y), radius)
