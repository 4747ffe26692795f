"""The initial 360 degree look-around (VLFM / ApexNav start every episode with it)."""

from __future__ import annotations

from sernav.types import Action


def spin_actions(turns: int = 12, direction: Action = Action.TURN_LEFT) -> list[Action]:
    """``turns`` turns of 30 deg in ``direction`` (12 = one full circle)."""
    if direction not in (Action.TURN_LEFT, Action.TURN_RIGHT):
        raise ValueError(f"spin direction must be TURN_LEFT or TURN_RIGHT, not {direction.name}")
    if turns < 0:
        raise ValueError(f"spin turns must be >= 0, not {turns}")
    return [direction] * turns
