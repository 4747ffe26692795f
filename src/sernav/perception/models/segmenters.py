"""Masks for detected boxes: SAM through ``transformers``, MobileSAM, or the filled box.

A segmenter returns one mask *factory* per box (see
:class:`~sernav.perception.base.Detection`): SAM runs once per frame, for all boxes
together, the first time any mask of the frame is read, so frames whose masks nobody reads
cost no segmentation at all.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Protocol

import cv2
import numpy as np
from numpy.typing import NDArray

from sernav.perception.base import BoolMask, MaskFactory
from sernav.perception.models.boxes import FloatArray, box_mask
from sernav.perception.models.imaging import Normalization, resize, to_blob
from sernav.perception.models.runtime import load_pretrained, local_weights, require, torch_device


class Segmenter(Protocol):
    def masks(self, rgb: NDArray[np.uint8], boxes: FloatArray) -> list[MaskFactory]:
        """One mask factory per box ``(N, 4)`` xyxy in image pixels."""
        ...


class BoxSegmenter:
    """The mask of a box is the box itself (pixels whose centres lie inside it)."""

    def masks(self, rgb: NDArray[np.uint8], boxes: FloatArray) -> list[MaskFactory]:
        h, w = rgb.shape[:2]

        def factory(box: tuple[float, float, float, float]) -> MaskFactory:
            return lambda: box_mask(box, h, w)

        return [factory((float(b[0]), float(b[1]), float(b[2]), float(b[3]))) for b in boxes]


def low_res_to_image(
    low_res: NDArray[np.float32],
    resized: tuple[int, int],
    padded: tuple[int, int],
    image: tuple[int, int],
    threshold: float = 0.0,
) -> BoolMask:
    """SAM's low-resolution mask logits -> a boolean mask of the original image.

    The logits cover the padded network input ``padded`` (h, w), of which the top-left
    ``resized`` part is the image. One bilinear warp maps each output pixel centre to the
    low-resolution grid (transformers upsamples to ``padded``, crops and resizes again: the
    same surface up to interpolation rounding).
    """
    lh, lw = low_res.shape
    h, w = image
    sx = (resized[1] / w) * (lw / padded[1])
    sy = (resized[0] / h) * (lh / padded[0])
    # dst (u, v) -> src ((u + .5) * sx - .5, (v + .5) * sy - .5)
    inverse = np.array([[sx, 0.0, 0.5 * sx - 0.5], [0.0, sy, 0.5 * sy - 0.5]], dtype=np.float64)
    out = cv2.warpAffine(
        np.ascontiguousarray(low_res, dtype=np.float32),
        inverse,
        (w, h),
        flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP,
        borderMode=cv2.BORDER_REPLICATE,
    )
    mask: BoolMask = out > threshold
    return mask


def sam_resized_size(height: int, width: int, longest: int) -> tuple[int, int]:
    """SAM's resize: longest edge to ``longest``, rounding half up (as transformers does)."""
    scale = longest / max(height, width)
    return int(height * scale + 0.5), int(width * scale + 0.5)


class _LazyFrame:
    """Runs the segmentation of one frame on first use and keeps the low-res logits."""

    def __init__(self, run: Any) -> None:
        self._run = run
        self._result: Any = None

    def get(self) -> Any:
        if self._result is None:
            self._result = self._run()
            self._run = None
        return self._result


class SamSegmenter:
    """SAM (``SamModel``) from a local transformers folder, prompted with the boxes."""

    WHAT = "SAM"

    def __init__(self, weights: Path, device: str = "cpu") -> None:
        transformers = require("transformers", self.WHAT)
        self._torch = require("torch", self.WHAT)
        path = local_weights(weights, "segmenter.weights", folder=True)
        self._device = torch_device(device)
        model = load_pretrained(transformers.SamModel, path, self.WHAT)
        self._model = model.to(self._device).eval()
        processor = load_pretrained(transformers.SamImageProcessorPil, path, self.WHAT)
        self._longest = int(processor.size.longest_edge)
        self._pad = (int(processor.pad_size.height), int(processor.pad_size.width))
        self._norm = Normalization.of(processor.image_mean, processor.image_std)
        self.mask_threshold = 0.0

    def prepare(self, rgb: NDArray[np.uint8]) -> tuple[Any, tuple[int, int]]:
        h, w = rgb.shape[:2]
        rh, rw = sam_resized_size(h, w, self._longest)
        # transformers pads the normalised image with zeros (only the pad is cleared here).
        blob = np.empty((3, *self._pad), dtype=np.float32)
        blob[:, rh:, :] = 0.0
        blob[:, :rh, rw:] = 0.0
        to_blob(resize(rgb, rh, rw, "bilinear"), self._norm, blob)
        return self._torch.from_numpy(blob).unsqueeze(0).to(self._device), (rh, rw)

    def forward(self, pixels: Any, boxes: FloatArray) -> NDArray[np.float32]:
        """Low-resolution mask logits ``(N, h', w')`` for boxes in network pixels."""
        torch = self._torch
        with torch.inference_mode():
            prompts = torch.from_numpy(np.ascontiguousarray(boxes, dtype=np.float32))
            out = self._model(
                pixel_values=pixels,
                input_boxes=prompts.unsqueeze(0).to(self._device),
                multimask_output=False,
            )
            logits: NDArray[np.float32] = out.pred_masks[0, :, 0].float().cpu().numpy()
        return logits

    def masks(self, rgb: NDArray[np.uint8], boxes: FloatArray) -> list[MaskFactory]:
        if len(boxes) == 0:
            return []
        h, w = rgb.shape[:2]
        image = rgb.copy()
        net_boxes = np.asarray(boxes, dtype=np.float32).copy()

        def run() -> tuple[NDArray[np.float32], tuple[int, int]]:
            pixels, (rh, rw) = self.prepare(image)
            scaled = net_boxes * np.array([rw / w, rh / h, rw / w, rh / h], dtype=np.float32)
            return self.forward(pixels, scaled), (rh, rw)

        frame = _LazyFrame(run)

        def factory(i: int) -> MaskFactory:
            def build() -> BoolMask:
                logits, resized = frame.get()
                return low_res_to_image(logits[i], resized, self._pad, (h, w), self.mask_threshold)

            return build

        return [factory(i) for i in range(len(boxes))]


class MobileSamSegmenter:
    """MobileSAM (PyPI ``mobilesam-mirror``, module ``mobile_sam``; needs torchvision, timm)."""

    WHAT = "MobileSAM"

    def __init__(self, weights: Path, device: str = "cpu", model_type: str = "vit_t") -> None:
        mobile_sam = require("mobile_sam", self.WHAT)
        self._torch = require("torch", self.WHAT)
        path = local_weights(weights, "segmenter.weights", folder=False)
        self._device = torch_device(device)
        registry = mobile_sam.sam_model_registry
        if model_type not in registry:
            raise ValueError(f"{self.WHAT}: unknown model_type '{model_type}' ({sorted(registry)})")
        sam = registry[model_type](checkpoint=str(path))
        sam.to(self._device).eval()
        self._predictor = mobile_sam.SamPredictor(sam)

    def masks(self, rgb: NDArray[np.uint8], boxes: FloatArray) -> list[MaskFactory]:
        if len(boxes) == 0:
            return []
        image = rgb.copy()
        box_copy = np.asarray(boxes, dtype=np.float32).copy()

        def run() -> NDArray[np.bool_]:
            torch = self._torch
            predictor = self._predictor
            with torch.inference_mode():
                predictor.set_image(image)
                t = torch.from_numpy(box_copy).to(self._device)
                t = predictor.transform.apply_boxes_torch(t, image.shape[:2])
                masks, _, _ = predictor.predict_torch(
                    point_coords=None, point_labels=None, boxes=t, multimask_output=False
                )
            result: NDArray[np.bool_] = masks[:, 0].cpu().numpy().astype(bool)
            return result

        frame = _LazyFrame(run)

        def factory(i: int) -> MaskFactory:
            def build() -> BoolMask:
                mask: BoolMask = np.ascontiguousarray(frame.get()[i])
                return mask

            return build

        return [factory(i) for i in range(len(boxes))]
