"""Procedural ProcTHOR-like houses for the embedded simulator.

``generate_house(config, seed, house_id, catalog=None) -> House`` builds a room program, an
outline with cut corners, a floorplan by constrained room growth, doors along a spanning tree
of adjacent rooms (plus loops), and furniture by room priors and semantic groups.
"""

from sernav.sim.generator.config import (
    DoorConfig,
    FloorplanConfig,
    FurnitureConfig,
    HouseGenConfig,
    ProgramConfig,
)
from sernav.sim.generator.floorplan import GenerationError
from sernav.sim.generator.house_gen import generate_house

__all__ = [
    "DoorConfig",
    "FloorplanConfig",
    "FurnitureConfig",
    "GenerationError",
    "HouseGenConfig",
    "ProgramConfig",
    "generate_house",
]
