"""Experiment configs: every shipped YAML parses and expands; bad ones fail in one line."""

from __future__ import annotations

from pathlib import Path

import pytest
import typer
from typer.testing import CliRunner

from sernav.cli.experiment import experiment_command
from sernav.errors import ConfigError
from sernav.experiments.harness.aggregate import value_label
from sernav.experiments.harness.axes import same_value
from sernav.experiments.harness.cells import expand_cells
from sernav.experiments.harness.spec import Experiment, load_experiment_spec, parse_pin
from sernav.sim.generator.context import CONTEXT_LEVELS

CONFIGS = Path(__file__).resolve().parents[2] / "configs"
EXPECTED = (
    "table1_main",
    "table2_ablation",
    "table3_detectors",
    "table4_efficiency",
    "table5_relations",
    "fig_sensitivity",
    "robustness_noise",
    "context_sweep",
    "psi_h_rule",
)


def config_path(name: str) -> Path:
    return CONFIGS / f"{name}.yaml"


@pytest.mark.parametrize("name", EXPECTED)
def test_config_parses_and_expands(name: str) -> None:
    experiment = Experiment.load(config_path(name))
    assert experiment.spec.name == name
    cells = expand_cells(experiment)
    assert cells
    assert len({c.id for c in cells}) == len(cells)
    for c in cells:
        assert c.config.split == "val"  # full runs by default; tests pin val-mini


def test_table1_covers_agents_datasets_and_detectors() -> None:
    cells = expand_cells(Experiment.load(config_path("table1_main")))
    combos = {(c.axes["agent"], c.axes["dataset"], c.axes["noise"]) for c in cells}
    assert combos == {
        (a, d, n)
        for a in ("frontier", "vlfm", "apexnav", "sernav")
        for d in ("hm3d-like", "mp3d-like")
        for n in ("yolo+gdino", "gdino")
    }


def test_sensitivity_sweeps_r_and_theta_around_the_defaults() -> None:
    cells = expand_cells(Experiment.load(config_path("fig_sensitivity")))
    radii = sorted({float(c.axes["radius"]) for c in cells})
    thetas = sorted({float(c.axes["theta"]) for c in cells})
    assert radii[0] == 1.0 and radii[-1] == 4.0 and 2.3 in radii
    assert thetas[0] == 0.25 and thetas[-1] == 0.65 and 0.45 in thetas
    defaults = [
        c for c in cells if same_value(c.axes["radius"], 2.3) and same_value(c.axes["theta"], 0.45)
    ]
    assert len(defaults) == 1  # in both sweeps, run once
    assert len(cells) == len(radii) + len(thetas) - 1


def test_robustness_sweeps_noise_for_every_agent() -> None:
    cells = expand_cells(Experiment.load(config_path("robustness_noise")))
    scales = sorted({float(c.axes["noise_scale"]) for c in cells})
    assert scales[0] == 0.0 and scales[-1] == 2.0
    for agent in ("frontier", "vlfm", "apexnav", "sernav"):
        assert sorted(float(c.axes["noise_scale"]) for c in cells if c.axes["agent"] == agent) == (
            scales
        )


def test_missing_relation_file_makes_a_cell_unavailable(tmp_path: Path) -> None:
    spec = load_experiment_spec(config_path("table5_relations"))
    cells = expand_cells(Experiment(spec, tmp_path, "t5"))  # no relations/ folder there
    llm = [c for c in cells if str(c.axes["relations"]).endswith(".yaml")]
    assert len(llm) == 3
    for c in llm:
        assert c.unavailable is not None and "not found" in c.unavailable
    assert all(
        c.unavailable is None for c in cells if not str(c.axes["relations"]).endswith(".yaml")
    )


def test_pins_collapse_axes() -> None:
    cells = expand_cells(
        Experiment.load(config_path("table1_main")),
        {"agent": "frontier", "split": "val-mini", "noise": "gdino"},
    )
    assert sorted(str(c.axes["dataset"]) for c in cells) == ["hm3d-like", "mp3d-like"]
    assert all(c.config.agent.name == "frontier" and c.config.split == "val-mini" for c in cells)


def test_cell_ids_are_content_addressed(tmp_path: Path) -> None:
    text = (
        "name: t\ntitle: t\nbase: {agent: {name: sernav}}\n"
        "grids: [{relations: [rel.yaml]}]\ntable: {rows: [relations], metrics: [success]}\n"
    )
    a, b = tmp_path / "a", tmp_path / "b"
    for folder in (a, b):
        folder.mkdir()
        (folder / "exp.yaml").write_text(text)
        (folder / "rel.yaml").write_text("version: 1\n")
    id_a = expand_cells(Experiment.load(a / "exp.yaml"))[0].id
    id_b = expand_cells(Experiment.load(b / "exp.yaml"))[0].id
    assert id_a == id_b  # same content, different checkout
    (b / "rel.yaml").write_text("version: 1\n# changed\n")
    assert expand_cells(Experiment.load(b / "exp.yaml"))[0].id != id_a


def test_an_identical_cell_in_two_experiments_has_one_id() -> None:
    pins = {"split": "val-mini"}
    t2 = expand_cells(Experiment.load(config_path("table2_ablation")), pins)
    t5 = expand_cells(Experiment.load(config_path("table5_relations")), pins)
    full = [c.id for c in t2 if c.axes["variant"] == "full"]
    default = [c.id for c in t5 if c.axes["relations"] == "default"]
    assert full == default


BAD = {
    "unknown axis": ("grids: [{colour: [red]}]", "grids.0.colour"),
    "number axis given a name": ("grids: [{radius: [wide]}]", "radius"),
    "name axis given a number": ("grids: [{agent: [3]}]", "agent"),
    "true-or-false axis given a number": ("grids: [{oracle_goal: [1]}]", "not true or false"),
    "run-level field in base": ("base: {workers: 4}\ngrids: [{agent: [frontier]}]", "workers"),
    "bad agent": ("grids: [{agent: [robot]}]", "agent"),
}


def test_kappa_is_a_numeric_sernav_axis(tmp_path: Path) -> None:
    path = tmp_path / "kappa.yaml"
    path.write_text(
        "name: k\ntitle: t\nbase: {split: val-mini}\n"
        "grids: [{agent: [sernav, frontier], kappa: [1.5, 2.0]}]\n"
        "table: {rows: [agent], columns: [kappa], metrics: [success]}\n"
        "paired: [{axis: kappa, reference: 1.5}]\n"
    )
    cells = expand_cells(Experiment.load(path))
    sernav = {c.axes["kappa"]: c for c in cells if c.axes["agent"] == "sernav"}
    assert {k: c.config.agent.sernav.decision.kappa for k, c in sernav.items()} == {
        1.5: 1.5,
        2.0: 2.0,
    }
    assert sernav[1.5].id != sernav[2.0].id
    # the nearest frontier has no kappa: both grid points are one cell
    assert len({c.id for c in cells if c.axes["agent"] == "frontier"}) == 1
    assert parse_pin("kappa=2.25") == ("kappa", 2.25)


def test_the_oracle_rows_pair_each_oracle_with_sernav_full() -> None:
    pins = {"split": "val-mini"}
    cells = expand_cells(Experiment.load(config_path("oracle_rows")), pins)
    rows = {(c.axes["variant"], c.axes["relations"], c.axes["oracle_goal"]): c for c in cells}
    assert set(rows) == {
        ("full", "default", False),
        ("no_activation", "default", False),
        ("full", "oracle:world-truth", False),
        ("full", "default", True),
    }
    assert rows["full", "default", True].config.agent.sernav.oracle_goal_hypothesis
    assert [c.config.agent.sernav.oracle_goal_hypothesis for c in cells].count(True) == 1
    # the reference and the floor are Table 2's own cells (run once in a shared store)
    t2 = {
        c.axes["variant"]: c.id
        for c in expand_cells(Experiment.load(config_path("table2_ablation")), pins)
    }
    assert rows["full", "default", False].id == t2["full"]
    assert rows["no_activation", "default", False].id == t2["no_activation"]
    assert value_label(Experiment.load(config_path("oracle_rows")).spec, "oracle_goal", True) == (
        "Oracle goal hypothesis (ORACLE)"
    )
    assert parse_pin("oracle_goal=true") == ("oracle_goal", True)
    with pytest.raises(ConfigError, match="not true or false"):
        parse_pin("oracle_goal=yes please")


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_config_is_a_one_line_error(tmp_path: Path, case: str) -> None:
    body, needle = BAD[case]
    path = tmp_path / "bad.yaml"
    path.write_text(f"name: bad\ntitle: t\n{body}\ntable: {{rows: [agent], metrics: [success]}}\n")
    with pytest.raises(ConfigError) as err:
        expand_cells(Experiment.load(path))
    message = str(err.value)
    assert "\n" not in message and needle in message and str(path) in message


def test_curve_plot_needs_a_numeric_axis(tmp_path: Path) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(
        "name: bad\ntitle: t\ngrids: [{agent: [frontier]}]\n"
        "table: {rows: [agent], metrics: [success]}\n"
        "plots: [{kind: curve, name: c, x: agent, y: [success]}]\n"
    )
    with pytest.raises(ConfigError, match="numeric axis"):
        load_experiment_spec(path)


def test_parse_pin() -> None:
    assert parse_pin("split=val-mini") == ("split", "val-mini")
    assert parse_pin("theta=0.45") == ("theta", 0.45)
    assert parse_pin("env.max_episode_steps=100") == ("env.max_episode_steps", 100)
    with pytest.raises(ConfigError):
        parse_pin("colour=red")
    with pytest.raises(ConfigError):
        parse_pin("workers=3")
    with pytest.raises(ConfigError):
        parse_pin("radius=wide")


def test_a_pinned_config_path_is_validated() -> None:
    exp = Experiment.load(config_path("table1_main"))
    cells = expand_cells(exp, {"env.max_episode_steps": 40})
    assert all(c.config.env.max_episode_steps == 40 for c in cells)
    with pytest.raises(ConfigError, match=r"env\.colour"):
        expand_cells(exp, {"env.colour": "red"})


def test_cli_reports_a_bad_config_in_one_line(tmp_path: Path) -> None:
    app = typer.Typer()
    app.command()(experiment_command)
    path = tmp_path / "broken.yaml"
    path.write_text("name: [unclosed\n")
    result = CliRunner().invoke(app, [str(path), "--out", str(tmp_path / "out")])
    assert result.exit_code == 2
    assert "broken.yaml" in result.output and "Traceback" not in result.output


def test_cells_are_bound_to_their_episodes(tmp_path: Path) -> None:
    """A rebuilt split with the same episodes keeps the id; other episodes change it."""
    import gzip

    from sernav.experiments.harness.cells import split_digest, with_episodes

    a, b, c = (tmp_path / n / "val.json.gz" for n in ("a", "b", "c"))
    for path in (a, b, c):
        path.parent.mkdir()
    a.write_bytes(gzip.compress(b'{"episodes": [1]}', mtime=1))
    b.write_bytes(gzip.compress(b'{"episodes": [1]}', mtime=2))  # same content, other header
    c.write_bytes(gzip.compress(b'{"episodes": [2]}', mtime=1))
    assert a.read_bytes() != b.read_bytes()
    assert split_digest(a) == split_digest(b) != split_digest(c)
    cell = expand_cells(Experiment.load(config_path("table4_efficiency")))[0]
    bound = with_episodes(cell, split_digest(a))
    assert bound.id != cell.id and bound.id.startswith(cell.id.rsplit("-", 1)[0])
    assert with_episodes(cell, split_digest(b)).id == bound.id
    assert with_episodes(cell, split_digest(c)).id != bound.id


def test_context_strength_is_a_numeric_world_axis(tmp_path: Path) -> None:
    path = tmp_path / "sweep.yaml"
    path.write_text(
        "name: t\ntitle: t\nbase: {agent: {name: frontier}}\n"
        "grids: [{context_strength: [0, 1, 3]}]\n"
        "table: {rows: [context_strength], metrics: [success]}\n"
        "plots: [{kind: curve, name: sr, x: context_strength, y: [success]}]\n",
        encoding="utf-8",
    )
    cells = expand_cells(Experiment.load(path))
    assert sorted(float(c.axes["context_strength"]) for c in cells) == [0.0, 1.0, 3.0]
    # the default level is the dataset's own world: the same config as no level at all
    worlds = {float(c.axes["context_strength"]): c.config.context_strength for c in cells}
    assert worlds == {0.0: 0.0, 1.0: None, 3.0: 3.0}
    # the base may name a level
    path.write_text(
        "name: t\ntitle: t\nbase: {agent: {name: frontier}, context_strength: positive}\n"
        "grids: [{split: [val-mini]}]\ntable: {rows: [split], metrics: [success]}\n",
        encoding="utf-8",
    )
    [cell] = expand_cells(Experiment.load(path))
    assert cell.config.context_strength == 3.0


def test_the_psi_h_rule_runs_the_written_world_and_episodes() -> None:
    """docs/method.md's rule: the positive control (positive world, dataset seed 41, bed /
    sofa / toilet episodes), yolo+gdino, run seed 0, benchmark version 3, four cells."""
    cells = expand_cells(Experiment.load(config_path("psi_h_rule")))
    assert len(cells) == 4
    for c in cells:
        assert (c.config.dataset, c.config.split, c.config.dataset_seed) == ("hm3d-like", "val", 41)
        assert c.config.context_strength == CONTEXT_LEVELS["positive"]
        assert c.config.targets == ("bed", "sofa", "toilet")
        assert (c.config.benchmark_version, c.config.seed) == (3, 0)
        assert c.config.perception.noise == "yolo+gdino"
    pairs = {(c.axes["placement"], c.axes["variant"]) for c in cells}
    assert pairs == {
        (p, v) for p in ("at_context", "unseen_space") for v in ("full", "no_activation")
    }


def test_the_context_sweep_covers_both_readings_with_and_without_activation() -> None:
    cells = expand_cells(Experiment.load(config_path("context_sweep")))
    sernav = [c for c in cells if c.axes["agent"] == "sernav"]
    assert len(cells) == 9 + 12 and len(sernav) == 12
    readings = {
        (c.axes["placement"], c.axes["variant"], float(c.axes["context_strength"])) for c in sernav
    }
    assert len(readings) == 12
    placed = {c.config.agent.sernav.decision.hypothesis_placement for c in sernav}
    assert placed == {"at_context", "unseen_space"}
    baselines = [c for c in cells if c.axes["agent"] != "sernav"]
    assert {c.axes["placement"] for c in baselines} == {"at_context"}  # the default, unset


def test_a_targets_pin_selects_episodes_without_changing_cell_ids() -> None:
    experiment = Experiment.load(config_path("context_sweep"))
    pinned = expand_cells(experiment, dict([parse_pin("targets=[bed, sofa, toilet]")]))
    assert {c.config.targets for c in pinned} == {("bed", "sofa", "toilet")}
    assert [c.id for c in pinned] == [c.id for c in expand_cells(experiment)]
