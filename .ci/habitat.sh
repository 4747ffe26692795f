#!/usr/bin/env bash
# habitat-lab cross-check in its own venv: habitat-lab from PyPI pins numpy 1.26, so this also
# runs sernav on numpy 1.x. habitat-sim is not installed: the tests supply stand-in modules
# for habitat_sim / magnum and register the embedded simulator as a habitat Simulator.
set -euo pipefail
cd "$(dirname "$0")/.."
venv=.venv-habitat
python3 -m venv "$venv"
# shellcheck disable=SC1091
. "$venv/bin/activate"
python -m pip install --quiet --upgrade pip
echo "numpy==1.26.4" > "$venv/constraints.txt"
python -m pip install --quiet -c "$venv/constraints.txt" "numpy==1.26.4" habitat-lab
python -m pip install --quiet -c "$venv/constraints.txt" -e ".[test]"
python -c "import numpy; assert numpy.__version__.startswith('1.'), numpy.__version__; print('numpy', numpy.__version__)"
set +e
python -m pytest -q -p no:cacheprovider tests/habitat
code=$?
set -e
if [ "$code" -eq 5 ]; then
  echo "tests/habitat: no tests collected" >&2
  exit 1
fi
exit "$code"
