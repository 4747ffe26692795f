"""Navigable grid and geodesic distances."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.houses import two_rooms_dict

from sernav.sim.catalog import load_catalog
from sernav.sim.house import House, house_from_dict
from sernav.sim.navmesh import NavGrid
from sernav.sim.scene import Scene


@pytest.fixture(scope="module")
def grid() -> NavGrid:
    return NavGrid.from_scene(Scene(house_from_dict(two_rooms_dict(), "h"), load_catalog()))


@pytest.fixture(scope="module")
def open_field(grid: NavGrid):
    return grid.geodesic_field(np.array([[6.0, 3.0]]))


@settings(max_examples=60, deadline=None)
@given(st.floats(3.5, 7.5), st.floats(0.5, 5.5))
def test_geodesic_is_within_two_percent_of_euclidean_in_open_space(open_field, x, z) -> None:
    euclid = math.hypot(x - 6.0, z - 3.0)
    if euclid < 0.3:
        return
    geo = open_field.at(x, z)
    assert euclid - 1e-6 <= geo <= euclid * 1.02 + 0.01


def test_geodesic_goes_through_the_door(open_field) -> None:
    # (10, 0.5) is behind the shared wall: the path must bend through the door at z in
    # [2.55 + r, 3.45 - r]; the shortest such path touches the door's edge at z = 2.73.
    bend = math.hypot(8.0 - 6.0, 2.73 - 3.0) + math.hypot(10.0 - 8.0, 0.5 - 2.73)
    geo = open_field.at(10.0, 0.5)
    assert geo > math.hypot(4.0, 2.5) + 0.1
    assert geo == pytest.approx(bend, rel=0.03)


def test_without_a_door_the_kitchen_is_unreachable() -> None:
    house: House = house_from_dict(two_rooms_dict(door=False), "h")
    grid = NavGrid.from_scene(Scene(house, load_catalog()))
    field = grid.geodesic_field(np.array([[6.0, 3.0]]))
    assert math.isinf(field.at(10.0, 3.0))
    assert grid.components()[1] == 2


def test_agent_radius_keeps_clear_of_walls_and_objects(grid: NavGrid) -> None:
    assert grid.is_navigable(4.0, 3.0)
    assert not grid.is_navigable(0.1, 3.0)  # 0.1 m from the outer wall line
    assert grid.is_navigable(0.30, 3.0)  # wall face at 0.05 + radius 0.18 = 0.23
    # The sofa covers x in [1, 3], z in [0.55, 1.45]; its edge is blocked, 0.25 m off is free.
    assert not grid.is_navigable(2.0, 1.5)
    assert grid.is_navigable(2.0, 1.7)
    assert grid.segment_navigable((6.0, 3.0), (10.0, 3.0))  # straight through the door
    assert not grid.segment_navigable((6.0, 1.0), (10.0, 1.0))
