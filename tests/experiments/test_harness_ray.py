"""The Ray backend on a local Ray instance gives the local backend's per-episode results."""

from __future__ import annotations

from pathlib import Path

import pytest
from tests.experiments.harness_fixtures import comparable, small_experiment

from sernav.errors import ConfigError
from sernav.experiments.harness.backends import make_backend
from sernav.experiments.harness.run import STORE_FILE, run_experiment
from sernav.experiments.store import ResultsStore

pytestmark = pytest.mark.slow


def test_ray_matches_local(tmp_path: Path) -> None:
    pytest.importorskip("ray", reason="Ray is not installed (pip install 'sernav[ray]')")
    exp = small_experiment(tmp_path)
    local = run_experiment(exp, tmp_path / "local", episodes=2, workers=2, backend="local")
    remote = run_experiment(exp, tmp_path / "ray", episodes=2, workers=2, backend="ray")
    assert local.new_episodes == remote.new_episodes == 4
    a = comparable(ResultsStore(tmp_path / "local" / STORE_FILE).records())
    b = comparable(ResultsStore(tmp_path / "ray" / STORE_FILE).records())
    assert len(a) == 4 and a == b
    assert (tmp_path / "ray" / "small" / "report.md").exists()


def test_backend_names_are_checked() -> None:
    with pytest.raises(ConfigError, match="local or ray"):
        make_backend("slurm", 1)
    with pytest.raises(ConfigError, match="only used with --backend ray"):
        make_backend("local", 1, "auto")
    with pytest.raises(ConfigError, match="at least one worker"):
        make_backend("local", 0)
