#!/usr/bin/env bash
# Install Ray into the active (CI) virtual environment so the Ray-backend tests of the
# experiment harness (tests/experiments/test_harness_ray.py) run on a local Ray instance
# instead of being skipped. Call it from .ci/run after the venv is activated:
#   bash .ci/ray.sh
set -euo pipefail
cd "$(dirname "$0")/.."
python -m pip install --quiet -e ".[ray]"
python -c "import ray; print('ray', ray.__version__)"
