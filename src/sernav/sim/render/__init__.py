"""Renderers of the embedded simulator: boxes -> RGB, depth (z-distance) and instance ids.

``make_renderer`` picks a backend: ``"gl"`` (moderngl on a headless EGL context; Mesa
llvmpipe on CPU-only machines), ``"raster"`` (pure numpy, same images, slower) or ``"auto"``
(GL if a context can be made, else raster). It reports its choice once through ``notify``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Literal

from sernav.geometry import CameraIntrinsics
from sernav.sim.render.output import Renderer, RendererUnavailableError, RenderOutput
from sernav.sim.render.raster import RasterRenderer
from sernav.sim.render.shading import RenderSettings
from sernav.sim.scene import RenderGeometry

Backend = Literal["auto", "gl", "raster"]

__all__ = [
    "Backend",
    "RenderOutput",
    "RenderSettings",
    "Renderer",
    "RendererUnavailableError",
    "make_renderer",
]


def make_renderer(
    geometry: RenderGeometry,
    intrinsics: CameraIntrinsics,
    backend: Backend = "auto",
    notify: Callable[[str], None] | None = None,
    settings: RenderSettings | None = None,
) -> Renderer:
    """A renderer for ``geometry``; reuse it for other scenes with ``set_geometry``.

    ``"gl"`` raises :class:`RendererUnavailableError` when no GL context can be made; ``"auto"``
    then falls back to the raster backend. ``notify`` receives one line naming the backend
    chosen and why. ``settings`` defaults to ``RenderSettings()``. Close the renderer (or use
    it as a context manager) to free its GL context.
    """
    chosen = settings if settings is not None else RenderSettings()

    def tell(message: str) -> None:
        if notify is not None:
            notify(message)

    if backend == "raster":
        tell("renderer: numpy raster backend (requested)")
        return RasterRenderer(geometry, intrinsics, chosen)
    if backend not in ("gl", "auto"):
        raise ValueError(f"unknown renderer backend {backend!r} (auto, gl or raster)")

    # Imported here (moderngl is heavy) and looked up at call time so tests can replace
    # the context factory.
    from sernav.sim.render import gl

    renderer = gl.GLRenderer(geometry, intrinsics, chosen, context_factory=gl.create_egl_context)
    try:
        renderer.ensure_ready()
        description = renderer.description
    except RendererUnavailableError as exc:
        renderer.close()
        if backend == "gl":
            raise
        tell(f"renderer: numpy raster backend (slower, same images); GL unavailable: {exc}")
        return RasterRenderer(geometry, intrinsics, chosen)
    how = "requested" if backend == "gl" else "headless EGL context available"
    tell(f"renderer: GL backend ({how}): {description}")
    return renderer
