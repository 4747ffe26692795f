"""OWLv2, BLIP-2 ITM and SAM adapters on tiny random models saved like user weights."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from sernav.perception.models.owlv2 import decode_owl
from sernav.perception.models.segmenters import low_res_to_image, sam_resized_size


def test_owl_decode_scales_by_the_padded_square() -> None:
    logits = np.array([[3.0, -3.0], [-3.0, 2.0], [-9.0, -9.0]], np.float32)
    boxes = np.array([[0.5, 0.25, 0.5, 0.5], [0.9, 0.9, 0.4, 0.4], [0.1, 0.1, 0.1, 0.1]])
    found = decode_owl(logits, boxes.astype(np.float32), ("chair", "sofa"), 480, 640, 0.5)
    assert found.labels == ("chair", "sofa")
    # Relative to the 640x640 padded square, then clipped to the 640x480 image.
    np.testing.assert_allclose(found.boxes[0], [160, 0, 480, 320], atol=1e-3)
    np.testing.assert_allclose(found.boxes[1], [448, 448, 640, 480], atol=1e-3)
    assert found.scores[0] == pytest.approx(1 / (1 + np.exp(-3.0)), rel=1e-5)


def test_sam_resize_rule() -> None:
    assert sam_resized_size(480, 640, 1024) == (768, 1024)
    assert sam_resized_size(500, 333, 1024) == (1024, 682)


def test_low_res_mask_maps_to_the_image() -> None:
    # Low-res logits over a 1024x1024 padded input of a 768x1024 resized 480x640 image:
    # positive exactly over image rows 0..239 (resized 0..383, low-res 0..95).
    low = np.full((256, 256), -5.0, np.float32)
    low[:96, :] = 5.0
    mask = low_res_to_image(low, (768, 1024), (1024, 1024), (480, 640))
    assert mask.shape == (480, 640)
    rows = mask.any(axis=1).nonzero()[0]
    assert rows.min() == 0 and abs(int(rows.max()) - 239) <= 1


pytest.importorskip("torch", reason="torch is not installed (extra 'models')")
pytest.importorskip("transformers", reason="transformers is not installed (extra 'models')")


def test_owlv2_detects_queried_labels(owlv2_dir: Path, noise_rgb: np.ndarray) -> None:
    from sernav.perception.models.owlv2 import Owlv2Detector

    det = Owlv2Detector(owlv2_dir, box_threshold=0.0, nms_iou=1.0, max_detections=100)
    found = det.detect_boxes(noise_rgb, ("chair", "tv_monitor"))
    assert len(found) == 16  # one box per 16x16 patch of the 64x64 input
    assert set(found.labels) <= {"chair", "tv_monitor"}
    assert np.all(found.boxes[:, 0] <= found.boxes[:, 2]) and found.boxes.max() <= 640
    assert found.boxes[:, [1, 3]].max() <= 480
    # Same boxes and scores as transformers' own post-processing of the same outputs.
    import torch
    from transformers import Owlv2ForObjectDetection, Owlv2ImageProcessorPil

    inputs = det.prepare(noise_rgb, ("chair", "tv_monitor"))
    logits, boxes = det.forward(inputs)
    proc = Owlv2ImageProcessorPil.from_pretrained(str(owlv2_dir), local_files_only=True)
    model = Owlv2ForObjectDetection.from_pretrained(str(owlv2_dir), local_files_only=True)
    with torch.inference_mode():
        out = model.eval()(
            pixel_values=inputs.pixel_values,
            input_ids=inputs.text["input_ids"],
            attention_mask=inputs.text["attention_mask"],
        )
    ref = proc.post_process_object_detection(out, threshold=0.0, target_sizes=[(640, 640)])[0]
    ours = decode_owl(logits, boxes, inputs.labels, 640, 640, 0.0)
    order = np.argsort(-ref["scores"].numpy(), kind="stable")
    mine = np.argsort(-ours.scores, kind="stable")
    np.testing.assert_allclose(ours.scores[mine], ref["scores"].numpy()[order], rtol=1e-5)
    ref_boxes = np.clip(ref["boxes"].numpy()[order], 0.0, 640.0)
    np.testing.assert_allclose(ours.boxes[mine], ref_boxes, atol=1e-2)
    assert float(ours.scores.max()) > 0.0


def test_blip2_itm_score_equals_transformers(blip2_dir: Path, smooth_rgb: np.ndarray) -> None:
    import torch
    from transformers import Blip2ForImageTextRetrieval, Blip2Processor

    from sernav.perception.models.blip2 import Blip2ItmScorer

    scorer = Blip2ItmScorer(blip2_dir)
    s = scorer.score(smooth_rgb, "chair")
    assert isinstance(s, float) and 0.0 <= s <= 1.0
    proc = Blip2Processor.from_pretrained(str(blip2_dir), local_files_only=True)
    model = Blip2ForImageTextRetrieval.from_pretrained(str(blip2_dir), local_files_only=True)
    enc = proc(images=smooth_rgb, text="Seems like there is a chair ahead.", return_tensors="pt")
    with torch.inference_mode():
        ref = model.eval()(**enc, use_image_text_matching_head=True).logits_per_image
    expected = float(ref.softmax(dim=-1)[0, 1])
    assert s == pytest.approx(expected, abs=2e-3)  # resampling rounding only
    scorer.head = "itc"
    assert 0.0 <= scorer.score(smooth_rgb, "tv_monitor") <= 1.0


def test_sam_masks_match_transformers(sam_dir: Path, smooth_rgb: np.ndarray) -> None:
    import torch
    from transformers import SamModel, SamProcessor

    from sernav.perception.models.segmenters import SamSegmenter

    seg = SamSegmenter(sam_dir)
    boxes = np.array([[100, 100, 300, 260], [0, 0, 640, 480], [500, 20, 630, 90]], np.float32)
    factories = seg.masks(smooth_rgb, boxes)
    assert len(factories) == 3 and seg.masks(smooth_rgb, boxes[:0]) == []
    masks = [f() for f in factories]
    assert all(m.shape == (480, 640) and m.dtype == np.bool_ for m in masks)
    proc = SamProcessor.from_pretrained(str(sam_dir), local_files_only=True)
    model = SamModel.from_pretrained(str(sam_dir), local_files_only=True).eval()
    enc = proc(images=smooth_rgb, input_boxes=[boxes.tolist()], return_tensors="pt")
    with torch.inference_mode():
        out = model(
            pixel_values=enc["pixel_values"], input_boxes=enc["input_boxes"], multimask_output=False
        )
    ref = proc.post_process_masks(
        out.pred_masks, enc["original_sizes"], enc["reshaped_input_sizes"]
    )[0][:, 0].numpy()
    for ours, theirs in zip(masks, ref, strict=True):
        union = (ours | theirs).sum()
        if union:
            assert (ours & theirs).sum() / union > 0.95


def test_sam_runs_only_when_a_mask_is_read(sam_dir: Path, smooth_rgb: np.ndarray) -> None:
    from sernav.perception.models.segmenters import SamSegmenter

    seg = SamSegmenter(sam_dir)
    calls: list[int] = []
    forward = seg.forward

    def counting(pixels, boxes):  # type: ignore[no-untyped-def]
        calls.append(len(boxes))
        return forward(pixels, boxes)

    seg.forward = counting  # type: ignore[method-assign]
    factories = seg.masks(smooth_rgb, np.array([[0, 0, 10, 10], [5, 5, 50, 50]], np.float32))
    assert calls == []
    factories[1]()
    factories[0]()
    assert calls == [2]  # one run for the whole frame
