"""Permissive stand-in modules for ``habitat_sim``, ``magnum`` and ``corrade``.

habitat-lab (PyPI) imports habitat-sim and magnum at import time, but the ObjectNav Env,
task, sensors and measures never call them when the simulator is not habitat-sim. A
``sys.meta_path`` finder answers every import under those names with a module whose every
attribute is a permissive class (callable, subscriptable, inheritable, any attribute), so
``import habitat`` succeeds and our simulator can be registered in its place.
"""

from __future__ import annotations

import importlib.abc
import importlib.machinery
import sys
import types
from typing import Any

STUBBED = ("habitat_sim", "magnum", "corrade")


class _PermissiveMeta(type):
    def __getattr__(cls, name: str) -> Any:
        if name.startswith("__") and name.endswith("__"):
            raise AttributeError(name)
        return _make(name)

    def __getitem__(cls, item: Any) -> Any:
        return cls

    def __or__(cls, other: Any) -> Any:
        return cls

    def __ror__(cls, other: Any) -> Any:
        return cls

    def __iter__(cls) -> Any:
        return iter(())

    def __len__(cls) -> int:
        return 0


class _Permissive(metaclass=_PermissiveMeta):
    def __init__(self, *args: Any, **kwargs: Any) -> None:
        pass

    def __getattr__(self, name: str) -> Any:
        if name.startswith("__") and name.endswith("__"):
            raise AttributeError(name)
        return _make(name)()

    def __call__(self, *args: Any, **kwargs: Any) -> Any:
        return _Permissive()


def _make(name: str) -> type:
    return _PermissiveMeta(name, (_Permissive,), {})


class _StubModule(types.ModuleType):
    def __getattr__(self, name: str) -> Any:
        if name.startswith("__") and name.endswith("__"):
            raise AttributeError(name)
        value = _make(name)
        setattr(self, name, value)
        return value


class _Loader(importlib.abc.Loader):
    def create_module(self, spec: importlib.machinery.ModuleSpec) -> types.ModuleType:
        module = _StubModule(spec.name)
        module.__path__ = []  # a package: submodules resolve through the finder too
        module.__spec__ = spec
        return module

    def exec_module(self, module: types.ModuleType) -> None:
        return None


class StandInFinder(importlib.abc.MetaPathFinder):
    def find_spec(self, fullname: str, path: Any, target: Any = None) -> Any:
        if fullname.split(".")[0] in STUBBED:
            return importlib.machinery.ModuleSpec(fullname, _Loader(), is_package=True)
        return None


def install() -> bool:
    """Install the finder unless the real habitat-sim is importable; True when installed."""
    import importlib.util

    for finder in sys.meta_path:
        if isinstance(finder, StandInFinder):
            return True
    if importlib.util.find_spec("habitat_sim") is not None:
        return False
    sys.meta_path.insert(0, StandInFinder())
    return True
