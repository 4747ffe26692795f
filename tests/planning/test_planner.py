"""GridPlanner on metric grids, and NavigationMap.plan / path_costs on a mapped room."""

from __future__ import annotations

import math

import numpy as np
import pytest
from tests.mapping.synthetic import HABITAT, render_depth, room_boxes

from sernav.geometry import GridSpec, Pose2D
from sernav.mapping import NavigationMap
from sernav.planning import GridPlanner, Path, PlannerConfig

SPEC = GridSpec(origin=(0.0, 0.0), resolution=0.05, shape=(100, 120))  # 5 x 6 m


def open_grids() -> tuple[np.ndarray, np.ndarray]:
    return np.zeros(SPEC.shape, dtype=bool), np.zeros(SPEC.shape, dtype=bool)


def test_straight_path_in_open_space() -> None:
    blocked, unknown = open_grids()
    path = GridPlanner(PlannerConfig()).plan(
        blocked, unknown, SPEC, np.array([1.0, 1.0]), np.array([1.0, 5.0])
    )
    assert path is not None
    np.testing.assert_allclose(path.points[0], [1.0, 1.0])
    assert float(np.linalg.norm(path.goal - [1.0, 5.0])) <= 0.05 * math.sqrt(2)
    assert path.length == pytest.approx(4.0, abs=0.1)
    assert path.cost == pytest.approx(path.length, abs=0.1)


def test_path_goes_around_an_obstacle_and_is_shortest() -> None:
    blocked, unknown = open_grids()
    blocked[0:80, 58:62] = True  # a wall 4 m long from x = 0, gap for x in [4, 5]
    planner = GridPlanner(PlannerConfig(clearance_cost=1.0))
    path = planner.plan(blocked, unknown, SPEC, np.array([1.0, 1.0]), np.array([1.0, 5.0]))
    assert path is not None
    cells = SPEC.to_cell(path.points)
    assert not bool(blocked[cells[:, 0], cells[:, 1]].any())
    assert float(path.points[:, 0].max()) >= 4.0  # through the gap
    # Euclidean lower bound through the gap corner (4.0, 3.1) and (4.0, 2.9).
    lower = math.hypot(3.0, 1.9) + 0.2 + math.hypot(3.0, 1.9)
    assert lower <= path.length <= lower * 1.08 + 0.2


def test_clearance_cost_keeps_paths_in_the_middle_of_a_door() -> None:
    blocked, unknown = open_grids()
    blocked[:, 58:62] = True
    blocked[50:60, 58:62] = False  # a 0.5 m gap (inflated door) at x in [2.5, 3.0]
    start, goal = np.array([1.0, 1.0]), np.array([1.0, 5.0])
    hugging = GridPlanner(PlannerConfig(clearance_cost=1.0)).plan(
        blocked, unknown, SPEC, start, goal
    )
    centred = GridPlanner(PlannerConfig(clearance_cost=3.0)).plan(
        blocked, unknown, SPEC, start, goal
    )
    assert hugging is not None and centred is not None

    def door_offset(path: Path) -> float:
        in_door = np.abs(path.points[:, 1] - 3.0) < 0.1
        return float(np.abs(path.points[in_door, 0] - 2.75).max())

    # 0.1 m cells: the door holds coarse rows at 2.55 ... 2.95; the band leaves 2.65-2.85.
    assert door_offset(hugging) >= 0.2 - 1e-9
    assert door_offset(centred) <= 0.1 + 1e-9
    # Both still pass: the band only costs more, it never blocks.
    assert centred.length < hugging.length + 0.5


def test_unknown_space_is_traversable_but_costs_more() -> None:
    blocked, unknown = open_grids()
    unknown[0:70, 50:70] = True  # an unknown band in the direct line, known free below
    planner = GridPlanner(PlannerConfig(unknown_cost=10.0))
    path = planner.plan(blocked, unknown, SPEC, np.array([1.0, 1.0]), np.array([1.0, 5.0]))
    assert path is not None
    cells = SPEC.to_cell(path.points)
    assert not bool(unknown[cells[:, 0], cells[:, 1]].any())  # detour through known space
    cheap = GridPlanner(PlannerConfig(unknown_cost=1.0))
    direct = cheap.plan(blocked, unknown, SPEC, np.array([1.0, 1.0]), np.array([1.0, 5.0]))
    assert direct is not None and direct.length == pytest.approx(4.0, abs=0.1)


def test_unreachable_goal_and_budget_give_none() -> None:
    blocked, unknown = open_grids()
    blocked[:, 58:62] = True
    planner = GridPlanner(PlannerConfig())
    assert planner.plan(blocked, unknown, SPEC, np.array([1.0, 1.0]), np.array([1.0, 5.0])) is None
    blocked[:] = False
    tiny = GridPlanner(PlannerConfig(node_budget=5))
    assert tiny.plan(blocked, unknown, SPEC, np.array([1.0, 1.0]), np.array([1.0, 5.0])) is None


def test_goal_on_an_obstacle_snaps_and_goal_radius_stops_early() -> None:
    blocked, unknown = open_grids()
    blocked[40:60, 80:100] = True  # an object 1 m across centred at (2.5, 4.5)
    planner = GridPlanner(PlannerConfig())
    start, goal = np.array([2.5, 1.0]), np.array([2.5, 4.5])
    snapped = planner.plan(blocked, unknown, SPEC, start, goal)
    assert snapped is not None
    assert float(np.linalg.norm(snapped.goal - goal)) <= 0.6
    near = planner.plan(blocked, unknown, SPEC, start, goal, goal_radius=1.5)
    assert near is not None
    assert float(np.linalg.norm(near.goal - goal)) <= 1.5
    assert near.length < snapped.length - 0.3


def test_blocked_start_snaps_to_a_free_cell() -> None:
    blocked, unknown = open_grids()
    blocked[16:24, 16:24] = True  # the agent brushed something: its cell is blocked
    planner = GridPlanner(PlannerConfig())
    path = planner.plan(blocked, unknown, SPEC, np.array([1.0, 1.0]), np.array([3.0, 1.0]))
    assert path is not None
    np.testing.assert_allclose(path.points[0], [1.0, 1.0])
    cells = SPEC.to_cell(path.points[1:])
    assert not bool(blocked[cells[:, 0], cells[:, 1]].any())
    assert float(np.linalg.norm(path.points[1] - path.points[0])) <= 0.3
    far = GridPlanner(PlannerConfig(start_snap_radius_m=0.1))
    assert far.plan(blocked, unknown, SPEC, np.array([1.0, 1.0]), np.array([3.0, 1.0])) is None


def test_cost_field_agrees_with_astar() -> None:
    blocked, unknown = open_grids()
    blocked[0:80, 58:62] = True
    planner = GridPlanner(PlannerConfig())
    start = np.array([1.0, 1.0])
    field = planner.cost_field(blocked, unknown, SPEC, start)
    assert field is not None
    for goal in ([1.0, 5.0], [4.5, 3.0], [2.0, 2.0]):
        path = planner.plan(blocked, unknown, SPEC, start, np.array(goal))
        assert path is not None
        got = float(field.at(np.array([goal]))[0])
        # Fast marching is shorter than 8-connected paths (up to ~8%), never much longer.
        assert 0.9 * path.cost - 0.1 <= got <= path.cost + 0.15
    blocked[:, 58:62] = True
    field = planner.cost_field(blocked, unknown, SPEC, start)
    assert field is not None
    assert math.isinf(float(field.at(np.array([[1.0, 5.0]]))[0]))


def test_navigation_map_plans_inside_a_mapped_room() -> None:
    nav = NavigationMap(HABITAT)
    boxes = [*room_boxes(-2.0, -2.5, 4.0, 2.5), (1.0, -1.0, 0.0, 1.6, 1.0, 0.8)]
    for k in range(12):
        pose = Pose2D(0.0, 0.0, k * math.pi / 6)
        nav.update(render_depth(pose, boxes), pose)
    goal = np.array([3.0, 0.0])  # behind the table, seen from the start
    path = nav.plan(np.zeros(2), goal)
    assert path is not None
    assert all(nav.is_navigable(p) for p in path.points[1:])
    assert float(np.abs(path.points[:, 1]).max()) > 1.0 + 0.18  # went around the table
    costs = nav.path_costs(np.zeros(2), [goal, np.array([-1.5, 0.0]), np.array([9.0, 0.0])])
    assert costs[0] == pytest.approx(path.cost, rel=0.1)
    assert costs[1] == pytest.approx(1.5, abs=0.15)
    assert math.isinf(costs[2])  # behind the wall: the room is closed
    assert nav.plan(np.zeros(2), np.array([9.0, 0.0])) is None
    assert nav.path_costs(np.zeros(2), []).shape == (0,)


def diagonal_corridor() -> tuple[np.ndarray, np.ndarray, GridSpec]:
    """Two rooms joined by a diagonal corridor three map cells wide per row.

    Conservative 2x coarsening keeps only the corridor's diagonal coarse cells, which touch
    at corners only: the coarse grid alone cannot connect the rooms (the failure seen in
    val-mini_0000_1, a door seen at 45 deg, where the agent stopped with frontiers left).
    """
    spec = GridSpec(origin=(0.0, 0.0), resolution=0.05, shape=(80, 80))
    blocked = np.ones(spec.shape, dtype=bool)
    blocked[4:30, 4:30] = False
    blocked[50:76, 50:76] = False
    rr, cc = np.mgrid[0:80, 0:80]
    blocked[(np.abs(rr - cc) <= 1) & (rr >= 20) & (rr <= 60)] = False
    return blocked, np.zeros(spec.shape, dtype=bool), spec


def test_narrow_diagonal_passage_is_planned_on_the_map_grid() -> None:
    blocked, unknown, spec = diagonal_corridor()
    start, goal = np.array([0.5, 0.5]), np.array([3.5, 3.5])
    planner = GridPlanner(PlannerConfig())
    grids = planner.prepare(blocked, unknown, spec)
    coarse = grids.level(2)
    s, g = coarse.cell_of(start), coarse.cell_of(goal)
    assert coarse.labels[s] != coarse.labels[g]  # the coarse grid alone cannot do it
    path = planner.plan(blocked, unknown, spec, start, goal)
    assert path is not None
    cells = spec.to_cell(path.points[1:])
    assert not bool(blocked[cells[:, 0], cells[:, 1]].any())
    assert float(np.linalg.norm(path.goal - goal)) <= 0.05
    # Straight moves along a 3-cell-wide diagonal: about sqrt(2) x 3 m plus the staircase.
    assert 3.0 * math.sqrt(2.0) - 0.1 <= path.length <= 3.0 * 2.0 + 0.1
    costs = planner.path_costs(blocked, unknown, spec, start, np.array([goal, [0.5, 3.5]]))
    # Fast marching on a 4-neighbour stencil is slow along a one-cell staircase.
    assert 0.9 * path.cost <= costs[0] <= 1.25 * path.cost
    assert math.isinf(costs[1])  # a blocked corner of the map: no map-grid cell reaches it


def test_map_grid_fallback_keeps_the_node_budget() -> None:
    blocked, unknown, spec = diagonal_corridor()
    start, goal = np.array([0.5, 0.5]), np.array([3.5, 3.5])
    full = GridPlanner(PlannerConfig()).plan(blocked, unknown, spec, start, goal)
    assert full is not None and full.expanded > 4
    # The map-grid search gets downsample**2 times the coarse budget.
    tight = PlannerConfig(node_budget=(full.expanded - 1) // 4)
    assert GridPlanner(tight).plan(blocked, unknown, spec, start, goal) is None
    enough = PlannerConfig(node_budget=-(-full.expanded // 4))
    assert GridPlanner(enough).plan(blocked, unknown, spec, start, goal) is not None


def test_unknown_space_far_from_known_cells_is_not_traversable() -> None:
    blocked, unknown = open_grids()
    unknown[:, 40:] = True  # everything beyond y = 2 m is unseen
    start, goal = np.array([1.0, 1.0]), np.array([1.0, 5.0])
    planner = GridPlanner(PlannerConfig(unknown_band_m=0.5))
    assert planner.plan(blocked, unknown, SPEC, start, goal) is None
    near = planner.plan(blocked, unknown, SPEC, start, np.array([1.0, 2.4]))
    assert near is not None
    wide = GridPlanner(PlannerConfig(unknown_band_m=5.0))
    assert wide.plan(blocked, unknown, SPEC, start, goal) is not None


def test_blocked_start_snaps_to_the_side_that_reaches_the_goal() -> None:
    """The nearest free cell is a pocket enclosed by inflation; a farther one leads out."""
    blocked, unknown = open_grids()
    blocked[10:30, 10:30] = True  # 0.5 .. 1.5 m
    blocked[19:21, 19:21] = False  # a 0.1 m pocket at (1.0, 1.0)
    start, goal = np.array([1.0, 1.12]), np.array([4.0, 4.0])
    planner = GridPlanner(PlannerConfig(downsample=1))
    grid = planner.prepare(blocked, unknown, SPEC).level(1)
    pocket = grid.free_cells_within(start, 0.5)[0]
    assert 19 <= pocket[0] < 21 and 19 <= pocket[1] < 21  # the nearest is the pocket
    path = planner.plan(blocked, unknown, SPEC, start, goal)
    assert path is not None
    assert float(np.linalg.norm(path.points[1] - start)) <= 0.5
    assert not (0.95 <= path.points[1][0] <= 1.05 and 0.95 <= path.points[1][1] <= 1.05)
    costs = planner.path_costs(blocked, unknown, SPEC, start, np.array([goal]))
    assert math.isfinite(costs[0])


def test_isolated_start_gives_unreachable_costs_not_an_error() -> None:
    # The start's coarse cell has no traversable neighbour (fast marching would find no
    # zero contour): every goal is unreachable.
    spec = GridSpec(origin=(0.0, 0.0), resolution=0.05, shape=(40, 40))
    blocked = np.ones((40, 40), dtype=bool)
    blocked[10:12, 10:12] = False
    blocked[30:38, 30:38] = False
    unknown = np.zeros((40, 40), dtype=bool)
    planner = GridPlanner(PlannerConfig())
    start = spec.to_point(np.array([[10, 10]]))[0]
    goal = spec.to_point(np.array([[34, 34]]))[0]
    costs = planner.path_costs(blocked, unknown, spec, start, goal.reshape(1, 2))
    assert costs.shape == (1,) and np.isinf(costs[0])
