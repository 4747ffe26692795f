"""GroundingDINO through ``transformers`` (``GroundingDinoForObjectDetection``).

The caption is the queried labels' prompts joined as ``"chair . tv . sofa ."``; the token
span of every phrase is known because the caption is assembled from the phrases' own
tokens. A box's score for a label is the highest sigmoid logit over that label's tokens;
each box takes its best label and is kept when that score reaches ``box_threshold``.
Boxes are then suppressed per label (NMS) and the best ``max_detections`` kept.

Pre-processing is :mod:`~sernav.perception.models.imaging` with the resize rule, mean and
std read from the model folder's image-processor config; the caption tokens are cached per
label tuple.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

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

WHAT = "GroundingDINO"


@dataclass(frozen=True)
class Caption:
    """Token ids of one caption and the token span ``[start, stop)`` of each label."""

    labels: tuple[str, ...]
    input_ids: tuple[int, ...]
    spans: tuple[tuple[int, int], ...]


def build_captions(
    labels: Sequence[str],
    tokenize: Any,
    cls_id: int,
    sep_id: int,
    dot_id: int,
    max_len: int,
    prompts: Mapping[str, str],
) -> list[Caption]:
    """Captions ``[CLS] p1 . p2 . ... [SEP]`` of at most ``max_len`` tokens covering all
    labels in order (several captions when one would be too long)."""
    out: list[Caption] = []
    ids: list[int] = [cls_id]
    spans: list[tuple[int, int]] = []
    chunk: list[str] = []
    for label in labels:
        toks = [int(t) for t in tokenize(prompt_text(label, prompts))]
        if not toks:
            raise ValueError(f"{WHAT}: the prompt of label '{label}' has no tokens")
        if len(toks) + 3 > max_len:
            raise ValueError(f"{WHAT}: the prompt of label '{label}' exceeds {max_len} tokens")
        if len(ids) + len(toks) + 2 > max_len:
            out.append(Caption(tuple(chunk), (*ids, sep_id), tuple(spans)))
            ids, spans, chunk = [cls_id], [], []
        spans.append((len(ids), len(ids) + len(toks)))
        ids.extend(toks)
        ids.append(dot_id)
        chunk.append(label)
    if chunk:
        out.append(Caption(tuple(chunk), (*ids, sep_id), tuple(spans)))
    return out


def label_scores(
    token_probs: NDArray[np.float32], spans: Sequence[tuple[int, int]]
) -> NDArray[np.float32]:
    """``(queries, tokens)`` probabilities -> ``(queries, labels)``: max over each span."""
    cols = [token_probs[:, a:b].max(axis=1) for a, b in spans]
    return np.stack(cols, axis=1).astype(np.float32)


def decode_boxes(
    token_probs: NDArray[np.float32],
    boxes_cxcywh: NDArray[np.float32],
    caption: Caption,
    height: int,
    width: int,
    box_threshold: float,
) -> BoxSet:
    """One caption's outputs -> boxes in image pixels with their best label."""
    scores = label_scores(token_probs, caption.spans)
    best = scores.argmax(axis=1)
    conf = scores[np.arange(len(best)), best]
    keep = np.flatnonzero(conf >= box_threshold)
    if len(keep) == 0:
        return BoxSet.empty()
    xyxy = cxcywh_to_xyxy(boxes_cxcywh[keep]) * np.array(
        [width, height, width, height], dtype=np.float32
    )
    return BoxSet(
        clip_boxes(xyxy, height, width),
        conf[keep].astype(np.float32),
        tuple(caption.labels[int(i)] for i in best[keep]),
    )


@dataclass
class GdinoInputs:
    height: int
    width: int
    pixel_values: Any
    captions: list[Caption]


class GroundingDinoDetector:
    """Open-vocabulary boxes from a local GroundingDINO folder (``save_pretrained`` layout)."""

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
        model = load_pretrained(transformers.GroundingDinoForObjectDetection, path, WHAT)
        self._model = model.to(self._device).eval()
        self._tokenizer = load_pretrained(transformers.AutoTokenizer, path, WHAT)
        processor = load_pretrained(transformers.GroundingDinoImageProcessorPil, path, WHAT)
        size = processor.size
        self._shortest = int(size.shortest_edge or size.height)
        self._longest = int(size.longest_edge) if size.longest_edge else None
        self._norm = Normalization.of(processor.image_mean, processor.image_std)
        self._max_len = int(self._model.config.max_text_len)
        self.box_threshold = box_threshold
        self.nms_iou = nms_iou
        self.max_detections = max_detections
        self._prompts = dict(prompts or {})
        self._captions: dict[tuple[str, ...], list[Caption]] = {}
        self._sizes: dict[tuple[int, int], tuple[int, int]] = {}
        tok = self._tokenizer
        self._special = (
            int(tok.cls_token_id),
            int(tok.sep_token_id),
            int(tok.convert_tokens_to_ids(".")),
        )

    # ------------------------------------------------------------------ stages

    def captions(self, labels: tuple[str, ...]) -> list[Caption]:
        cached = self._captions.get(labels)
        if cached is None:
            cls_id, sep_id, dot_id = self._special

            def tokenize(text: str) -> list[int]:
                ids: list[int] = self._tokenizer(text.lower(), add_special_tokens=False)[
                    "input_ids"
                ]
                return ids

            cached = build_captions(
                labels, tokenize, cls_id, sep_id, dot_id, self._max_len, self._prompts
            )
            self._captions[labels] = cached
        return cached

    def input_size(self, height: int, width: int) -> tuple[int, int]:
        """Network input ``(h, w)`` for an image, by the processor's shortest-edge rule."""
        key = (height, width)
        if key not in self._sizes:
            image_transforms = require("transformers.image_transforms", WHAT)
            h, w = image_transforms.get_size_with_aspect_ratio(
                (height, width), self._shortest, self._longest
            )
            self._sizes[key] = (int(h), int(w))
        return self._sizes[key]

    def prepare(self, rgb: NDArray[np.uint8], labels: tuple[str, ...]) -> GdinoInputs:
        h, w = rgb.shape[:2]
        nh, nw = self.input_size(h, w)
        blob = to_blob(resize(rgb, nh, nw, "bilinear"), self._norm)
        pixels = self._torch.from_numpy(blob).unsqueeze(0).to(self._device)
        return GdinoInputs(h, w, pixels, self.captions(labels))

    def forward(self, inputs: GdinoInputs) -> list[tuple[NDArray[np.float32], NDArray[np.float32]]]:
        """Per caption: token probabilities ``(queries, tokens)`` and boxes ``(queries, 4)``."""
        torch = self._torch
        results = []
        with torch.inference_mode():
            pixel_mask = torch.ones(
                (1, *inputs.pixel_values.shape[2:]), dtype=torch.long, device=self._device
            )
            for caption in inputs.captions:
                ids = torch.tensor([caption.input_ids], dtype=torch.long, device=self._device)
                out = self._model(
                    pixel_values=inputs.pixel_values,
                    pixel_mask=pixel_mask,
                    input_ids=ids,
                    attention_mask=torch.ones_like(ids),
                    token_type_ids=torch.zeros_like(ids),
                )
                n = len(caption.input_ids)
                probs = out.logits[0, :, :n].sigmoid().float().cpu().numpy()
                boxes = out.pred_boxes[0].float().cpu().numpy()
                results.append((probs, boxes))
        return results

    def decode(
        self,
        inputs: GdinoInputs,
        outputs: list[tuple[NDArray[np.float32], NDArray[np.float32]]],
    ) -> BoxSet:
        parts = [
            decode_boxes(probs, boxes, cap, inputs.height, inputs.width, self.box_threshold)
            for cap, (probs, boxes) in zip(inputs.captions, outputs, strict=True)
        ]
        found = BoxSet.concat(parts)
        if not len(found):
            return found
        groups = label_groups(found.labels)
        return found.take(batched_nms(found.boxes, found.scores, groups, self.nms_iou)).best(
            self.max_detections
        )

    def detect_boxes(self, rgb: NDArray[np.uint8], labels: tuple[str, ...]) -> BoxSet:
        if not labels:
            return BoxSet.empty()
        inputs = self.prepare(rgb, labels)
        return self.decode(inputs, self.forward(inputs))
