"""Checks made once before a run starts any episode, and the name of its results folder.

A setup problem (a relation file, a noise profile, a perception YAML, a damaged dataset, a
results folder that cannot be written or that belongs to another run) would otherwise fail
every episode and end up in the results as "failed episodes". Each check here raises a
one-line :class:`~sernav.errors.ConfigError` naming the problem, and none of them creates
anything, so a failed start leaves no folder behind.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from pathlib import Path
from typing import Any

from sernav.config import IMPLICIT_BENCHMARK_VERSION
from sernav.errors import ConfigError
from sernav.experiments.config import EvalConfig, PerceptionConfig
from sernav.experiments.perception_setup import PerceptionSetup
from sernav.perception.profiles import packaged_noise_profiles
from sernav.policy.config import AgentConfig
from sernav.policy.registry import build_agent
from sernav.sim.dataset import NAMED_DATASETS
from sernav.sim.generator.context import context_level_name
from sernav.vocabulary.relations import load_relations

RUN_FILE = "run.json"


# ----------------------------------------------------------------------------- setup


def check_setup(config: EvalConfig, vocabulary: str) -> None:
    """Build what every episode builds (perception and one agent) once: a bad noise
    profile, perception YAML, relation set or agent parameter raises here."""
    perception = config.perception
    if perception.models is not None:
        from sernav.perception.models.config import load_model_perception_config

        # The models themselves load in the workers; their config is checked here, and the
        # agent below is built on simulated perception (it does not depend on which).
        load_model_perception_config(Path(perception.models))
        perception = PerceptionConfig(noise="oracle")
    setup = PerceptionSetup(perception, config.seed, benchmark_version=config.benchmark_version)
    if config.agent.name == "sernav":
        # Read as the file is now (the agent registry keeps parsed sets for the process).
        load_relations(config.agent.sernav.relations, vocabulary)
    build_agent(config.agent, setup.bundle, config.env.sensor_spec(), vocabulary)


# ---------------------------------------------------------------------------- folder


def check_writable(folder: Path) -> None:
    """Raise if files cannot be written into ``folder`` (it, or the folder it would be
    created in, is a file or not writable); creates nothing."""
    folder = Path(folder)
    if folder.exists():
        if not folder.is_dir():
            raise ConfigError(f"{folder}: is a file, not a folder")
        _probe(folder, folder)
        return
    parent = folder.parent
    while not parent.exists() and parent != parent.parent:
        parent = parent.parent
    if not parent.is_dir():
        raise ConfigError(f"{folder}: cannot create the folder: {parent} is a file")
    _probe(parent, folder)


def _probe(where: Path, folder: Path) -> None:
    try:
        fd, name = tempfile.mkstemp(prefix=".sernav-write-check-", dir=where)
        os.close(fd)
        os.unlink(name)
    except OSError as exc:
        reason = exc.strerror or type(exc).__name__
        target = "" if where == folder else f" (in {where})"
        raise ConfigError(f"{folder}: cannot write there{target}: {reason}") from exc


def check_out_option(out: Path | str | None) -> None:
    """Refuse an empty ``--out`` (the shell's ``--out "$UNSET"``): it would name the current
    folder, and scatter results among whatever is there."""
    if out is not None and str(out).strip() in ("", "."):
        raise ConfigError(
            f"--out {str(out)!r}: name a results folder (an empty name would write into the "
            "current folder)"
        )


def check_identity(out_dir: Path, identity: dict[str, Any]) -> None:
    """Raise if ``out_dir`` holds the results of a run with another identity, naming the
    first setting that differs."""
    run_file = Path(out_dir) / RUN_FILE
    if not run_file.is_file():
        return
    try:
        previous = json.loads(run_file.read_text(encoding="utf-8"))["identity"]
    except (OSError, UnicodeDecodeError, ValueError, KeyError, TypeError) as exc:
        raise ConfigError(
            f"{run_file}: unreadable ({type(exc).__name__}); use another --out folder"
        ) from exc
    difference = first_difference(previous, identity)
    if difference is not None:
        raise ConfigError(
            f"{out_dir}: holds results of a different run configuration ({difference}); use "
            "another --out folder, or the same options as before to resume"
        )


def first_difference(before: Any, now: Any, path: str = "") -> str | None:
    """The first setting in which two run identities differ, as ``"field: A there, B now"``
    (None when they are equal)."""
    if isinstance(before, dict) and isinstance(now, dict):
        # A section's ``name`` first: another agent, not its parameters, is the difference.
        for key in sorted(set(before) | set(now), key=lambda k: (k != "name", str(k))):
            where = f"{path}.{key}" if path else str(key)
            if key not in before:
                return f"{where}: not set there, {_text(now[key])} now"
            if key not in now:
                return f"{where}: {_text(before[key])} there, not set now"
            found = first_difference(before[key], now[key], where)
            if found is not None:
                return found
        return None
    if before == now:
        return None
    return f"{path or 'identity'}: {_text(before)} there, {_text(now)} now"


def _text(value: Any) -> str:
    return json.dumps(value, sort_keys=True)


def write_run_file(out_dir: Path, identity: dict[str, Any], split_file: Path) -> None:
    """Claim ``out_dir`` for a run (after every check passed)."""
    from sernav.experiments.store import ResultsWriteError, write_text_atomic

    out_dir.mkdir(parents=True, exist_ok=True)
    text = json.dumps({"identity": identity, "split_file": str(split_file)}, indent=2)
    try:
        write_text_atomic(out_dir / RUN_FILE, text)
    except ResultsWriteError as exc:  # before any episode: a setup problem (exit 2)
        raise ConfigError(str(exc)) from exc


# ------------------------------------------------------------------------------ name


def default_out_dir(config: EvalConfig, root: Path = Path("out")) -> Path:
    """``out/<dataset>-<split>-<agent>-<noise>[-...]``: a name that differs whenever a
    setting that defines the results differs.

    The common settings are spelled out when they are not the default (``-x2`` for noise
    scale 2, ``-rel-random7``, ``-seed3``, ``-dseed5``); any other difference from the
    agent's defaults (env, agent parameters, a file given by path) adds a short hash of
    the run identity.
    """
    agent = config.agent
    parts = [_stem(config.dataset), config.split]
    parts.append(agent.name if agent.variant == "full" else f"{agent.name}-{agent.variant}")
    perception = config.perception
    if perception.models is not None:
        parts.append(f"models-{_stem(str(perception.models))}")
    else:
        parts.append(_stem(perception.noise))
        if perception.noise_scale != 1.0:
            parts.append(f"x{_number(perception.noise_scale)}")
    if agent.name == "sernav" and agent.sernav.relations != "default":
        parts.append("rel-" + _stem(agent.sernav.relations).replace(":", ""))
    if agent.name == "sernav" and agent.sernav.oracle_goal_hypothesis:
        parts.append("oracle-goal")  # an oracle row says so in its folder's name
    if agent.name == "sernav" and agent.sernav.decision.hypothesis_placement != "at_context":
        parts.append("psi-" + agent.sernav.decision.hypothesis_placement.replace("_", "-"))
    if config.goal is not None:
        parts.append("goal-" + "_".join(config.goal.lower().split()).replace("/", "_"))
    if config.seed != 0:
        parts.append(f"seed{config.seed}")
    if config.dataset_seed is not None:
        parts.append(f"dseed{config.dataset_seed}")
    if config.context_strength is not None:
        parts.append(f"ctx-{context_level_name(config.context_strength)}")
    if config.benchmark_version != IMPLICIT_BENCHMARK_VERSION:
        parts.append(f"v{config.benchmark_version}")
    rest = _unnamed(config)
    if rest != _unnamed(EvalConfig(agent=AgentConfig(name=agent.name))):
        blob = json.dumps(config.run_identity(), sort_keys=True).encode("utf-8")
        parts.append(hashlib.sha256(blob).hexdigest()[:8])
    return Path(root) / "-".join(parts)


def _stem(value: str) -> str:
    name = Path(value).name
    for suffix in (".json.gz", ".yaml", ".yml", ".json"):
        if name.endswith(suffix):
            name = name[: -len(suffix)]
            break
    return name.replace("+", "_")


def _number(value: float) -> str:
    short = f"{value:g}"
    return short if float(short) == value else repr(value)


def _unnamed(config: EvalConfig) -> dict[str, Any]:
    """The run identity without the settings :func:`default_out_dir` spells out exactly."""
    identity: dict[str, Any] = config.run_identity()
    # The versions follow from the dataset, the noise and the benchmark version, which are
    # spelled out (or stay in the identity when given as files).
    for key in (
        "split",
        "seed",
        "dataset_seed",
        "goal",
        "context_strength",
        "benchmark_version",
        "versions",
    ):
        identity.pop(key, None)
    if config.dataset in NAMED_DATASETS:
        identity.pop("dataset", None)
    perception = identity["perception"]
    perception.pop("noise_scale", None)
    if config.perception.noise in packaged_noise_profiles():
        perception.pop("noise", None)
    agent = identity["agent"]
    agent.pop("name", None)
    sernav = agent.get("sernav")
    if isinstance(sernav, dict):
        sernav.pop("variant", None)
        relations = str(sernav.get("relations", "default"))
        if relations == "default" or relations.startswith("random:"):
            sernav.pop("relations", None)
    return identity
