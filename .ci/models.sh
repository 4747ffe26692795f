#!/usr/bin/env bash
# Real-model adapter tests in their own venv: CPU torch (never PyPI torchvision), transformers,
# onnx + onnxruntime. Tiny random models are built by the tests; nothing is downloaded at run
# time. Fails on any error, and when pytest collects no test.
set -euo pipefail
cd "$(dirname "$0")/.."
venv=.venv-models
python3 -m venv "$venv"
# shellcheck disable=SC1091
. "$venv/bin/activate"
python -m pip install --quiet --upgrade pip
# torch first and pinned: 2.13.0 resolves to the CPU build; a bare "torch" pulls CUDA wheels.
python -m pip install --quiet "torch==2.13.0"
python -m pip install --quiet "transformers>=5,<6" "onnx>=1.16" "onnxruntime>=1.18" pillow
python -m pip install --quiet -e ".[test]"
python - <<'PY'
import importlib.util
import sys

if importlib.util.find_spec("torchvision") is not None:
    sys.exit("torchvision is installed beside the CPU torch: it breaks transformers imports")
import onnxruntime
import torch
import transformers

print("torch", torch.__version__, "transformers", transformers.__version__,
      "onnxruntime", onnxruntime.__version__)
PY
set +e
python -m pytest -q -p no:cacheprovider tests/models
code=$?
set -e
if [ "$code" -eq 5 ]; then
  echo "tests/models: no tests collected" >&2
  exit 1
fi
exit "$code"
