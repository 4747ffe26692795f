"""The embedded ObjectNav simulator (knows nothing of agents or policies)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from sernav.sim.env import EnvConfig, ObjectNavEnv

__all__ = ["make_env"]


def make_env(
    dataset: str | Path,
    split: str = "val",
    *,
    seed: int | None = None,
    config: EnvConfig | None = None,
    cache_dir: Path | None = None,
    notify: Callable[[str], None] | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> ObjectNavEnv:
    """An environment over a named dataset (``hm3d-like``), a dataset YAML or a split json.gz.

    See :func:`sernav.sim.factory.make_env`.
    """
    from sernav.sim.factory import make_env as _make_env

    return _make_env(
        dataset,
        split,
        seed=seed,
        config=config,
        cache_dir=cache_dir,
        notify=notify,
        progress=progress,
    )
