"""Simulated perception: a noisy open-vocabulary detector and ITM proxy over ground truth."""

from __future__ import annotations

from sernav.perception.simulated.detector import (
    DetectionTruth,
    SimulatedDetector,
    TracedDetection,
)
from sernav.perception.simulated.factory import make_simulated_perception
from sernav.perception.simulated.feed import GroundTruthFeed, SimulatorFrame
from sernav.perception.simulated.itm import SimulatedITM

__all__ = [
    "DetectionTruth",
    "GroundTruthFeed",
    "SimulatedDetector",
    "SimulatedITM",
    "SimulatorFrame",
    "TracedDetection",
    "make_simulated_perception",
]
