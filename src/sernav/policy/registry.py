"""Agent construction by name: ``frontier``, ``vlfm``, ``apexnav``, ``sernav``."""

from __future__ import annotations

import functools
from dataclasses import dataclass

from sernav.errors import ConfigError
from sernav.geometry import CameraIntrinsics
from sernav.policy.apexnav import ApexNavAgent, ApexNavParams
from sernav.policy.base import Agent, Perception
from sernav.policy.config import AgentConfig
from sernav.policy.frontier import FrontierAgent
from sernav.policy.navigation import NavigationParams
from sernav.policy.sernav.agent import SerNavAgent, SerNavAgentParams
from sernav.policy.sernav.decision import SerNavParams
from sernav.policy.sernav.relations import RelationSet, load_relations
from sernav.policy.vlfm import VlfmAgent, VlfmParams

AGENTS = ("frontier", "vlfm", "apexnav", "sernav")


@dataclass(frozen=True)
class SensorSpec:
    """What an agent must know of its sensors (from the env or the Habitat config)."""

    intrinsics: CameraIntrinsics
    min_depth: float
    max_depth: float
    camera_height: float


@functools.lru_cache(maxsize=16)
def _relations(source: str, vocabulary: str) -> RelationSet:
    """A relation set, parsed and validated once per process (agents only read it)."""
    return load_relations(source, vocabulary)


def build_agent(
    config: AgentConfig, perception: Perception, sensors: SensorSpec, vocabulary: str
) -> Agent:
    """A fresh agent for one episode; ``vocabulary`` ("hm3d" / "mp3d") names the goal set."""
    base = NavigationParams()
    mapping = base.mapping.model_copy(update={"camera_height": sensors.camera_height})
    params = base.model_copy(update={"mapping": mapping})
    intr, lo, hi = sensors.intrinsics, sensors.min_depth, sensors.max_depth
    if config.name == "frontier":
        return FrontierAgent(perception, intr, params, lo, hi)
    if config.name == "vlfm":
        return VlfmAgent(perception, intr, params, VlfmParams(), lo, hi)
    if config.name == "apexnav":
        return ApexNavAgent(perception, intr, params, ApexNavParams(), lo, hi, vocabulary)
    if config.name == "sernav":
        relations = _relations(config.relations, vocabulary)
        decision = SerNavParams(radius=config.radius, theta=config.theta)
        agent_params = SerNavAgentParams(decision=decision)
        return SerNavAgent(
            perception, intr, params, agent_params, relations, config.variant, lo, hi
        )
    raise ConfigError(f"agent '{config.name}' is not available (available: {', '.join(AGENTS)})")
