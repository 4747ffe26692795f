"""Grid axes: the names an experiment may vary, and where each lives in an EvalConfig."""

from __future__ import annotations

import math
from typing import Final, Literal, get_args

Axis = Literal[
    "agent",
    "variant",
    "placement",
    "dataset",
    "split",
    "context_strength",
    "noise",
    "noise_scale",
    "relations",
    "radius",
    "theta",
    "kappa",
    "oracle_goal",
]
#: bool first, so that pydantic keeps a YAML true as True rather than 1.
Scalar = str | bool | int | float
AXES: Final[tuple[str, ...]] = get_args(Axis)

#: Axis name -> dotted path of the EvalConfig field it sets.
AXIS_PATHS: Final[dict[str, str]] = {
    "agent": "agent.name",
    "variant": "agent.sernav.variant",
    "placement": "agent.sernav.decision.hypothesis_placement",
    "dataset": "dataset",
    "split": "split",
    "context_strength": "context_strength",
    "noise": "perception.noise",
    "noise_scale": "perception.noise_scale",
    "relations": "agent.sernav.relations",
    "radius": "agent.sernav.decision.radius",
    "theta": "agent.sernav.decision.theta",
    # the scale of sigma (Eq. 5), our choice: docs/method.md, the kappa rule
    "kappa": "agent.sernav.decision.kappa",
    # an oracle row (docs/method.md, "Oracle rows"): true or false
    "oracle_goal": "agent.sernav.oracle_goal_hypothesis",
}
#: The value of an axis whose setting a config dump leaves out at its default (options added
#: after runs were recorded keep those runs' identities).
OMITTED_DEFAULTS: Final[dict[str, Scalar]] = {
    "context_strength": 1.0,
    "placement": "at_context",
    "oracle_goal": False,
}
#: Axes whose values are numbers (plotted on a numeric x axis, compared with a tolerance).
NUMERIC_AXES: Final = frozenset({"context_strength", "noise_scale", "radius", "theta", "kappa"})
#: Axes whose values are true or false.
BOOLEAN_AXES: Final = frozenset({"oracle_goal"})
#: Axes whose value may name a file (relative paths are taken from the config's folder).
FILE_AXES: Final = frozenset({"dataset", "noise", "relations"})
FILE_SUFFIXES: Final = (".yaml", ".yml", ".json", ".json.gz")


def looks_like_file(value: str) -> bool:
    """Whether an axis value names a file rather than a built-in (``hm3d-like``, ``gdino``)."""
    return value.endswith(FILE_SUFFIXES)


def same_value(a: Scalar, b: Scalar) -> bool:
    """Axis values are equal (numbers within 1e-9, so 2.3 from YAML matches 2.3)."""
    if isinstance(a, int | float) and isinstance(b, int | float):
        return math.isclose(float(a), float(b), rel_tol=0.0, abs_tol=1e-9)
    return str(a) == str(b)


def format_value(value: Scalar) -> str:
    """Short text of an axis value for labels and ids (``2.3``, ``1``, ``gdino``)."""
    if isinstance(value, bool):
        return "true" if value else "false"  # as YAML writes it
    if isinstance(value, float):
        return f"{value:g}"
    return str(value)


def read_axis(data: dict[str, object], axis: str) -> object:
    """The value at an axis's dotted path in a config dict (None where the dict has no such
    path, as a run identity has no ``agent.sernav`` section for a baseline)."""
    node: object = data
    for part in AXIS_PATHS[axis].split("."):
        if not isinstance(node, dict) or part not in node:
            return None
        node = node[part]
    return node


def write_axis(data: dict[str, object], axis: str, value: object) -> None:
    """Set the value of an axis, or of a dotted EvalConfig path such as
    ``env.max_episode_steps``, in a config dict (creating sub-dicts)."""
    *parents, leaf = AXIS_PATHS.get(axis, axis).split(".")
    node = data
    for part in parents:
        child = node.setdefault(part, {})
        if not isinstance(child, dict):
            raise TypeError(f"{part} is not a mapping")
        node = child
    node[leaf] = value
