"""Run-length frame analysis: exact pixel counts, boxes and instance geometry."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from tests.perception.perception_scenes import Rect, make_view

from sernav.errors import EpisodeError
from sernav.perception.simulated import SimulatorFrame
from sernav.perception.simulated.frame import FrameAnalyzer, RunLengths

images = st.tuples(st.integers(1, 24), st.integers(1, 24), st.integers(0, 6)).flatmap(
    lambda hwk: arrays(np.int32, hwk[:2], elements=st.integers(0, hwk[2]))
)


@settings(max_examples=200, deadline=None)
@given(semantic=images)
def test_run_lengths_count_every_pixel_and_find_exact_boxes(semantic):
    runs = RunLengths.of(semantic)
    assert np.array_equal(runs.counts(), np.bincount(semantic.ravel()))
    boxes = runs.boxes()
    for iid in np.unique(semantic):
        ys, xs = np.nonzero(semantic == iid)
        assert tuple(boxes[iid]) == (xs.min(), ys.min(), xs.max() + 1, ys.max() + 1)
    # runs never cross a row end
    W = semantic.shape[1]
    assert ((runs.starts % W) + runs.lengths <= W).all()


def test_thin_and_scattered_instances_are_measured_exactly():
    view = make_view([Rect("sofa", 101, 0, 102, 480, 2.0)])  # one column, 480 px
    view.semantic[1::2, 301::2][::7, ::5] = 11  # scattered single pixels of another id
    view.table[11] = view.table[10]
    analysis = FrameAnalyzer().analyse(view.frame())
    assert analysis.counts[10] == 480
    assert analysis.counts[11] == np.count_nonzero(view.semantic == 11)
    geom = analysis.geometry(10, view.depth)
    assert geom.box == (101, 0, 102, 480) and geom.crop.all() and geom.distance_m == 2.0
    ys, xs = np.nonzero(view.semantic == 11)
    assert analysis.geometry(11, view.depth).box == (xs.min(), ys.min(), xs.max() + 1, ys.max() + 1)


def test_invisible_instance_and_bad_ids_are_one_line_errors():
    view = make_view([Rect("sofa", 10, 10, 50, 50, 1.0)])
    analysis = FrameAnalyzer().analyse(view.frame())
    with pytest.raises(EpisodeError, match="not visible"):
        analysis.geometry(5, view.depth)  # an id of no pixel
    view.semantic[0, 0] = -3
    with pytest.raises(EpisodeError, match="negative ids"):
        FrameAnalyzer().analyse(view.frame())
    with pytest.raises(EpisodeError, match="H, W > 0"):
        SimulatorFrame(np.zeros((0, 5), dtype=np.int32), view.table, "s:0", 0)
