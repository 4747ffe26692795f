"""Adapters for real perception models (optional extras ``models`` and ``yolo``).

Nothing here imports torch, transformers or onnxruntime until a model is built:
:func:`build_model_perception` reads a :class:`ModelPerceptionConfig` (a YAML file with a
``perception:`` section, see :mod:`sernav.perception.models.config`) and loads the models
from local paths. See docs/real-models.md.
"""

from __future__ import annotations

from sernav.perception.models.config import (
    ModelPerceptionConfig,
    load_model_perception_config,
    parse_model_perception,
)
from sernav.perception.models.factory import build_model_perception

__all__ = [
    "ModelPerceptionConfig",
    "build_model_perception",
    "load_model_perception_config",
    "parse_model_perception",
]
