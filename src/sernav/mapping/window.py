"""Rectangular windows of a map grid: the part of the map one update may touch."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from sernav.geometry import GridSpec


def episode_grid(resolution: float, half_extent_m: float) -> GridSpec:
    """Square grid centred on the episode origin (the start), covering +-``half_extent_m``."""
    n = math.ceil(2.0 * half_extent_m / resolution)
    half = 0.5 * n * resolution
    return GridSpec(origin=(-half, -half), resolution=resolution, shape=(n, n))


@dataclass(frozen=True)
class Window:
    """Cells ``[r0, r1) x [c0, c1)`` of a grid; may be empty."""

    r0: int
    r1: int
    c0: int
    c1: int

    @staticmethod
    def around_cells(cells: NDArray[np.integer], shape: tuple[int, int]) -> Window:
        """Smallest window holding ``(N, 2)`` cells, clipped to ``shape``."""
        c = np.asarray(cells).reshape(-1, 2)
        if c.shape[0] == 0:
            return Window(0, 0, 0, 0)
        lo = c.min(axis=0)
        hi = c.max(axis=0) + 1
        return Window(int(lo[0]), int(hi[0]), int(lo[1]), int(hi[1])).clip(shape)

    @property
    def empty(self) -> bool:
        return self.r1 <= self.r0 or self.c1 <= self.c0

    @property
    def shape(self) -> tuple[int, int]:
        return (max(self.r1 - self.r0, 0), max(self.c1 - self.c0, 0))

    @property
    def slices(self) -> tuple[slice, slice]:
        return (slice(self.r0, self.r1), slice(self.c0, self.c1))

    def clip(self, shape: tuple[int, int]) -> Window:
        return Window(
            max(self.r0, 0), min(self.r1, shape[0]), max(self.c0, 0), min(self.c1, shape[1])
        )

    def grow(self, margin: int, shape: tuple[int, int]) -> Window:
        """The window grown by ``margin`` cells on every side, clipped to ``shape``."""
        if self.empty:
            return self
        return Window(self.r0 - margin, self.r1 + margin, self.c0 - margin, self.c1 + margin).clip(
            shape
        )

    def union(self, other: Window) -> Window:
        if self.empty:
            return other
        if other.empty:
            return self
        return Window(
            min(self.r0, other.r0),
            max(self.r1, other.r1),
            min(self.c0, other.c0),
            max(self.c1, other.c1),
        )

    def inner(self, outer: Window) -> tuple[slice, slice]:
        """Slices that cut this window out of an array covering ``outer`` (which holds it)."""
        return (
            slice(self.r0 - outer.r0, self.r1 - outer.r0),
            slice(self.c0 - outer.c0, self.c1 - outer.c0),
        )

    def sub_spec(self, spec: GridSpec) -> GridSpec:
        """Grid of this window's cells in the metric frame of ``spec``."""
        res = spec.resolution
        origin = (spec.origin[0] + self.r0 * res, spec.origin[1] + self.c0 * res)
        return GridSpec(origin=origin, resolution=res, shape=self.shape)
