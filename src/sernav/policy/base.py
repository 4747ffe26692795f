"""The agent protocol every sernav agent implements (habitat's Agent, plus a target name).

Agents see observations only: ``rgb``, ``depth`` (normalised as habitat does), ``gps``,
``compass`` and ``objectgoal``. Perception models are handed to the agent at construction;
simulated perception reads ground truth through its own feed, never through the agent.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

from sernav.perception.base import Detector, SemanticResponse
from sernav.types import Observations


@dataclass(frozen=True)
class Perception:
    """The perception models an agent is given: a detector and an image-text scorer."""

    detector: Detector
    semantic: SemanticResponse


@dataclass
class DebugState:
    """What an agent exposes for pictures and failure analysis (never read by the runner
    to decide anything about the episode's outcome)."""

    phase: str
    stop_reason: str | None = None
    extras: dict[str, Any] = field(default_factory=dict)


@runtime_checkable
class Agent(Protocol):
    """``reset(target_name)`` at episode start, then ``act(observations)`` once per step."""

    def reset(self, target_name: str) -> None: ...

    def act(self, observations: Observations) -> int: ...

    def debug_state(self) -> DebugState: ...
