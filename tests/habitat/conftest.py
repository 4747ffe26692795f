"""habitat-lab tests: stand-in habitat_sim/magnum modules where habitat-sim is missing.

Test modules skip themselves (``pytest.importorskip("habitat")``) where habitat-lab is not
installed; the stand-ins are installed first so that import can succeed without habitat-sim.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest
from tests.habitat import standins

if importlib.util.find_spec("habitat") is not None:
    standins.install()

HABITAT_MISSING = "habitat-lab is not installed (extra 'habitat')"


@pytest.fixture(scope="session")
def split_file() -> Path:
    from sernav.sim.factory import resolve_dataset

    data = resolve_dataset("hm3d-like", "val-mini")
    return data.root / data.split / f"{data.split}.json.gz"
