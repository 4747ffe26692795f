"""Typed configuration of real perception models (``sernav eval --perception FILE``).

A perception file is YAML with one top-level key ``perception``::

    perception:
      detector: grounding_dino   # grounding_dino | owlv2 | yolo_onnx | yolo_ultralytics | paper
      weights: weights/grounding-dino-tiny   # local folder (transformers) or file (.onnx, .pt)
      device: cuda                    # cpu | cuda
      segmenter: {kind: sam, weights: weights/sam-vit-base}   # sam | mobile_sam | box
      semantic: {kind: blip2_itm, weights: weights/blip2-itm-vit-g}  # blip2_itm | none

``detector: paper`` is the paper's combined pipeline: the ``yolo`` section's detector for the
labels that are COCO classes and the open-vocabulary model (``weights`` is then the
GroundingDINO folder) for the rest. Relative paths are resolved against the file's folder.
Nothing is ever downloaded: every ``weights`` must exist on disk.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Literal

from pydantic import Field, model_validator

from sernav.config import StrictModel, read_yaml, validate_model
from sernav.errors import ConfigError

DetectorKind = Literal["grounding_dino", "owlv2", "yolo_onnx", "yolo_ultralytics", "paper"]
Device = Literal["cpu", "cuda"]


class YoloConfig(StrictModel):
    """A closed-set YOLO detector (YOLOv8-style export) used alone or inside ``paper``."""

    backend: Literal["onnx", "ultralytics"] = "onnx"
    weights: Path | None = None
    #: Class names in the model's output order (default: the 80 COCO classes).
    classes: list[str] | None = None
    confidence: float = Field(default=0.25, ge=0.0, le=1.0)
    nms_iou: float = Field(default=0.5, gt=0.0, le=1.0)
    #: Square network input size used when the ONNX graph has a dynamic input shape.
    input_size: int = Field(default=640, ge=32)


class SegmenterConfig(StrictModel):
    """Masks for detected boxes: SAM (transformers), MobileSAM, or the filled box."""

    kind: Literal["sam", "mobile_sam", "box"] = "box"
    weights: Path | None = None
    #: MobileSAM / segment-anything model type (``vit_t`` for MobileSAM).
    model_type: str = "vit_t"

    @model_validator(mode="after")
    def _needs_weights(self) -> SegmenterConfig:
        if self.kind != "box" and self.weights is None:
            raise ValueError(f"segmenter '{self.kind}' needs 'weights'")
        return self


class SemanticConfig(StrictModel):
    """The image-text score of the value map (BLIP-2 image-text matching)."""

    kind: Literal["blip2_itm", "none"] = "none"
    weights: Path | None = None
    #: ``itm``: matching-head probability; ``itc``: cosine similarity clipped to [0, 1].
    head: Literal["itm", "itc"] = "itm"
    #: VLFM's prompt; ``{target}`` is replaced by the target's prompt text.
    prompt: str = "Seems like there is a {target} ahead."

    @model_validator(mode="after")
    def _needs_weights(self) -> SemanticConfig:
        if self.kind != "none" and self.weights is None:
            raise ValueError(f"semantic '{self.kind}' needs 'weights'")
        if "{target}" not in self.prompt:
            raise ValueError("semantic prompt must contain '{target}'")
        return self


class ModelPerceptionConfig(StrictModel):
    """Which real models an agent is given, and where their weights are."""

    detector: DetectorKind
    #: Detector weights; for ``paper`` the open-vocabulary (GroundingDINO) model.
    weights: Path | None = None
    device: Device = "cpu"
    #: Open-vocabulary detectors: minimum label score of a kept box.
    box_threshold: float = Field(default=0.35, ge=0.0, le=1.0)
    #: Boxes of one label overlapping more than this are suppressed (1.0: no NMS).
    nms_iou: float = Field(default=0.5, gt=0.0, le=1.0)
    #: Largest number of boxes returned per frame (best first).
    max_detections: int = Field(default=50, ge=1)
    yolo: YoloConfig = YoloConfig()
    segmenter: SegmenterConfig = SegmenterConfig()
    semantic: SemanticConfig = SemanticConfig()
    #: Text a model is prompted with for a sernav category (default: the name with spaces).
    prompts: dict[str, str] = Field(default_factory=dict)

    @model_validator(mode="after")
    def _check_weights(self) -> ModelPerceptionConfig:
        if self.detector in ("yolo_onnx", "yolo_ultralytics"):
            if self.weights is None and self.yolo.weights is None:
                raise ValueError(f"detector '{self.detector}' needs 'weights'")
        elif self.weights is None:
            raise ValueError(f"detector '{self.detector}' needs 'weights'")
        if self.detector == "paper" and self.yolo.weights is None:
            raise ValueError("detector 'paper' needs 'yolo.weights' (the COCO detector)")
        return self

    def yolo_settings(self) -> YoloConfig:
        """The YOLO section, with ``weights``/backend taken from the top level for the
        stand-alone YOLO detectors."""
        if self.detector == "yolo_onnx":
            return self.yolo.model_copy(
                update={"backend": "onnx", "weights": self.weights or self.yolo.weights}
            )
        if self.detector == "yolo_ultralytics":
            return self.yolo.model_copy(
                update={"backend": "ultralytics", "weights": self.weights or self.yolo.weights}
            )
        return self.yolo

    def resolved(self, base: Path) -> ModelPerceptionConfig:
        """Copy with every relative weights path made relative to ``base``."""

        def fix(p: Path | None) -> Path | None:
            return p if p is None or p.is_absolute() else base / p

        return self.model_copy(
            update={
                "weights": fix(self.weights),
                "yolo": self.yolo.model_copy(update={"weights": fix(self.yolo.weights)}),
                "segmenter": self.segmenter.model_copy(
                    update={"weights": fix(self.segmenter.weights)}
                ),
                "semantic": self.semantic.model_copy(
                    update={"weights": fix(self.semantic.weights)}
                ),
            }
        )


class _PerceptionFile(StrictModel):
    perception: ModelPerceptionConfig


def parse_model_perception(data: Any, source: str, base: Path) -> ModelPerceptionConfig:
    """Validate a parsed perception file; relative paths resolve against ``base``."""
    if isinstance(data, dict) and "perception" not in data:
        raise ConfigError(f"{source}: field 'perception' is missing (the file's top-level key)")
    return validate_model(_PerceptionFile, data, source).perception.resolved(base)


def load_model_perception_config(path: Path) -> ModelPerceptionConfig:
    """Read a perception YAML file (see the module docstring)."""
    path = Path(path)
    return parse_model_perception(read_yaml(path), str(path), path.resolve().parent)
