"""habitat-lab tests: stand-in habitat_sim/magnum modules where habitat-sim is missing."""

from __future__ import annotations

from pathlib import Path

import pytest

pytest.importorskip("omegaconf", reason="habitat-lab is not installed (extra 'habitat')")

from tests.habitat import standins

STANDINS = standins.install()
pytest.importorskip("habitat", reason="habitat-lab is not installed (extra 'habitat')")


@pytest.fixture(scope="session")
def split_file() -> Path:
    from sernav.sim.factory import resolve_dataset

    data = resolve_dataset("hm3d-like", "val-mini")
    return data.root / data.split / f"{data.split}.json.gz"
