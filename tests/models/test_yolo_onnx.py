"""YOLOv8-style ONNX decode + NMS through ONNX Runtime, on tiny graphs built here."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from tests.models import tiny_models

from sernav.perception.models.boxes import Letterbox
from sernav.perception.models.labels import COCO_CLASSES, class_to_labels
from sernav.perception.models.yolo import YoloOnnxDetector, decode_yolo, letterbox_image

pytest.importorskip("onnx", reason="onnx is not installed (needed to build the test graph)")
pytest.importorskip("onnxruntime", reason="onnxruntime is not installed (extra 'yolo')")


CHAIR = COCO_CLASSES.index("chair")
COUCH = COCO_CLASSES.index("couch")
TV = COCO_CLASSES.index("tv")


def head(anchors: list[tuple[float, float, float, float, int, float]]) -> np.ndarray:
    """A (1, 84, N) head: (cx, cy, w, h) in network pixels, one class score per anchor."""
    out = np.zeros((1, 84, max(len(anchors), 90)), np.float32)
    for i, (cx, cy, w, h, cls, score) in enumerate(anchors):
        out[0, :4, i] = (cx, cy, w, h)
        out[0, 4 + cls, i] = score
    return out


def test_letterbox_image_centres_and_pads_grey() -> None:
    rgb = np.full((480, 640, 3), 7, np.uint8)
    box = Letterbox.fit(480, 640, 640, 640)
    img = letterbox_image(rgb, box)
    assert img.shape == (640, 640, 3) and (box.pad_x, box.pad_y) == (0, 80)
    assert np.all(img[:80] == 114) and np.all(img[560:] == 114) and np.all(img[80:560] == 7)


def test_decode_maps_boxes_back_to_the_image_and_labels() -> None:
    # A 640x480 image letterboxed into 640x640: 80 px grey bands at top and bottom.
    box = Letterbox.fit(480, 640, 640, 640)
    pred = head(
        [
            (100, 180, 40, 60, CHAIR, 0.9),  # image box (80, 70, 120, 130)
            (102, 181, 40, 60, CHAIR, 0.6),  # duplicate: suppressed
            (300, 300, 100, 100, COUCH, 0.8),
            (500, 400, 50, 50, TV, 0.95),  # not queried: never returned
            (200, 200, 10, 10, CHAIR, 0.1),  # below confidence
        ]
    )
    wanted = class_to_labels(["chair", "sofa", "couch"], COCO_CLASSES)
    found = decode_yolo(pred, 80, wanted, box, 480, 640, 0.25, 0.5)
    assert found.labels == ("chair", "sofa", "couch")
    np.testing.assert_allclose(found.boxes[0], [80, 70, 120, 130], atol=1e-4)
    np.testing.assert_allclose(found.boxes[1], [250, 170, 350, 270], atol=1e-4)
    np.testing.assert_allclose(found.boxes[1], found.boxes[2])
    np.testing.assert_allclose(found.scores, [0.9, 0.8, 0.8], atol=1e-6)


def test_decode_accepts_channels_last_and_clips() -> None:
    box = Letterbox.fit(480, 640, 640, 640)
    pred = head([(20, 100, 80, 80, CHAIR, 0.7)])
    found = decode_yolo(pred[0].T[None], 80, {CHAIR: ["chair"]}, box, 480, 640, 0.25, 0.5)
    np.testing.assert_allclose(found.boxes[0], [0, 0, 60, 60], atol=1e-4)


def test_decode_rejects_too_few_channels() -> None:
    box = Letterbox.fit(480, 640, 640, 640)
    with pytest.raises(ValueError, match="channels"):
        decode_yolo(np.zeros((1, 10, 5), np.float32), 80, {0: ["x"]}, box, 480, 640, 0.2, 0.5)


def test_onnx_detector_end_to_end(tmp_path: Path) -> None:
    pred = head([(100, 180, 40, 60, CHAIR, 0.9), (500, 400, 50, 50, TV, 0.95)])
    path = tiny_models.yolo_constant_onnx(tmp_path / "yolo.onnx", pred)
    det = YoloOnnxDetector(path)
    assert (det.size_h, det.size_w) == (640, 640)
    rgb = np.zeros((480, 640, 3), np.uint8)
    found = det.detect_boxes(rgb, ("chair", "tv_monitor", "lamp"))
    assert found.labels == ("tv_monitor", "chair")
    np.testing.assert_allclose(found.boxes[1], [80, 70, 120, 130], atol=1e-4)
    assert det.answers(["chair", "tv_monitor", "lamp", "sofa"]) == ("chair", "tv_monitor", "sofa")
    assert len(det.detect_boxes(rgb, ("lamp",))) == 0


def test_onnx_detector_runs_a_real_convolution(tmp_path: Path) -> None:
    path = tiny_models.yolo_conv_onnx(tmp_path / "conv.onnx", size=64)
    det = YoloOnnxDetector(path, confidence=0.0, nms_iou=0.99)
    rng = np.random.default_rng(0)
    rgb = rng.integers(0, 256, (48, 64, 3), dtype=np.uint8)
    found = det.detect_boxes(rgb, ("chair", "sofa"))
    assert len(found) > 0
    assert set(found.labels) <= {"chair", "sofa"}
    assert np.all(found.boxes[:, 0] <= found.boxes[:, 2])
    assert np.all(found.boxes[:, 1] <= found.boxes[:, 3])
    assert found.boxes.min() >= 0 and found.boxes[:, [0, 2]].max() <= 64
    assert found.boxes[:, [1, 3]].max() <= 48
    assert np.all(np.diff(found.scores) <= 0)
    # Same input, same output: the session is deterministic.
    again = det.detect_boxes(rgb, ("chair", "sofa"))
    np.testing.assert_array_equal(found.boxes, again.boxes)


def test_custom_class_names(tmp_path: Path) -> None:
    pred = np.zeros((1, 6, 100), np.float32)
    pred[0, :4, 0] = (320, 320, 64, 64)
    pred[0, 5, 0] = 0.8  # class 1 of 2
    path = tiny_models.yolo_constant_onnx(tmp_path / "two.onnx", pred)
    det = YoloOnnxDetector(path, classes=["tv_monitor", "chest_of_drawers"])
    found = det.detect_boxes(np.zeros((640, 640, 3), np.uint8), ("chest_of_drawers",))
    assert found.labels == ("chest_of_drawers",)
    np.testing.assert_allclose(found.boxes[0], [288, 288, 352, 352], atol=1e-4)
