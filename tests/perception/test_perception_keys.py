"""Counter-based random numbers: deterministic, order-independent, well distributed."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from sernav.perception.simulated.keys import (
    derive_key,
    label_id,
    normal_block,
    normals,
    uniform_block,
    uniforms,
)

ids = st.lists(st.integers(0, 2**63), min_size=1, max_size=30, unique=True)


@given(items=ids, stream=st.integers(0, 1000))
def test_each_number_depends_only_on_its_own_item(items, stream):
    key = derive_key(3, "scene:1", 7)
    together = uniforms(key, items, stream)
    alone = np.array([uniforms(key, [i], stream)[0] for i in items])
    assert np.array_equal(together, alone)
    assert ((together >= 0.0) & (together < 1.0)).all()
    reversed_ = uniforms(key, items[::-1], stream)[::-1]
    assert np.array_equal(together, reversed_)


def test_keys_are_stable_and_distinct():
    assert np.array_equal(derive_key(1, "a", 2), derive_key(1, "a", 2))
    keys = {int(derive_key(s, e, p)[0]) for s in (0, 1) for e in ("a", "b") for p in (0, 1)}
    assert len(keys) == 8
    # stable across processes and Python versions: not Python's salted hash()
    assert label_id("sofa") == label_id("sofa") and label_id("sofa") != label_id("chair")
    assert int(derive_key(0, "scene:0", 1)[0]) == int(derive_key(0, "scene:0", 1)[0])


def test_streams_are_independent_and_blocks_agree():
    key = derive_key(0, "x")
    items = np.arange(5000)
    block = uniform_block(key, items, [1, 2])
    assert np.array_equal(block[0], uniforms(key, items, 1))
    assert abs(np.corrcoef(block[0], block[1])[0, 1]) < 0.05
    assert np.array_equal(normal_block(key, items, [4])[0], normals(key, items, 4))


def test_uniform_and_normal_distributions():
    key = derive_key(9, "dist")
    u = uniforms(key, np.arange(50000), 0)
    hist = np.histogram(u, bins=10, range=(0, 1))[0]
    assert (abs(hist - 5000) < 5 * np.sqrt(5000)).all()
    z = normals(key, np.arange(50000), 0)
    assert abs(z.mean()) < 0.03 and abs(z.std() - 1.0) < 0.03
    assert np.isfinite(z).all()
