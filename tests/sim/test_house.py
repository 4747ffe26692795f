"""The house format: parsing, round trips, derived walls with door openings, errors."""

from __future__ import annotations

import json

import pytest
from hypothesis import given
from hypothesis import strategies as st
from shapely.geometry import Polygon
from tests.houses import two_rooms_dict

from sernav.errors import ConfigError
from sernav.sim.house import (
    House,
    house_from_dict,
    house_to_dict,
    load_house,
    rectangles_of,
    save_house,
    structural_elements,
)


def test_round_trip_through_file(tmp_path, two_rooms: House) -> None:
    save_house(two_rooms, tmp_path / "h.json.gz")
    again = load_house(tmp_path / "h.json.gz")
    assert again == two_rooms
    assert house_to_dict(again) == house_to_dict(two_rooms)


def test_hand_written_conveniences(two_rooms: House) -> None:
    sofa = two_rooms.objects[0]
    assert sofa.id == 1 and two_rooms.objects[1].id == 2
    assert sofa.box.bottom == pytest.approx(0.0)
    assert sofa.box.center == pytest.approx((2.0, 0.425, 1.0))
    assert two_rooms.doors[0].rooms == (0, 1)
    assert two_rooms.room_at(1.0, 1.0) == 0 and two_rooms.room_at(11.0, 1.0) == 1


def _walls_covering(house: House, x: float, z: float, y: float) -> int:
    count = 0
    for e in structural_elements(house, 100):
        if e.category != "wall":
            continue
        (x0, y0, z0), (x1, y1, z1) = e.box.aabb()
        if x0 <= x <= x1 and z0 <= z <= z1 and y0 <= y <= y1:
            count += 1
    return count


def test_door_opening_is_cut_with_a_lintel(two_rooms: House) -> None:
    assert _walls_covering(two_rooms, 8.0, 3.0, 1.0) == 0  # in the door opening
    assert _walls_covering(two_rooms, 8.0, 3.0, 2.3) == 1  # the lintel above it
    assert _walls_covering(two_rooms, 8.0, 1.0, 1.0) == 1  # the wall beside it
    assert _walls_covering(two_rooms, 4.0, 3.0, 1.0) == 0  # inside a room


def test_shared_wall_is_built_once() -> None:
    house = house_from_dict(two_rooms_dict(door=False), "x")
    assert _walls_covering(house, 8.0, 3.0, 1.0) == 1


def test_floors_cover_each_room_exactly(two_rooms: House) -> None:
    floors = [e for e in structural_elements(two_rooms, 10) if e.category == "floor"]
    assert sum(f.box.size[0] * f.box.size[2] for f in floors) == pytest.approx(8 * 6 + 4 * 6)


@given(st.floats(2, 10), st.floats(2, 10), st.floats(0.2, 0.8), st.floats(0.2, 0.8))
def test_rectangles_of_an_l_shape_partition_it(w: float, h: float, fx: float, fz: float) -> None:
    cut_x, cut_z = w * fx, h * fz
    poly = Polygon([(0, 0), (w, 0), (w, cut_z), (cut_x, cut_z), (cut_x, h), (0, h)])
    rects = rectangles_of(poly)
    assert sum((x1 - x0) * (z1 - z0) for x0, z0, x1, z1 in rects) == pytest.approx(poly.area)
    for x0, z0, x1, z1 in rects:
        assert poly.buffer(1e-6).contains(Polygon([(x0, z0), (x1, z0), (x1, z1), (x0, z1)]))


def test_malformed_files_give_one_line_errors(tmp_path) -> None:
    bad = two_rooms_dict()
    del bad["objects"][0]["size"]
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(bad))
    with pytest.raises(ConfigError) as err:
        load_house(path)
    assert "bad.json" in str(err.value) and "\n" not in str(err.value)

    path.write_text("{not json")
    with pytest.raises(ConfigError, match="invalid JSON"):
        load_house(path)

    bad = two_rooms_dict()
    bad["doors"] = [{"center": [4.0, 3.0]}]  # in the middle of a room
    with pytest.raises(ConfigError, match=r"doors\.0"):
        house_from_dict(bad, "h.yaml")
