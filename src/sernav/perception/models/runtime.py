"""Lazy imports of the optional model libraries, device checks and local weight paths.

Every third-party model library is imported through :func:`require` inside the adapter that
needs it, so ``import sernav`` never pulls in torch; a missing library is a one-line
:class:`~sernav.errors.ConfigError` that names the extra to install.
"""

from __future__ import annotations

import importlib
from pathlib import Path
from types import ModuleType
from typing import Any

from sernav.errors import ConfigError

#: Which pip extra of sernav provides a module.
_EXTRAS = {
    "torch": "models",
    "transformers": "models",
    "onnxruntime": "yolo",
    "ultralytics": "yolo",
    "mobile_sam": "mobilesam",
}


def require(module: str, what: str) -> ModuleType:
    """Import ``module`` or fail with a one-line error saying ``what`` needs it."""
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        top = module.split(".")[0]
        extra = _EXTRAS.get(top)
        hint = f" (pip install 'sernav[{extra}]')" if extra else ""
        raise ConfigError(f"{what} needs the Python package '{top}'{hint}: {exc}") from exc


def local_weights(path: Path | None, field: str, *, folder: bool | None = None) -> Path:
    """An existing local weights path; ``folder`` True/False also checks its kind."""
    if path is None:
        raise ConfigError(f"perception: field '{field}' is required")
    if not path.exists():
        raise ConfigError(
            f"perception: field '{field}': {path} does not exist (weights are never downloaded)"
        )
    if folder is True and not path.is_dir():
        raise ConfigError(f"perception: field '{field}': {path} must be a model folder")
    if folder is False and not path.is_file():
        raise ConfigError(f"perception: field '{field}': {path} must be a file")
    return path


def torch_device(device: str) -> Any:
    """``torch.device`` for ``cpu`` / ``cuda``; asking for CUDA without a GPU is an error."""
    torch = require("torch", "real perception models")
    if device == "cuda" and not torch.cuda.is_available():
        raise ConfigError("perception: field 'device': cuda requested but torch sees no GPU")
    return torch.device(device)


def load_pretrained(cls: Any, path: Path, what: str, **kwargs: Any) -> Any:
    """``cls.from_pretrained(path)`` from local files only, errors as one line."""
    try:
        return cls.from_pretrained(str(path), local_files_only=True, **kwargs)
    except (OSError, ValueError, KeyError) as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise ConfigError(f"{what}: cannot load {path}: {first}") from exc
