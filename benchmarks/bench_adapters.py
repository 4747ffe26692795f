"""Real-model adapter overhead: pre- and post-processing per 640x480 frame, forward excluded.

Goal (issue 7): <= 5 ms per frame on this CPU machine. Tiny random models are built with the
*real* input geometry and output shapes (GroundingDINO 800x1066 input and 900 queries x 256
tokens, OWLv2 960x960 and 3600 boxes, SAM 1024x1024 and 256x256 mask logits, BLIP-2 224x224,
YOLOv8 640x640 and (1, 84, 8400)), so ``prepare`` and ``decode`` do exactly the work they do on
real weights; the forward pass runs once per adapter to produce outputs and is not timed.
Each adapter is timed alone, then the paper pipeline (YOLO + GroundingDINO + SAM masks of
the kept boxes + BLIP-2) as the sum of its stages. Queries: the SER-Nav vocabulary of
"sofa" (12 labels). Needs torch, transformers, onnx, onnxruntime. Run pinned::

    taskset -c 1 python benchmarks/bench_adapters.py
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # tests.models.tiny_models

LABELS = (
    "sofa", "couch", "armchair", "cushion", "coffee_table", "tv_monitor", "rug", "lamp",
    "chair", "bed", "bench", "dining_table",
)  # fmt: skip
BOXES_PER_FRAME = 5


def timed(fn: Callable[[], object], repeats: int) -> tuple[float, float]:
    """Median wall and CPU (thread) milliseconds of ``fn``."""
    fn()
    wall, cpu = [], []
    for _ in range(repeats):
        w0, c0 = time.perf_counter(), time.thread_time()
        fn()
        cpu.append(time.thread_time() - c0)
        wall.append(time.perf_counter() - w0)
    return float(np.median(wall)) * 1e3, float(np.median(cpu)) * 1e3


def frame(seed: int) -> np.ndarray:
    yy, xx = np.mgrid[0:480, 0:640].astype(np.float64)
    rng = np.random.default_rng(seed)
    base = np.stack(
        [127 + 100 * np.sin(xx / 57.0), 255 * xx / 639.0, 127 + 120 * np.cos(yy / 91.0)], -1
    )
    return np.clip(base + rng.normal(0, 8, base.shape), 0, 255).astype(np.uint8)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeats", type=int, default=30)
    args = parser.parse_args()

    import cv2
    import torch
    from tests.models import tiny_models

    from sernav.perception.models.blip2 import Blip2ItmScorer
    from sernav.perception.models.boxes import BoxSet
    from sernav.perception.models.grounding_dino import GroundingDinoDetector
    from sernav.perception.models.owlv2 import Owlv2Detector
    from sernav.perception.models.pipeline import ModelDetector
    from sernav.perception.models.segmenters import BoxSegmenter, SamSegmenter, low_res_to_image
    from sernav.perception.models.yolo import YoloOnnxDetector

    torch.set_num_threads(1)
    cv2.setNumThreads(1)  # all work on this thread, so CPU time is the whole cost
    rgb = frame(0)
    depth = np.full((480, 640), 2.0, np.float32)
    rng = np.random.default_rng(1)
    rows: list[tuple[str, float, float]] = []
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)

        # GroundingDINO: 800x1066 input, 900 queries; ~10 boxes pass the 0.35 threshold.
        gd = GroundingDinoDetector(
            tiny_models.grounding_dino(root, shortest_edge=800, longest_edge=1333, num_queries=900)
        )
        gd_in = gd.prepare(rgb, LABELS)
        gd_out = gd.forward(gd_in)
        probs = (rng.random(gd_out[0][0].shape) * 0.3).astype(np.float32)
        probs[rng.choice(900, 10, replace=False), 1] = 0.8
        gd_out = [(probs, gd_out[0][1])]
        gd_pre = timed(lambda: gd.prepare(rgb, LABELS), args.repeats)
        gd_post = timed(lambda: gd.decode(gd_in, gd_out), args.repeats)
        rows += [("GroundingDINO prepare", *gd_pre), ("GroundingDINO decode", *gd_post)]

        owl = Owlv2Detector(tiny_models.owlv2(root, image_size=960))
        owl_in = owl.prepare(rgb, LABELS)
        owl_logits, owl_boxes = owl.forward(owl_in)
        owl_logits = rng.normal(-6, 1, owl_logits.shape).astype(np.float32)
        owl_out = (owl_logits, owl_boxes)
        rows += [
            ("OWLv2 prepare", *timed(lambda: owl.prepare(rgb, LABELS), args.repeats)),
            ("OWLv2 decode", *timed(lambda: owl.decode(owl_in, owl_out), args.repeats)),
        ]

        pred = np.zeros((1, 84, 8400), np.float32)
        pred[0, :4] = rng.random((4, 8400)) * 200 + 40
        pred[0, 4:] = rng.random((80, 8400)) * 0.2
        pred[0, 4 + 57, :20] = 0.9  # couch
        yolo = YoloOnnxDetector(tiny_models.yolo_constant_onnx(root / "y.onnx", pred))
        y_in = yolo.prepare(rgb, LABELS)
        y_out = yolo.forward(y_in)
        y_pre = timed(lambda: yolo.prepare(rgb, LABELS), args.repeats)
        y_post = timed(lambda: yolo.decode(y_in, y_out), args.repeats)
        rows += [("YOLO (ONNX) prepare", *y_pre), ("YOLO (ONNX) decode", *y_post)]

        sam = SamSegmenter(tiny_models.sam(root))
        sam_pre = timed(lambda: sam.prepare(rgb), args.repeats)
        logits = rng.normal(0, 3, (BOXES_PER_FRAME, 256, 256)).astype(np.float32)

        def sam_masks() -> None:
            for i in range(BOXES_PER_FRAME):
                low_res_to_image(logits[i], (768, 1024), (1024, 1024), (480, 640))

        sam_post = timed(sam_masks, args.repeats)
        rows += [("SAM prepare", *sam_pre), (f"SAM {BOXES_PER_FRAME} masks", *sam_post)]

        blip = Blip2ItmScorer(tiny_models.blip2_itm(root, image_size=224))
        b_in = blip.prepare(rgb, "sofa")
        b_out = blip.forward(b_in)
        b_pre = timed(lambda: blip.prepare(rgb, "sofa"), args.repeats)
        b_post = timed(lambda: blip.decode(b_out), args.repeats)
        rows += [("BLIP-2 prepare", *b_pre), ("BLIP-2 decode", *b_post)]

        # Detection objects + box masks of BOXES_PER_FRAME boxes (the detector wrapper).
        boxes = BoxSet(
            np.array([[10, 10, 200, 200]] * BOXES_PER_FRAME, np.float32),
            np.full(BOXES_PER_FRAME, 0.8, np.float32),
            ("sofa",) * BOXES_PER_FRAME,
        )

        class _Fixed:
            def detect_boxes(self, rgb: np.ndarray, labels: tuple[str, ...]) -> BoxSet:
                return boxes

        wrapper = ModelDetector(_Fixed(), BoxSegmenter())

        def wrap() -> None:
            for d in wrapper.detect(rgb, depth, LABELS):
                _ = d.mask

        rows.append(("Detector wrapper + box masks", *timed(wrap, args.repeats)))

    def total(names: list[str]) -> tuple[float, float]:
        sel = [r for r in rows if r[0] in names]
        return sum(r[1] for r in sel), sum(r[2] for r in sel)

    per_adapter = {
        "GroundingDINO": total(["GroundingDINO prepare", "GroundingDINO decode"]),
        "OWLv2": total(["OWLv2 prepare", "OWLv2 decode"]),
        "YOLO (ONNX)": total(["YOLO (ONNX) prepare", "YOLO (ONNX) decode"]),
        "SAM": total(["SAM prepare", f"SAM {BOXES_PER_FRAME} masks"]),
        "BLIP-2 ITM": total(["BLIP-2 prepare", "BLIP-2 decode"]),
    }
    paper = total(
        [
            "YOLO (ONNX) prepare",
            "YOLO (ONNX) decode",
            "GroundingDINO prepare",
            "GroundingDINO decode",
            "SAM prepare",
            f"SAM {BOXES_PER_FRAME} masks",
            "BLIP-2 prepare",
            "BLIP-2 decode",
        ]
    )
    print(f"adapter overhead at 640x480, forward excluded (median of {args.repeats})")
    print(f"{'stage':32s} {'wall ms':>8s} {'cpu ms':>8s}")
    for name, w, c in rows:
        print(f"{name:32s} {w:8.2f} {c:8.2f}")
    print(f"{'adapter (goal <= 5 ms)':32s} {'wall ms':>8s} {'cpu ms':>8s}")
    for name, (w, c) in per_adapter.items():
        print(f"{name:32s} {w:8.2f} {c:8.2f}")
    print(f"{'paper pipeline (sum of stages)':32s} {paper[0]:8.2f} {paper[1]:8.2f}")


if __name__ == "__main__":
    main()
