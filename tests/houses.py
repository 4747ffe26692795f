"""Small hand-written houses in the documented house format, shared by tests."""

from __future__ import annotations

from typing import Any


def two_rooms_dict(door: bool = True) -> dict[str, Any]:
    """A 8 x 6 m living room west of a 4 x 6 m kitchen, a 0.9 m door at z = 3."""
    return {
        "id": "two_rooms",
        "rooms": [
            {"type": "living_room", "rect": [0, 0, 8, 6]},
            {"type": "kitchen", "rect": [8, 0, 12, 6]},
        ],
        "doors": [{"center": [8, 3], "width": 0.9}] if door else [],
        "objects": [
            {"category": "sofa", "position": [2.0, 1.0], "size": [2.0, 0.85, 0.9]},
            {"category": "chair", "position": [10.5, 4.5], "size": [0.5, 0.9, 0.5]},
        ],
    }
