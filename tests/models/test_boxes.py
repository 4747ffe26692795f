"""Pure box geometry of the adapters (property tests)."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from sernav.perception.models.boxes import (
    BoxSet,
    Letterbox,
    batched_nms,
    box_iou,
    box_mask,
    clip_boxes,
    cxcywh_to_xyxy,
    label_groups,
    nms,
)

coord = st.floats(min_value=0.0, max_value=600.0, allow_nan=False, width=32)


@st.composite
def box_arrays(draw: st.DrawFn, max_n: int = 12) -> np.ndarray:
    n = draw(st.integers(min_value=0, max_value=max_n))
    rows = []
    for _ in range(n):
        x0, y0 = draw(coord), draw(coord)
        w = draw(st.floats(min_value=0.0, max_value=200.0, width=32))
        h = draw(st.floats(min_value=0.0, max_value=200.0, width=32))
        rows.append([x0, y0, x0 + w, y0 + h])
    return np.array(rows, dtype=np.float32).reshape(-1, 4)


def test_cxcywh_to_xyxy() -> None:
    out = cxcywh_to_xyxy(np.array([[10.0, 20.0, 4.0, 6.0]]))
    np.testing.assert_allclose(out, [[8.0, 17.0, 12.0, 23.0]])


@given(box_arrays())
def test_iou_is_symmetric_bounded_and_one_on_itself(boxes: np.ndarray) -> None:
    iou = box_iou(boxes, boxes)
    assert iou.shape == (len(boxes), len(boxes))
    assert np.all(iou >= 0.0) and np.all(iou <= 1.0 + 1e-6)
    np.testing.assert_allclose(iou, iou.T, atol=1e-6)
    area = (boxes[:, 2] - boxes[:, 0]) * (boxes[:, 3] - boxes[:, 1])
    np.testing.assert_allclose(np.diag(iou)[area > 1e-3], 1.0, atol=1e-5)


@settings(max_examples=60)
@given(box_arrays(), st.floats(min_value=0.05, max_value=0.95))
def test_nms_keeps_no_overlapping_pair_and_the_best(boxes: np.ndarray, thr: float) -> None:
    rng = np.random.default_rng(len(boxes))
    scores = rng.random(len(boxes)).astype(np.float32)
    keep = nms(boxes, scores, thr)
    if len(boxes) == 0:
        assert len(keep) == 0
        return
    assert int(keep[0]) == int(np.argmax(scores))
    iou = box_iou(boxes[keep], boxes[keep])
    np.fill_diagonal(iou, 0.0)
    assert np.all(iou <= thr + 1e-6)
    # Every dropped box overlaps a kept box with a higher score.
    dropped = np.setdiff1d(np.arange(len(boxes)), keep)
    for i in dropped:
        over = box_iou(boxes[i : i + 1], boxes[keep])[0] > thr
        assert np.any(over & (scores[keep] >= scores[i]))


def test_batched_nms_never_suppresses_across_labels() -> None:
    boxes = np.array([[0, 0, 10, 10], [0, 0, 10, 10], [1, 1, 10, 10]], dtype=np.float32)
    scores = np.array([0.9, 0.8, 0.7], dtype=np.float32)
    groups = label_groups(["chair", "sofa", "chair"])
    assert list(groups) == [0, 1, 0]
    keep = batched_nms(boxes, scores, groups, 0.5)
    assert sorted(keep.tolist()) == [0, 1]


@given(
    st.integers(min_value=16, max_value=1200),
    st.integers(min_value=16, max_value=1200),
    st.sampled_from([(640, 640), (480, 640), (320, 320)]),
)
def test_letterbox_round_trip_and_fit(h: int, w: int, size: tuple[int, int]) -> None:
    lb = Letterbox.fit(h, w, *size)
    assert lb.new_w <= size[1] and lb.new_h <= size[0]
    assert lb.pad_x >= 0 and lb.pad_y >= 0
    assert lb.new_w == size[1] or lb.new_h == size[0]
    boxes = np.array([[0, 0, w, h], [w * 0.25, h * 0.5, w * 0.75, h]], dtype=np.float32)
    np.testing.assert_allclose(lb.to_image(lb.to_network(boxes)), boxes, rtol=1e-4, atol=1e-2)
    full = lb.to_network(boxes[:1])[0]
    # The resized image is rounded to whole pixels: at most half a pixel off.
    assert full[0] >= lb.pad_x - 1e-3 and full[2] <= lb.pad_x + lb.new_w + 0.5 + 1e-3


@given(box_arrays(max_n=1), st.integers(1, 60), st.integers(1, 60))
def test_box_mask_is_the_pixel_centres_inside(boxes: np.ndarray, h: int, w: int) -> None:
    if len(boxes) == 0:
        return
    b = clip_boxes(boxes / 10.0, h, w)[0]
    mask = box_mask((float(b[0]), float(b[1]), float(b[2]), float(b[3])), h, w)
    cols = np.arange(w) + 0.5
    rows = np.arange(h) + 0.5
    expected = ((rows >= b[1]) & (rows < b[3]))[:, None] & ((cols >= b[0]) & (cols < b[2]))[None]
    assert mask.dtype == np.bool_ and mask.shape == (h, w)
    np.testing.assert_array_equal(mask, expected)


def test_box_mask_edges_follow_the_base_convention() -> None:
    mask = box_mask((3.0, 1.0, 6.0, 2.0), 4, 8)
    assert mask[1].nonzero()[0].tolist() == [3, 4, 5]
    assert mask.sum() == 3


def test_boxset_best_and_concat() -> None:
    a = BoxSet(np.zeros((2, 4), np.float32), np.array([0.2, 0.9], np.float32), ("a", "b"))
    b = BoxSet(np.ones((1, 4), np.float32), np.array([0.5], np.float32), ("c",))
    both = BoxSet.concat([a, BoxSet.empty(), b])
    assert both.labels == ("a", "b", "c")
    best = both.best(2)
    assert best.labels == ("b", "c")
    assert np.allclose(best.scores, [0.9, 0.5])
