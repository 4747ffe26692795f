"""ultralytics and MobileSAM: they need a working torchvision, so they run only where one is
installed (never beside the CPU torch of this project's test venv)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest


def _working_torchvision() -> None:
    pytest.importorskip("torch", reason="torch is not installed (extra 'models')")
    try:
        import torchvision  # noqa: F401
        from torchvision.ops import nms  # noqa: F401
    except Exception as exc:  # a mismatched torchvision raises at import
        pytest.skip(f"needs a working torchvision ({type(exc).__name__})")


def test_ultralytics_random_yolov8n(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    _working_torchvision()
    ultralytics = pytest.importorskip("ultralytics", reason="ultralytics is not installed")
    monkeypatch.setenv("YOLO_OFFLINE", "1")
    monkeypatch.setenv("YOLO_CONFIG_DIR", str(tmp_path))
    model = ultralytics.YOLO("yolov8n.yaml")  # random weights built from the config
    weights = tmp_path / "yolov8n-random.pt"
    model.save(str(weights))
    from sernav.perception.models.yolo import UltralyticsDetector

    det = UltralyticsDetector(weights, confidence=0.0)
    rgb = np.random.default_rng(0).integers(0, 256, (480, 640, 3), dtype=np.uint8)
    found = det.detect_boxes(rgb, ("chair", "sofa"))
    assert set(found.labels) <= {"chair", "sofa"}
    assert found.boxes.shape[1] == 4 and found.boxes[:, [0, 2]].max(initial=0) <= 640


def test_mobile_sam_random_vit_t(tmp_path: Path) -> None:
    _working_torchvision()
    mobile_sam = pytest.importorskip("mobile_sam", reason="mobilesam-mirror is not installed")
    import torch

    sam = mobile_sam.sam_model_registry["vit_t"](checkpoint=None)
    weights = tmp_path / "mobile_sam.pt"
    torch.save(sam.state_dict(), weights)
    from sernav.perception.models.segmenters import MobileSamSegmenter

    seg = MobileSamSegmenter(weights)
    rgb = np.random.default_rng(0).integers(0, 256, (480, 640, 3), dtype=np.uint8)
    masks = [f() for f in seg.masks(rgb, np.array([[10, 10, 200, 200]], np.float32))]
    assert masks[0].shape == (480, 640) and masks[0].dtype == np.bool_
