"""Shared fixtures."""

from __future__ import annotations

import pytest
from tests.houses import two_rooms_dict

from sernav.sim.house import House, house_from_dict


@pytest.fixture
def two_rooms() -> House:
    return house_from_dict(two_rooms_dict(), "two_rooms")
