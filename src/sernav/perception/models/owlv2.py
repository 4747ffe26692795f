"""OWLv2 (and OWL-ViT) through ``transformers`` (``Owlv2ForObjectDetection``).

OWLv2's processor pads the image at the bottom/right to a square (black), resizes the
square to the model's input size and predicts boxes relative to the padded square; each
box's score for a query is the sigmoid of its logit. Every box takes its best queried label
and is kept when that score reaches ``box_threshold``; NMS per label follows.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.special import expit

from sernav.perception.models.boxes import (
    BoxSet,
    batched_nms,
    clip_boxes,
    cxcywh_to_xyxy,
    label_groups,
)
from sernav.perception.models.imaging import Normalization, resize, to_blob
from sernav.perception.models.labels import prompt_text
from sernav.perception.models.runtime import load_pretrained, local_weights, require, torch_device

WHAT = "OWLv2"


@dataclass
class OwlInputs:
    height: int
    width: int
    pixel_values: Any
    labels: tuple[str, ...]
    text: Any


def decode_owl(
    logits: NDArray[np.float32],
    boxes_cxcywh: NDArray[np.float32],
    labels: tuple[str, ...],
    height: int,
    width: int,
    box_threshold: float,
) -> BoxSet:
    """``(boxes, queries)`` logits and boxes relative to the padded square -> image boxes."""
    probs = expit(logits.astype(np.float32))
    best = probs.argmax(axis=1)
    conf = probs[np.arange(len(best)), best]
    keep = np.flatnonzero(conf >= box_threshold)
    if len(keep) == 0:
        return BoxSet.empty()
    side = float(max(height, width))
    xyxy = cxcywh_to_xyxy(boxes_cxcywh[keep]) * np.float32(side)
    return BoxSet(
        clip_boxes(xyxy, height, width),
        conf[keep].astype(np.float32),
        tuple(labels[int(i)] for i in best[keep]),
    )


class Owlv2Detector:
    """Open-vocabulary boxes from a local OWLv2 folder (``save_pretrained`` layout)."""

    def __init__(
        self,
        weights: Path,
        device: str = "cpu",
        box_threshold: float = 0.35,
        nms_iou: float = 0.5,
        max_detections: int = 50,
        prompts: Mapping[str, str] | None = None,
    ) -> None:
        transformers = require("transformers", WHAT)
        self._torch = require("torch", WHAT)
        path = local_weights(weights, "weights", folder=True)
        self._device = torch_device(device)
        model = load_pretrained(transformers.Owlv2ForObjectDetection, path, WHAT)
        self._model = model.to(self._device).eval()
        self._tokenizer = load_pretrained(transformers.AutoTokenizer, path, WHAT)
        processor = load_pretrained(transformers.Owlv2ImageProcessorPil, path, WHAT)
        self._side = int(processor.size.height)
        if int(processor.size.width) != self._side:
            raise ValueError(f"{WHAT}: non-square input size {processor.size} is not supported")
        self._norm = Normalization.of(processor.image_mean, processor.image_std)
        self.box_threshold = box_threshold
        self.nms_iou = nms_iou
        self.max_detections = max_detections
        self._prompts = dict(prompts or {})
        self._text: dict[tuple[str, ...], Any] = {}

    def text_inputs(self, labels: tuple[str, ...]) -> Any:
        cached = self._text.get(labels)
        if cached is None:
            texts = [prompt_text(label, self._prompts) for label in labels]
            cached = self._tokenizer(
                texts, padding="max_length", truncation=True, max_length=16, return_tensors="pt"
            ).to(self._device)
            self._text[labels] = cached
        return cached

    def prepare(self, rgb: NDArray[np.uint8], labels: tuple[str, ...]) -> OwlInputs:
        h, w = rgb.shape[:2]
        side = max(h, w)
        square = np.zeros((side, side, 3), dtype=np.uint8)
        square[:h, :w] = rgb
        blob = to_blob(resize(square, self._side, self._side, "bilinear"), self._norm)
        pixels = self._torch.from_numpy(blob).unsqueeze(0).to(self._device)
        return OwlInputs(h, w, pixels, labels, self.text_inputs(labels))

    def forward(self, inputs: OwlInputs) -> tuple[NDArray[np.float32], NDArray[np.float32]]:
        with self._torch.inference_mode():
            out = self._model(
                pixel_values=inputs.pixel_values,
                input_ids=inputs.text["input_ids"],
                attention_mask=inputs.text["attention_mask"],
            )
            logits = out.logits[0].float().cpu().numpy()
            boxes = out.pred_boxes[0].float().cpu().numpy()
        return logits, boxes

    def decode(
        self, inputs: OwlInputs, outputs: tuple[NDArray[np.float32], NDArray[np.float32]]
    ) -> BoxSet:
        logits, boxes = outputs
        found = decode_owl(
            logits, boxes, inputs.labels, inputs.height, inputs.width, self.box_threshold
        )
        if not len(found):
            return found
        keep = batched_nms(found.boxes, found.scores, label_groups(found.labels), self.nms_iou)
        return found.take(keep).best(self.max_detections)

    def detect_boxes(self, rgb: NDArray[np.uint8], labels: tuple[str, ...]) -> BoxSet:
        if not labels:
            return BoxSet.empty()
        inputs = self.prepare(rgb, labels)
        return self.decode(inputs, self.forward(inputs))
