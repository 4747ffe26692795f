"""The perception config file: parsing, path resolution, one-line errors (no torch needed)."""

from __future__ import annotations

from pathlib import Path

import pytest

from sernav.errors import ConfigError
from sernav.perception.models import build_model_perception, load_model_perception_config
from sernav.perception.models.config import ModelPerceptionConfig


def write(path: Path, text: str) -> Path:
    path.write_text(text, encoding="utf-8")
    return path


def test_minimal_file_resolves_relative_weights(tmp_path: Path) -> None:
    f = write(
        tmp_path / "p.yaml",
        "perception:\n  detector: grounding_dino\n  weights: w/gdino\n  device: cpu\n",
    )
    cfg = load_model_perception_config(f)
    assert cfg.detector == "grounding_dino"
    assert cfg.weights == tmp_path.resolve() / "w" / "gdino"
    assert cfg.segmenter.kind == "box" and cfg.semantic.kind == "none"


def test_paper_pipeline_sections(tmp_path: Path) -> None:
    f = write(
        tmp_path / "p.yaml",
        """perception:
  detector: paper
  weights: /abs/gdino
  device: cuda
  yolo: {weights: yolov8x.onnx, classes: [chair, couch]}
  segmenter: {kind: sam, weights: sam}
  semantic: {kind: blip2_itm, weights: blip, head: itc}
  prompts: {tv_monitor: television}
""",
    )
    cfg = load_model_perception_config(f)
    assert cfg.weights == Path("/abs/gdino")
    assert cfg.yolo.weights == tmp_path.resolve() / "yolov8x.onnx"
    assert cfg.yolo.classes == ["chair", "couch"]
    assert cfg.segmenter.weights == tmp_path.resolve() / "sam"
    assert cfg.semantic.head == "itc"
    assert cfg.prompts == {"tv_monitor": "television"}


def test_yolo_alone_takes_top_level_weights(tmp_path: Path) -> None:
    cfg = ModelPerceptionConfig(detector="yolo_onnx", weights=Path("/w/y.onnx"))
    yolo = cfg.yolo_settings()
    assert yolo.backend == "onnx" and yolo.weights == Path("/w/y.onnx")
    cfg = ModelPerceptionConfig(detector="yolo_ultralytics", weights=Path("/w/y.pt"))
    assert cfg.yolo_settings().backend == "ultralytics"


@pytest.mark.parametrize(
    ("body", "needle"),
    [
        ("detector: grounding_dino\n  weights: x\n  device: tpu\n", "field 'perception.device'"),
        ("detector: dino\n  weights: x\n", "field 'perception.detector'"),
        ("detector: owlv2\n", "needs 'weights'"),
        ("detector: paper\n  weights: g\n", "yolo.weights"),
        ("detector: owlv2\n  weights: x\n  segmenter: {kind: sam}\n", "needs 'weights'"),
        ("detector: owlv2\n  weights: x\n  semantic: {kind: blip2_itm, weights: b, prompt: hi}\n",
         "{target}"),
        ("detector: owlv2\n  weights: x\n  colour: red\n", "perception.colour"),
    ],
)  # fmt: skip
def test_bad_fields_are_one_line_errors(tmp_path: Path, body: str, needle: str) -> None:
    f = write(tmp_path / "bad.yaml", "perception:\n  " + body)
    with pytest.raises(ConfigError) as err:
        load_model_perception_config(f)
    msg = str(err.value)
    assert needle in msg and str(f) in msg and "\n" not in msg


def test_missing_top_level_key(tmp_path: Path) -> None:
    f = write(tmp_path / "bad.yaml", "detector: owlv2\nweights: x\n")
    with pytest.raises(ConfigError, match="field 'perception' is missing"):
        load_model_perception_config(f)


def test_missing_weights_never_download(tmp_path: Path) -> None:
    f = write(
        tmp_path / "p.yaml",
        "perception:\n  detector: yolo_onnx\n  weights: nowhere/yolov8n.onnx\n",
    )
    pytest.importorskip("onnxruntime", reason="onnxruntime is not installed (extra 'yolo')")
    with pytest.raises(ConfigError, match="does not exist"):
        build_model_perception(f)
