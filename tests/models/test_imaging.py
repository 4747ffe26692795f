"""Fast pre-processing == the transformers processors' (up to resampling rounding)."""

from __future__ import annotations

import numpy as np
import pytest

from sernav.perception.models.imaging import Normalization, padded_blob, resize, to_blob

IMAGENET = Normalization.of([0.485, 0.456, 0.406], [0.229, 0.224, 0.225])


def reference_blob(rgb: np.ndarray, norm: Normalization) -> np.ndarray:
    x = rgb.astype(np.float64) / 255.0
    return ((x - np.array(norm.mean)) / np.array(norm.std)).transpose(2, 0, 1)


def test_to_blob_is_exact(noise_rgb: np.ndarray) -> None:
    blob = to_blob(noise_rgb, IMAGENET)
    assert blob.dtype == np.float32 and blob.shape == (3, 480, 640)
    np.testing.assert_allclose(blob, reference_blob(noise_rgb, IMAGENET), atol=1e-5)


def test_padded_blob_pads_bottom_right(noise_rgb: np.ndarray) -> None:
    small = noise_rgb[:30, :50]
    out = padded_blob(small, IMAGENET, 64, 64, raw_pad=0.0)
    np.testing.assert_allclose(out[:, :30, :50], reference_blob(small, IMAGENET), atol=1e-5)
    pad = (0.0 - np.array(IMAGENET.mean)) / np.array(IMAGENET.std)
    np.testing.assert_allclose(out[:, 30:, :], np.broadcast_to(pad[:, None, None], (3, 34, 64)))
    np.testing.assert_allclose(out[:, :30, 50:], np.broadcast_to(pad[:, None, None], (3, 30, 14)))


def test_resize_shapes_and_identity(smooth_rgb: np.ndarray) -> None:
    assert resize(smooth_rgb, 480, 640) is smooth_rgb
    assert resize(smooth_rgb, 800, 1066).shape == (800, 1066, 3)
    assert resize(smooth_rgb, 224, 224, "bicubic").shape == (224, 224, 3)


def _transformers() -> object:
    pytest.importorskip("torch", reason="torch is not installed (extra 'models')")
    return pytest.importorskip("transformers", reason="transformers is not installed")


def _close(ours: np.ndarray, theirs: np.ndarray, mean_tol: float, max_tol: float) -> None:
    assert ours.shape == theirs.shape
    diff = np.abs(ours - theirs)
    assert float(diff.mean()) < mean_tol, float(diff.mean())
    assert float(diff.max()) < max_tol, float(diff.max())


def test_grounding_dino_preprocessing_matches_transformers(smooth_rgb: np.ndarray) -> None:
    transformers = _transformers()
    from transformers.image_transforms import get_size_with_aspect_ratio

    proc = transformers.GroundingDinoImageProcessorPil()  # type: ignore[attr-defined]
    theirs = proc(images=smooth_rgb, return_tensors="np")["pixel_values"][0]
    h, w = get_size_with_aspect_ratio((480, 640), 800, 1333)
    norm = Normalization.of(proc.image_mean, proc.image_std)
    ours = to_blob(resize(smooth_rgb, h, w, "bilinear"), norm)
    _close(ours, theirs, 0.01, 0.1)


def test_owlv2_preprocessing_matches_transformers(smooth_rgb: np.ndarray) -> None:
    transformers = _transformers()
    proc = transformers.Owlv2ImageProcessorPil()  # type: ignore[attr-defined]
    theirs = proc(images=smooth_rgb, return_tensors="np")["pixel_values"][0]
    square = np.zeros((640, 640, 3), np.uint8)
    square[:480] = smooth_rgb
    ours = to_blob(resize(square, 960, 960), Normalization.of(proc.image_mean, proc.image_std))
    # The pad edge row is blended differently (scipy mirror vs OpenCV replicate): mean only.
    _close(ours, theirs, 0.01, 1.0)


def test_sam_preprocessing_matches_transformers(smooth_rgb: np.ndarray) -> None:
    transformers = _transformers()
    proc = transformers.SamImageProcessorPil()  # type: ignore[attr-defined]
    theirs = proc(images=smooth_rgb, return_tensors="np")["pixel_values"][0]
    ours = padded_blob(
        resize(smooth_rgb, 768, 1024), Normalization.of(proc.image_mean, proc.image_std), 1024, 1024
    )
    ours[:, 768:, :] = 0.0
    _close(ours, theirs, 0.01, 0.1)


def test_blip_preprocessing_matches_transformers(smooth_rgb: np.ndarray) -> None:
    transformers = _transformers()
    proc = transformers.BlipImageProcessorPil(size={"height": 224, "width": 224})  # type: ignore[attr-defined]
    theirs = proc(images=smooth_rgb, return_tensors="np")["pixel_values"][0]
    ours = to_blob(
        resize(smooth_rgb, 224, 224, "bicubic"), Normalization.of(proc.image_mean, proc.image_std)
    )
    # A 2.1-2.9x shrink: OpenCV's area filter vs PIL's antialiased bicubic.
    _close(ours, theirs, 0.03, 0.5)
