"""Closed-set YOLO detectors: a YOLOv8-style ONNX export through ONNX Runtime, or
ultralytics where it is installed.

ONNX decode (YOLOv8 / v11 detection head, no objectness): the output is ``(1, 4 + C, N)``
(or ``(1, N, 4 + C)``) with ``(cx, cy, w, h)`` in network pixels followed by ``C`` class
scores; a segmentation export's extra mask coefficients after the class scores are ignored.
The input is RGB, ``/255``, letterboxed (aspect kept, grey 114 padding, centred). Only the
classes that answer a queried label are decoded; NMS runs per class; a class that answers
several labels (``sofa`` and ``couch``) yields one detection per label.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import cv2
import numpy as np
from numpy.typing import NDArray

from sernav.errors import ConfigError
from sernav.perception.models.boxes import (
    BoxSet,
    FloatArray,
    Letterbox,
    batched_nms,
    clip_boxes,
    cxcywh_to_xyxy,
)
from sernav.perception.models.imaging import Normalization, to_blob
from sernav.perception.models.labels import COCO_CLASSES, class_to_labels
from sernav.perception.models.runtime import local_weights, require, torch_device

_UNIT = Normalization((0.0, 0.0, 0.0), (1.0, 1.0, 1.0))


def letterbox_image(rgb: NDArray[np.uint8], box: Letterbox) -> NDArray[np.uint8]:
    """The letterboxed ``(size_h, size_w, 3)`` uint8 network image (grey 114 padding)."""
    h, w = rgb.shape[:2]
    img = rgb
    if (box.new_h, box.new_w) != (h, w):
        img = np.asarray(
            cv2.resize(rgb, (box.new_w, box.new_h), interpolation=cv2.INTER_LINEAR), np.uint8
        )
    bottom = box.size_h - box.new_h - box.pad_y
    right = box.size_w - box.new_w - box.pad_x
    out = cv2.copyMakeBorder(
        img, box.pad_y, bottom, box.pad_x, right, cv2.BORDER_CONSTANT, value=(114, 114, 114)
    )
    return np.asarray(out, dtype=np.uint8)


def decode_yolo(
    output: NDArray[np.float32],
    num_classes: int,
    wanted: dict[int, list[str]],
    box: Letterbox,
    height: int,
    width: int,
    confidence: float,
    nms_iou: float,
) -> BoxSet:
    """A YOLOv8-style head output -> boxes of the wanted classes in image pixels."""
    pred = np.asarray(output, dtype=np.float32)
    if pred.ndim == 3:
        pred = pred[0]
    if pred.ndim != 2:
        raise ValueError(f"YOLO output must be (1, 4+C, N), got {output.shape}")
    channels = 4 + num_classes
    rows, cols = pred.shape
    if rows >= channels and (cols < channels or rows <= cols):
        pred = pred.T  # (4 + C, N) -> (N, 4 + C): the usual export, N anchors > channels
    elif cols < channels:
        raise ValueError(
            f"YOLO output {output.shape} has fewer than 4 + {num_classes} channels "
            "(check yolo.classes)"
        )
    if not wanted:
        return BoxSet.empty()
    cls_ids = np.array(sorted(wanted), dtype=np.intp)
    scores = pred[:, 4 + cls_ids]
    best = scores.argmax(axis=1)
    conf = scores[np.arange(len(best)), best]
    keep = np.flatnonzero(conf >= confidence)
    if len(keep) == 0:
        return BoxSet.empty()
    xyxy = clip_boxes(box.to_image(cxcywh_to_xyxy(pred[keep, :4])), height, width)
    conf = conf[keep]
    cls = cls_ids[best[keep]]
    order = batched_nms(xyxy, conf, cls, nms_iou)
    boxes: list[FloatArray] = []
    out_scores: list[float] = []
    labels: list[str] = []
    for i in order:
        for label in wanted[int(cls[i])]:
            boxes.append(xyxy[i])
            out_scores.append(float(conf[i]))
            labels.append(label)
    return BoxSet(
        np.array(boxes, dtype=np.float32).reshape(-1, 4),
        np.clip(np.array(out_scores, dtype=np.float32), 0.0, 1.0),
        tuple(labels),
    )


@dataclass
class YoloInputs:
    height: int
    width: int
    letterbox: Letterbox
    blob: NDArray[np.float32]
    wanted: dict[int, list[str]]


class YoloOnnxDetector:
    """A YOLOv8-style ``.onnx`` export run by ONNX Runtime (CPU, or CUDA provider)."""

    WHAT = "YOLO (ONNX Runtime)"

    def __init__(
        self,
        weights: Path,
        device: str = "cpu",
        classes: Sequence[str] | None = None,
        confidence: float = 0.25,
        nms_iou: float = 0.5,
        max_detections: int = 50,
        input_size: int = 640,
    ) -> None:
        ort = require("onnxruntime", self.WHAT)
        path = local_weights(weights, "yolo.weights", folder=False)
        providers = ["CPUExecutionProvider"]
        if device == "cuda":
            if "CUDAExecutionProvider" not in ort.get_available_providers():
                raise ConfigError(
                    "perception: field 'device': cuda requested but onnxruntime has no "
                    "CUDAExecutionProvider (pip install onnxruntime-gpu)"
                )
            providers = ["CUDAExecutionProvider", "CPUExecutionProvider"]
        try:
            self._session = ort.InferenceSession(str(path), providers=providers)
        except Exception as exc:  # onnxruntime raises its own exception types
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
            raise ConfigError(f"{self.WHAT}: cannot load {path}: {first}") from exc
        inp = self._session.get_inputs()[0]
        self._input_name = str(inp.name)
        shape = list(inp.shape)
        if len(shape) != 4:
            raise ConfigError(f"{self.WHAT}: {path}: input must be NCHW, got shape {shape}")
        h, w = shape[2], shape[3]
        self.size_h = h if isinstance(h, int) and h > 0 else input_size
        self.size_w = w if isinstance(w, int) and w > 0 else input_size
        self.classes = tuple(classes) if classes is not None else COCO_CLASSES
        self.confidence = confidence
        self.nms_iou = nms_iou
        self.max_detections = max_detections
        self._wanted: dict[tuple[str, ...], dict[int, list[str]]] = {}
        self._boxes: dict[tuple[int, int], Letterbox] = {}

    def answers(self, labels: Sequence[str]) -> tuple[str, ...]:
        """The labels this detector can detect (those that map to one of its classes)."""
        wanted = class_to_labels(labels, self.classes)
        return tuple(label for label in labels if any(label in v for v in wanted.values()))

    def prepare(self, rgb: NDArray[np.uint8], labels: tuple[str, ...]) -> YoloInputs:
        h, w = rgb.shape[:2]
        box = self._boxes.get((h, w))
        if box is None:
            box = Letterbox.fit(h, w, self.size_h, self.size_w)
            self._boxes[(h, w)] = box
        wanted = self._wanted.get(labels)
        if wanted is None:
            wanted = class_to_labels(labels, self.classes)
            self._wanted[labels] = wanted
        blob = to_blob(letterbox_image(rgb, box), _UNIT)[None]
        return YoloInputs(h, w, box, blob, wanted)

    def forward(self, inputs: YoloInputs) -> NDArray[np.float32]:
        out: NDArray[np.float32] = self._session.run(None, {self._input_name: inputs.blob})[0]
        return out

    def decode(self, inputs: YoloInputs, output: NDArray[np.float32]) -> BoxSet:
        found = decode_yolo(
            output,
            len(self.classes),
            inputs.wanted,
            inputs.letterbox,
            inputs.height,
            inputs.width,
            self.confidence,
            self.nms_iou,
        )
        return found.best(self.max_detections)

    def detect_boxes(self, rgb: NDArray[np.uint8], labels: tuple[str, ...]) -> BoxSet:
        inputs = self.prepare(rgb, labels)
        if not inputs.wanted:
            return BoxSet.empty()
        return self.decode(inputs, self.forward(inputs))


class UltralyticsDetector:
    """A YOLO model loaded by ultralytics (``.pt`` or any format it reads; needs a working
    torchvision). Class names come from the model."""

    WHAT = "YOLO (ultralytics)"

    def __init__(
        self,
        weights: Path,
        device: str = "cpu",
        confidence: float = 0.25,
        nms_iou: float = 0.5,
        max_detections: int = 50,
    ) -> None:
        ultralytics = require("ultralytics", self.WHAT)
        path = local_weights(weights, "yolo.weights", folder=False)
        torch_device(device)
        self._device = device
        try:
            self._model: Any = ultralytics.YOLO(str(path))
        except Exception as exc:  # ultralytics raises many exception types
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
            raise ConfigError(f"{self.WHAT}: cannot load {path}: {first}") from exc
        names = self._model.names
        self.classes = tuple(str(names[i]) for i in sorted(names))
        self.confidence = confidence
        self.nms_iou = nms_iou
        self.max_detections = max_detections

    def answers(self, labels: Sequence[str]) -> tuple[str, ...]:
        wanted = class_to_labels(labels, self.classes)
        return tuple(label for label in labels if any(label in v for v in wanted.values()))

    def detect_boxes(self, rgb: NDArray[np.uint8], labels: tuple[str, ...]) -> BoxSet:
        wanted = class_to_labels(labels, self.classes)
        if not wanted:
            return BoxSet.empty()
        results = self._model.predict(
            source=np.ascontiguousarray(rgb[:, :, ::-1]),  # ultralytics reads arrays as BGR
            conf=self.confidence,
            iou=self.nms_iou,
            classes=sorted(wanted),
            max_det=self.max_detections,
            device=self._device,
            verbose=False,
        )
        boxes = results[0].boxes
        xyxy = boxes.xyxy.cpu().numpy().astype(np.float32).reshape(-1, 4)
        conf = boxes.conf.cpu().numpy().astype(np.float32).reshape(-1)
        cls = boxes.cls.cpu().numpy().astype(np.intp).reshape(-1)
        h, w = rgb.shape[:2]
        xyxy = clip_boxes(xyxy, h, w)
        out_b: list[FloatArray] = []
        out_s: list[float] = []
        out_l: list[str] = []
        for b, s, c in zip(xyxy, conf, cls, strict=True):
            for label in wanted.get(int(c), []):
                out_b.append(b)
                out_s.append(float(s))
                out_l.append(label)
        found = BoxSet(
            np.array(out_b, dtype=np.float32).reshape(-1, 4),
            np.clip(np.array(out_s, dtype=np.float32), 0.0, 1.0),
            tuple(out_l),
        )
        return found.best(self.max_detections)
