"""``--seed`` means one thing in every command (the run seed: perception noise), and the
dataset's seed has its own name, ``--dataset-seed``, in every command that builds one."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import typer

from sernav.cli import app


def commands(group: Any, prefix: str = "") -> Iterator[tuple[str, Any]]:
    """Every leaf command of the CLI with its full name (``"viz fields"``)."""
    sub = getattr(group, "commands", None)
    if sub:
        for name, command in sub.items():
            yield from commands(command, f"{prefix} {name}".strip())
    else:
        yield prefix, group


def options(command: Any) -> dict[str, Any]:
    return {flag: p for p in command.params if p.param_type_name == "option" for flag in p.opts}


ALL = dict(commands(typer.main.get_command(app)))


def test_every_seed_option_is_the_run_seed() -> None:
    with_seed = {name for name, c in ALL.items() if "--seed" in options(c)}
    assert with_seed == {
        "eval",
        "robot eval",
        "bench",
        "viz fields",
        "calibrate",
        "activation-audit",
    }
    for name in with_seed:
        assert (options(ALL[name])["--seed"].help or "").startswith("Run seed"), name


def test_every_command_that_loads_a_named_dataset_takes_dataset_seed() -> None:
    for name in (
        "eval",
        "robot eval",
        "bench",
        "render",
        "viz fields",
        "dataset build",
        "activation-audit",
    ):
        option = options(ALL[name]).get("--dataset-seed")
        assert option is not None, name
        assert (option.help or "").startswith("Dataset seed"), name


def test_every_command_that_takes_a_dataset_seed_takes_the_benchmark_version() -> None:
    # The same houses exist at every benchmark version; a command that can pick other
    # houses must be able to pick the world they are built in.
    with_dataset_seed = {name for name, c in ALL.items() if "--dataset-seed" in options(c)}
    assert {"render", "bench", "robot eval", "kappa-precision"} <= with_dataset_seed
    for name in with_dataset_seed:
        option = options(ALL[name]).get("--benchmark-version")
        assert option is not None, name
        assert (option.help or "").startswith("Benchmark version"), name
