"""Fixtures: tiny models saved once per session (skipped where the libraries are missing)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest


def _need_transformers() -> None:
    pytest.importorskip("torch", reason="torch is not installed (extra 'models')")
    pytest.importorskip("transformers", reason="transformers is not installed (extra 'models')")


@pytest.fixture(scope="session", autouse=True)
def _one_torch_thread() -> None:
    """One intra-op thread: tiny models gain nothing from more, and on a loaded 2-core
    machine torch's spinning worker threads slow every small op down many times over."""
    try:
        import torch
    except ImportError:
        return
    torch.set_num_threads(1)


@pytest.fixture(scope="session")
def model_root(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("weights")


@pytest.fixture(scope="session")
def gdino_dir(model_root: Path) -> Path:
    _need_transformers()
    from tests.models import tiny_models

    return tiny_models.grounding_dino(model_root)


@pytest.fixture(scope="session")
def owlv2_dir(model_root: Path) -> Path:
    _need_transformers()
    from tests.models import tiny_models

    return tiny_models.owlv2(model_root)


@pytest.fixture(scope="session")
def blip2_dir(model_root: Path) -> Path:
    _need_transformers()
    from tests.models import tiny_models

    return tiny_models.blip2_itm(model_root)


@pytest.fixture(scope="session")
def sam_dir(model_root: Path) -> Path:
    _need_transformers()
    from tests.models import tiny_models

    return tiny_models.sam(model_root)


@pytest.fixture(scope="session")
def smooth_rgb() -> np.ndarray:
    """A smooth 480x640 test image (gradients and blobs, like a rendered view)."""
    yy, xx = np.mgrid[0:480, 0:640].astype(np.float64)
    r = 127 + 100 * np.sin(xx / 57.0) * np.cos(yy / 43.0)
    g = 255 * xx / 639.0
    b = 127 + 120 * np.cos((xx + yy) / 91.0)
    return np.clip(np.stack([r, g, b], axis=-1), 0, 255).astype(np.uint8)


@pytest.fixture(scope="session")
def noise_rgb() -> np.ndarray:
    return np.random.default_rng(3).integers(0, 256, (480, 640, 3), dtype=np.uint8)
