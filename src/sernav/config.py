"""The typed configuration system: pydantic models loaded from YAML with one-line errors.

Every configuration object in sernav is a :class:`StrictModel` (unknown keys are errors,
values are validated) and is read through :func:`load_yaml_model`, which turns any problem
into a :class:`~sernav.errors.ConfigError` naming the file and the field.
"""

from __future__ import annotations

import difflib
import hashlib
import json
import re
import typing
from collections.abc import Callable, Mapping
from importlib import resources
from pathlib import Path
from typing import Any, Final, Literal, TypeVar, get_args

import yaml
from pydantic import BaseModel, ConfigDict, ValidationError
from pydantic_core import ErrorDetails

from sernav.errors import ConfigError

M = TypeVar("M", bound="StrictModel")


class StrictModel(BaseModel):
    """Base for config models: frozen, no unknown keys, no infinite or NaN numbers (an
    infinity would pass every range check, then travel to the workers as JSON ``null``)."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    def config_hash(self) -> str:
        """Stable short hash of the model's content (used for cache folders)."""
        blob = json.dumps(self.model_dump(mode="json"), sort_keys=True).encode()
        return hashlib.sha256(blob).hexdigest()[:16]


def format_validation_error(
    err: ValidationError,
    source: str,
    model: type[BaseModel] | None = None,
    at: str = "",
    locate: Callable[[str], str] | None = None,
) -> str:
    """The first problem of a pydantic error as ``source: field 'path': message``.

    An unknown key is reported before the missing fields of the same error: a misspelled key
    is one mistake, not a missing required field (with ``model``, the message suggests the
    field it was probably meant to be). A model validator that names its field relative to
    its model (``"field 'x': ..."``) gets the full path. ``at`` prefixes every path (the
    location of ``data`` inside a larger file, e.g. ``"base"``); ``locate`` maps a field's
    dotted path to where it was written, for data assembled from several places.
    """
    errors = err.errors()
    first = next((e for e in errors if e["type"] == "extra_forbidden"), errors[0])
    loc = [str(p) for p in first["loc"]]
    message = str(first["msg"])
    if first["type"] == "extra_forbidden":
        hint = _suggestion(model, first["loc"], errors) if model is not None else None
        message = "unknown field" + (f", did you mean '{hint}'?" if hint else "")
        message += " (Extra inputs are not permitted)"
    elif first["type"] == "value_error":
        message = str(first.get("ctx", {}).get("error", message))
        match = _RELATIVE_FIELD.match(message)
        if match is not None:
            loc.extend(match.group(1).split("."))
            message = match.group(2)
    path = ".".join([*([at] if at else []), *loc])
    if locate is not None and path:
        path = locate(path)
    if not path:
        return f"{source}: {message}"
    return f"{source}: field '{path}': {message}"


_RELATIVE_FIELD = re.compile(r"^field '([^']+)': (.*)$", re.DOTALL)


def _suggestion(
    model: type[BaseModel], loc: tuple[int | str, ...], errors: list[ErrorDetails]
) -> str | None:
    """The field an unknown key at ``loc`` was probably meant to be: the closest name among
    the fields of the model at that place (missing ones first)."""
    *parents, name = loc
    missing = [
        str(e["loc"][-1])
        for e in errors
        if e["type"] == "missing" and tuple(e["loc"][:-1]) == tuple(parents)
    ]
    fields = _fields_at(model, parents)
    for candidates in (missing, fields):
        close = difflib.get_close_matches(str(name), candidates, n=1, cutoff=0.6)
        if close:
            return close[0]
    return None


def _fields_at(model: type[BaseModel], path: list[int | str]) -> list[str]:
    """Field names of the model found by following ``path`` from ``model`` (through
    sub-models, lists and dicts); empty when the path leads elsewhere."""
    current: type[BaseModel] | None = model
    for part in path:
        if current is None:
            return []
        info = current.model_fields.get(str(part))
        if info is not None:
            current = _model_in(info.annotation)
        # else: a list index or a dict key: the items are of the same model
    return list(current.model_fields) if current is not None else []


def _model_in(annotation: Any) -> type[BaseModel] | None:
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    for arg in typing.get_args(annotation):
        found = _model_in(arg)
        if found is not None:
            return found
    return None


#: PyYAML's safe loader, on libyaml where PyYAML was built with it (the same documents,
#: several times faster: the object catalog takes most of a second in pure Python).
_SAFE_LOADER: type[yaml.SafeLoader] = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def read_yaml(path: Path) -> Any:
    """Parse a YAML file; a file that cannot be read, is not UTF-8 or is not valid YAML is
    a one-line ConfigError naming the file."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read file ({exc.strerror})") from exc
    except UnicodeDecodeError as exc:
        raise ConfigError(
            f"{path}: not UTF-8 text (byte 0x{exc.object[exc.start]:02x} at offset "
            f"{exc.start}); save it as UTF-8"
        ) from exc
    try:
        return yaml.load(text, Loader=_SAFE_LOADER)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" line {mark.line + 1}" if mark is not None else ""
        raise ConfigError(f"{path}:{where} invalid YAML ({getattr(exc, 'problem', exc)})") from exc


def validate_model(model: type[M], data: Any, source: str, at: str = "") -> M:
    """Validate ``data`` as ``model``; errors name ``source`` and the field (``at``: where
    ``data`` sits in its file, prefixed to field paths)."""
    if data is None:
        data = {}
    if not isinstance(data, dict):
        where = f"field '{at}'" if at else "the top level"
        raise ConfigError(f"{source}: expected a mapping at {where}")
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        raise ConfigError(format_validation_error(exc, source, model, at)) from exc


def load_yaml_model(model: type[M], path: Path) -> M:
    """Read ``path`` and validate it as ``model``."""
    return validate_model(model, read_yaml(path), str(path))


def package_data_path(*parts: str) -> Path:
    """Path of a file shipped in ``sernav/data``."""
    return Path(str(resources.files("sernav").joinpath("data", *parts)))


#: Versions of the packaged benchmark: the named datasets' house and episode definitions and
#: the packaged noise profiles, together (docs/datasets.md, docs/perception.md). Version 2
#: is the calibration of issue 13; version 3 the whole-split calibration of issue 30.
BenchmarkVersion = Literal[2, 3]
BENCHMARK_VERSIONS: Final[tuple[int, ...]] = get_args(BenchmarkVersion)
#: What every command uses unless told otherwise (``--benchmark-version``): version 3 since
#: its check on other houses met the rule written before it ran (docs/perception.md).
DEFAULT_BENCHMARK_VERSION: Final[BenchmarkVersion] = 3
#: The version that run identities, cell ids and run folder names leave unsaid: the one
#: every result was made with before versions were named. A fixed number, not the default,
#: so that changing the default changes no identity of a run already on record.
IMPLICIT_BENCHMARK_VERSION: Final[BenchmarkVersion] = 2


def benchmark_version(value: int | None) -> BenchmarkVersion:
    """A ``--benchmark-version`` value checked (None: the default); a ConfigError names the
    versions there are."""
    if value is None:
        return DEFAULT_BENCHMARK_VERSION
    if value == 2:
        return 2
    if value == 3:
        return 3
    known = ", ".join(str(v) for v in BENCHMARK_VERSIONS)
    raise ConfigError(f"--benchmark-version {value}: no such benchmark version ({known})")


def asked_benchmark_version(value: int | None) -> BenchmarkVersion | None:
    """A ``--benchmark-version`` value checked, or None when none was given: the dataset's
    own default then (ovon-like's version for ovon-like, sernav.sim.ovon)."""
    return None if value is None else benchmark_version(value)


def benchmark_data_path(kind: str, name: str, version: BenchmarkVersion) -> Path:
    """The packaged YAML of a named dataset or noise profile (``kind``: ``datasets``,
    ``noise``) at a benchmark version: version 2's files sit in ``sernav/data/<kind>/``
    (where they always were, so nothing of version 2 moved), later versions' in
    ``sernav/data/<kind>/v<N>/``."""
    if version == 2:
        return package_data_path(kind, f"{name}.yaml")
    return package_data_path(kind, f"v{version}", f"{name}.yaml")


def apply_overrides(config: M, overrides: Mapping[str, object]) -> M:
    """A copy of ``config`` with dotted-path overrides (``"agent.sernav.theta": 0.5``;
    ``None`` values are skipped), validated again so a bad value gets the usual one-line
    error naming the command line.

    Settings the config was given are kept; those it left at their defaults are left out
    and take their defaults again, so a default that depends on another setting (ovon-like's
    benchmark version) follows an override of that setting."""
    data = config.model_dump(mode="json", exclude_unset=True)
    for path, value in overrides.items():
        if value is None:
            continue
        node = data
        *parents, leaf = path.split(".")
        for p in parents:
            node = node.setdefault(p, {})
        node[leaf] = str(value) if isinstance(value, Path) else value
    return validate_model(type(config), data, "command line")
