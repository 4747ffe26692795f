"""Grid A*: shortest paths (checked against Dijkstra), unreachable goals, the node budget."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from sernav.planning import astar

COSTS = (math.inf, 1.0, 2.0)


def reference_costs(codes: np.ndarray, start: tuple[int, int]) -> np.ndarray:
    """Dijkstra over the same graph: 8-connected, no corner cutting, cost of the entered cell."""
    h, w = codes.shape
    src, dst, wts = [], [], []
    for r in range(h):
        for c in range(w):
            if codes[r, c] == 0:
                continue
            for dr in (-1, 0, 1):
                for dc in (-1, 0, 1):
                    if dr == dc == 0:
                        continue
                    rr, cc = r + dr, c + dc
                    if not (0 <= rr < h and 0 <= cc < w) or codes[rr, cc] == 0:
                        continue
                    if dr and dc and (codes[r + dr, c] == 0 or codes[r, c + dc] == 0):
                        continue
                    src.append(r * w + c)
                    dst.append(rr * w + cc)
                    wts.append((math.sqrt(2.0) if dr and dc else 1.0) * COSTS[codes[rr, cc]])
    graph = coo_matrix((wts, (src, dst)), shape=(h * w, h * w)).tocsr()
    return np.asarray(dijkstra(graph, indices=start[0] * w + start[1])).reshape(h, w)


def path_cost(codes: np.ndarray, cells: np.ndarray) -> float:
    total = 0.0
    for a, b in itertools.pairwise(cells):
        step = np.abs(b - a)
        assert step.max() == 1, "path cells must be neighbours"
        if step.sum() == 2:  # diagonal: no corner cutting
            assert codes[a[0], b[1]] != 0 and codes[b[0], a[1]] != 0
        total += (math.sqrt(2.0) if step.sum() == 2 else 1.0) * COSTS[codes[b[0], b[1]]]
    return total


def run(codes: np.ndarray, start: tuple[int, int], goal: tuple[int, int], budget: int = 10**6):
    return astar(
        codes, COSTS, start, np.array([goal]), (float(goal[0]), float(goal[1])), 0.0, budget
    )


@settings(max_examples=60, deadline=None)
@given(arrays(np.uint8, (12, 14), elements=st.sampled_from([0, 1, 1, 1, 2])), st.data())
def test_astar_cost_equals_dijkstra(codes: np.ndarray, data: st.DataObject) -> None:
    free = np.argwhere(codes > 0)
    if free.shape[0] < 2:
        return
    i = data.draw(st.integers(0, free.shape[0] - 1))
    j = data.draw(st.integers(0, free.shape[0] - 1))
    start, goal = (int(free[i, 0]), int(free[i, 1])), (int(free[j, 0]), int(free[j, 1]))
    want = reference_costs(codes, start)[goal]
    res = run(codes, start, goal)
    if math.isinf(want):
        assert res.status == "unreachable"
        assert res.cells is None
        return
    assert res.status == "found"
    assert res.cells is not None
    assert res.cost == pytest.approx(want)
    assert tuple(res.cells[0]) == start and tuple(res.cells[-1]) == goal
    assert path_cost(codes, res.cells) == pytest.approx(want)


def test_shortest_path_around_a_wall() -> None:
    codes = np.ones((7, 9), dtype=np.uint8)
    codes[1:7, 4] = 0  # a wall with a gap at row 0
    res = run(codes, (6, 2), (6, 6))
    assert res.status == "found" and res.cells is not None
    assert (0, 4) in {tuple(c) for c in res.cells}
    # Up 5 (diagonals where possible), across the gap, down: 2 diag + 4 straight each side.
    assert res.cost == pytest.approx(reference_costs(codes, (6, 2))[6, 6])
    straight = run(np.ones((7, 9), dtype=np.uint8), (6, 2), (6, 6))
    assert straight.cost == pytest.approx(4.0)


def test_no_corner_cutting_between_diagonal_blocks() -> None:
    codes = np.array([[1, 0], [0, 1]], dtype=np.uint8)
    assert run(codes, (0, 0), (1, 1)).status == "unreachable"


def test_unreachable_and_blocked_endpoints() -> None:
    codes = np.ones((5, 5), dtype=np.uint8)
    codes[:, 2] = 0
    assert run(codes, (0, 0), (0, 4)).status == "unreachable"
    assert run(codes, (0, 2), (0, 0)).status == "unreachable"  # start blocked
    assert run(codes, (0, 0), (0, 2)).status == "unreachable"  # goal blocked
    assert run(codes, (9, 9), (0, 0)).status == "unreachable"  # start outside


def test_node_budget_is_enforced() -> None:
    codes = np.ones((60, 60), dtype=np.uint8)
    codes[5:60, 30] = 0
    full = run(codes, (59, 0), (59, 59))
    assert full.status == "found"
    tight = run(codes, (59, 0), (59, 59), budget=full.expanded - 1)
    assert tight.status == "budget" and tight.cells is None
    assert tight.expanded == full.expanded - 1
    assert run(codes, (59, 0), (59, 59), budget=full.expanded).status == "found"


def test_goal_disc_heuristic_stays_admissible() -> None:
    codes = np.ones((30, 30), dtype=np.uint8)
    codes[10, 0:25] = 0
    goal_pt = (20.0, 3.0)
    rr, cc = np.mgrid[0:30, 0:30]
    disc = np.argwhere(((rr - 20) ** 2 + (cc - 3) ** 2 <= 9) & (codes > 0))
    res = astar(codes, COSTS, (0, 0), disc, goal_pt, 3.0, 10**6)
    assert res.status == "found" and res.cells is not None
    ref = reference_costs(codes, (0, 0))
    assert res.cost == pytest.approx(min(ref[r, c] for r, c in disc))
