"""ObjectNav measures against hand-computed trajectories (habitat-lab definitions)."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from sernav.sim.metrics import MeasureState, ObjectNavMeasures

GOAL = (5.0, 0.0, 0.0)


def euclid_to_goal(p: tuple[float, float, float]) -> float:
    return math.dist(p, GOAL)


def run(path: list[tuple[float, float, float]], stop: bool, success_distance: float = 0.2):
    m = ObjectNavMeasures(euclid_to_goal, success_distance)
    m.reset(MeasureState(path[0], called_stop=False))
    for i, p in enumerate(path[1:], start=1):
        m.update(MeasureState(p, called_stop=stop and i == len(path) - 1))
    return m.values(), m


def test_straight_success_has_spl_one() -> None:
    path = [(x * 0.25, 0.0, 0.0) for x in range(20)]  # ends at 4.75 m: 0.25 m from the goal
    path.append((4.9, 0.0, 0.0))
    values, _ = run(path, stop=True)
    assert values["distance_to_goal"] == pytest.approx(0.1)
    assert values["success"] == 1.0
    assert values["spl"] == pytest.approx(1.0)
    assert values["soft_spl"] == pytest.approx(1.0 - 0.1 / 5.0)


def test_detour_spl_is_ratio_of_start_distance_to_path() -> None:
    # Start 5 m from the goal, walk 3 m sideways, back, then straight: path 11 m.
    path = [(0.0, 0.0, 0.0), (0.0, 0.0, 3.0), (0.0, 0.0, 0.0), (4.9, 0.0, 0.0)]
    values, m = run(path, stop=True)
    assert m.spl.path_length == pytest.approx(3 + 3 + 4.9)
    assert values["spl"] == pytest.approx(5.0 / 10.9)
    assert values["soft_spl"] == pytest.approx((1 - 0.1 / 5.0) * 5.0 / 10.9)


def test_success_distance_is_strict() -> None:
    # Exactly at the success distance is a failure (habitat uses d < success_distance).
    # A tie must be exact, so the geodesic is given as a function with an exact 0.2.
    m = ObjectNavMeasures(lambda p: 0.2 if p[0] > 1 else 5.0, 0.2)
    m.reset(MeasureState((0.0, 0.0, 0.0), False))
    m.update(MeasureState((4.8, 0.0, 0.0), True))
    assert m.values()["success"] == 0.0


def test_no_stop_means_no_success_but_soft_spl_counts_progress() -> None:
    values, _ = run([(0.0, 0.0, 0.0), (2.5, 0.0, 0.0)], stop=False)
    assert values["success"] == 0.0
    assert values["spl"] == 0.0
    assert values["soft_spl"] == pytest.approx(0.5)


def test_stop_far_away_fails_and_moving_away_gives_zero_soft_spl() -> None:
    values, _ = run([(0.0, 0.0, 0.0), (-1.0, 0.0, 0.0)], stop=True)
    assert values["success"] == 0.0
    assert values["soft_spl"] == 0.0


@given(
    st.lists(st.tuples(st.floats(-10, 10), st.floats(-10, 10)), min_size=2, max_size=30),
    st.booleans(),
)
def test_measure_bounds(points: list[tuple[float, float]], stop: bool) -> None:
    path = [(0.5, 0.0, 0.5)] + [(x, 0.0, z) for x, z in points]
    values, m = run(path, stop=stop)
    assert 0.0 <= values["spl"] <= values["success"]
    assert 0.0 <= values["soft_spl"] <= 1.0
    if values["success"]:
        assert values["soft_spl"] <= values["spl"] + 1e-12
    assert m.spl.path_length >= math.dist(path[0], path[-1]) - 1e-9
