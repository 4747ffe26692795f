"""``sernav activation-audit``: the pick with and without activation, the shares, and a run
on hm3d-like val-mini that changes nothing about the episode."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from tests.experiments.harness_fixtures import small_camera_config
from typer.testing import CliRunner

import sernav.experiments.activation_audit as audit_module
from sernav.cli import app
from sernav.config import DEFAULT_BENCHMARK_VERSION
from sernav.episode.loop import AgentEnv, EpisodeHooks, run_episode
from sernav.experiments.activation_audit import (
    AUDIT_EPISODES_FILE,
    ActivationAuditHook,
    ActivationDecision,
    AuditEpisode,
    AuditReport,
    informative_share,
    null_picks,
    picks,
    summarize,
    write_audit,
)
from sernav.experiments.config import EvalConfig
from sernav.experiments.perception_setup import PerceptionSetup
from sernav.geometry import episode_to_plan
from sernav.policy.config import AgentConfig
from sernav.policy.core.agent import Agent
from sernav.policy.core.loop import ExplorationLoop
from sernav.policy.core.telemetry import FieldSource
from sernav.policy.registry import build_agent
from sernav.policy.sernav.decision import FrontierScores
from sernav.policy.sernav.propagation import bias_conditioned_score
from sernav.sim.dataset import ObjectNavDataset
from sernav.sim.env import ObjectNavEnv
from sernav.sim.factory import resolve_dataset
from sernav.types import Observations


def scores(
    base: list[float], act: list[float], inh: list[float], cost: list[float]
) -> FrontierScores:
    b, a, i, c = (np.asarray(x, dtype=np.float64) for x in (base, act, inh, cost))
    return FrontierScores(
        base=b, activation=a, inhibition=i, cost=c, score=bias_conditioned_score(b, a, i, c)
    )


def test_activation_changes_the_pick_only_when_it_outweighs_the_base() -> None:
    reachable = np.ones(3, dtype=bool)
    # Frontier 1 has the better base; activation near frontier 2 lifts it above.
    assert picks(scores([0.1, 0.3, 0.2], [0.0, 0.0, 0.2], [0, 0, 0], [0, 0, 0]), reachable) == (
        2,
        1,
    )
    # Too little activation leaves the choice alone.
    assert picks(scores([0.1, 0.3, 0.2], [0.0, 0.0, 0.05], [0, 0, 0], [0, 0, 0]), reachable) == (
        1,
        1,
    )


def test_picks_rank_reachable_frontiers_only_while_any_is_reachable() -> None:
    s = scores([0.1, 0.9, 0.2], [0.5, 0.0, 0.0], [0, 0, 0], [0, 1, 0])
    assert picks(s, np.array([True, False, True])) == (0, 2)
    assert picks(s, np.zeros(3, dtype=bool)) == (0, 1)  # none reachable: rank them all


def decision(
    scene: str,
    with_m: float,
    without_m: float,
    changed: bool = True,
    context: tuple[int, float] = (1, 9.0),
) -> ActivationDecision:
    """Picks 1 (with activation) and 2 (without) unless unchanged; target evidence alone
    picks as activation does; context alone as given."""
    return ActivationDecision(
        "e", scene, 0, 3, 1, 2 if changed else 1, with_m, without_m, 1, with_m, *context
    )


def test_summary_counts_changed_decisions_and_those_toward_the_goal() -> None:
    ds = [
        decision("a", 2.0, 5.0),  # toward; context alone picks 1 too, but 9 m away: away
        decision("a", 5.0, 2.0, context=(2, 2.0)),  # away; context alone changes nothing
        decision("b", 1.0, 1.0, context=(0, 0.5)),  # equally far: not toward; context toward
        decision("b", 3.0, 3.0, changed=False),
    ]
    s = summarize(ds, episodes=2, seed=0)
    assert s.decisions == 4
    a = s.activation
    assert (a.changed, a.toward_goal) == (3, 1)
    assert a.changed_share == pytest.approx(0.75)
    assert a.toward_goal_share == pytest.approx(1 / 3)
    assert a.toward_goal_low is not None and a.toward_goal_high is not None
    assert a.toward_goal_low <= a.toward_goal_share <= a.toward_goal_high
    assert (s.target_evidence.changed, s.target_evidence.toward_goal) == (3, 1)
    assert (s.context.changed, s.context.toward_goal) == (2, 1)
    empty = summarize([], episodes=0, seed=0)
    assert empty.activation.changed_share is None and empty.activation.toward_goal_share is None


def test_the_random_null_never_picks_the_pick_without_activation_nor_an_unreachable() -> None:
    s = scores([0.1, 0.3, 0.2, 0.0], [0.0, 0.0, 0.2, 0.9], [0] * 4, [0] * 4)
    reachable = np.array([True, True, True, False])
    rng = np.random.default_rng(0)
    drawn = {null_picks(s, reachable, 1, rng)[0] for _ in range(50)}
    assert drawn == {0, 2}
    # the shuffled pick permutes activation over reachable frontiers only: frontier 3's
    # 0.9 never moves, so the pick is always reachable
    assert all(null_picks(s, reachable, 1, rng)[1] in (0, 1, 2) for _ in range(20))
    assert null_picks(s, np.array([False, True, False, False]), 1, rng)[0] == -1


def test_informative_share_counts_hypotheses_within_r_of_a_goal() -> None:
    hyp = FieldSource("context hypothesis", np.array([[0.0, 0.0], [1.0, 0.0]]), np.ones(2))
    pick = np.array([0.5, 0.0])
    total = 2 * math.exp(-0.5 / 2.3)  # both hypotheses 0.5 m from the pick, equal parts
    near_second = np.array([[3.0, 0.0]])  # 3 m from the first, 2 m from the second
    assert informative_share(pick, hyp, near_second, total, 2.3) == pytest.approx(0.5)
    assert informative_share(pick, hyp, np.array([[0.5, 0.5]]), total, 2.3) == pytest.approx(1)
    assert informative_share(pick, hyp, np.array([[9.0, 9.0]]), total, 2.3) == 0.0
    assert informative_share(pick, None, near_second, total, 2.3) == 0.0


def test_the_excess_over_the_null_is_paired_and_split_by_informative_context() -> None:
    def d(scene: str, toward: bool, null_toward: bool, share: float) -> ActivationDecision:
        with_m, without_m = (1.0, 5.0) if toward else (6.0, 5.0)
        null_m = 4.0 if null_toward else 7.0
        return ActivationDecision(
            "e", scene, 0, 3, 1, 2, with_m, without_m, 1, with_m, 1, with_m,
            random_other=0, random_other_goal_m=null_m, shuffled=2, shuffled_goal_m=null_m,
            informative_share=share,
        )  # fmt: skip

    ds = [d("a", True, False, 0.9), d("a", True, True, 0.9), d("b", False, True, 0.1)]
    comparisons = {c.group: c for c in summarize(ds, episodes=2, seed=0).against_null}
    everything = comparisons["all"].nulls[0]
    assert everything.null == "random" and everything.changed == 3
    assert everything.pick_toward_share == pytest.approx(2 / 3)
    assert everything.null_toward_share == pytest.approx(2 / 3)
    assert everything.excess == pytest.approx(0.0)
    informative = comparisons["informative"].nulls[0]
    assert informative.changed == 2 and informative.excess == pytest.approx(0.5)
    # the shuffled null's pick 2 is the pick without activation: never toward
    shuffled = comparisons["all"].nulls[1]
    assert shuffled.null == "shuffled" and shuffled.null_toward_share == 0.0
    assert comparisons["uninformative"].nulls[0].excess == pytest.approx(-1.0)


class PoseInPlan(EpisodeHooks):
    """The agent's episode-frame pose taken to the plan as the audit takes waypoints there,
    against the simulator's own pose (m)."""

    def __init__(self) -> None:
        self.errors: list[float] = []

    def on_act(self, step: int, agent: Agent, env: AgentEnv, observations: Observations) -> None:
        assert isinstance(agent, ExplorationLoop)
        start = env.unwrapped.start_state
        x, z = episode_to_plan(
            (agent.pose.x, agent.pose.y), (start.position[0], start.position[2]), start.yaw
        )
        sim_x, sim_z, _ = env.pose()
        self.errors.append(math.hypot(x - sim_x, z - sim_z))


def test_the_report_writes_the_settings_summary_and_decisions(tmp_path: Path) -> None:
    ds = [decision("a", 2.0, 5.0), decision("b", 3.0, 3.0, changed=False)]
    summary = summarize(ds, episodes=2, seed=0)
    config = EvalConfig(seed=4)
    config = config.model_copy(
        update={
            "agent": AgentConfig(name="sernav").model_copy(
                update={"sernav": config.agent.sernav.model_copy(update={"relations": "random:3"})}
            )
        }
    )
    path = tmp_path / "audit.json"
    write_audit(path, config, summary, ds)
    data = json.loads(path.read_text(encoding="utf-8"))
    # the layout of the --json file (its readers index these keys)
    assert list(data) == [
        "dataset",
        "split",
        "dataset_seed",
        "context_strength",
        "benchmark_version",
        "noise",
        "relations",
        "hypothesis_placement",
        "seed",
        "summary",
        "decisions",
    ]
    assert (data["dataset"], data["split"], data["noise"]) == ("hm3d-like", "val-mini", "gdino")
    assert (data["relations"], data["seed"]) == ("random:3", 4)
    assert data["summary"]["episodes"] == 2 and data["summary"]["decisions"] == 2
    assert data["summary"]["activation"] == {
        "changed": 1,
        "toward_goal": 1,
        "changed_share": 0.5,
        "toward_goal_share": 1.0,
        "toward_goal_low": 1.0,
        "toward_goal_high": 1.0,
    }
    assert set(data["summary"]) == {
        "episodes",
        "decisions",
        "activation",
        "target_evidence",
        "context",
        "against_null",
    }
    groups = [g["group"] for g in data["summary"]["against_null"]]
    assert groups == ["all", "informative", "uninformative"]
    assert data["decisions"][0] == {
        "episode_id": "e",
        "scene_id": "a",
        "step": 0,
        "frontiers": 3,
        "with_activation": 1,
        "without_activation": 2,
        "with_goal_m": 2.0,
        "without_goal_m": 5.0,
        "target_only": 1,
        "target_only_goal_m": 2.0,
        "context_only": 1,
        "context_only_goal_m": 9.0,
        "random_other": -1,
        "random_other_goal_m": math.inf,
        "shuffled": -1,
        "shuffled_goal_m": math.inf,
        "informative_share": 0.0,
        "changed": True,
        "informative": False,
    }
    assert data["decisions"][1]["changed"] is False
    assert AuditReport.of(config, summary, ds).to_json() == data


@pytest.mark.slow
def test_the_audit_reads_every_decision_and_changes_nothing_about_the_episode() -> None:
    config = EvalConfig().model_copy(
        update={
            "split": "val-mini",
            "agent": AgentConfig(name="sernav"),
            "env": EvalConfig().env.model_copy(
                update={"width": 160, "height": 120, "max_episode_steps": 80}
            ),
        }
    )
    data = resolve_dataset(config.dataset, config.split)
    dataset = ObjectNavDataset.load(data.root / data.split / f"{data.split}.json.gz")
    perception = PerceptionSetup(config.perception, config.seed)
    env = AgentEnv(ObjectNavEnv(dataset, config=config.env), perception)
    sensors = config.env.sensor_spec()
    try:

        def run(hooks: list[EpisodeHooks]) -> tuple[dict[str, float], int]:
            agent = build_agent(config.agent, perception.bundle, sensors, dataset.vocabulary)
            outcome = run_episode(env, agent, 0, hooks)
            return outcome.metrics, outcome.steps

        hook = ActivationAuditHook()
        frame = PoseInPlan()
        assert run([hook, frame]) == run([])
        start = env.unwrapped.start_state
        at_start = env.unwrapped.geodesic_distance_to_goal(start.position[0], start.position[2])
    finally:
        env.close()
    assert hook.decisions, "SER-Nav made no frontier decision in 80 steps"
    steps = [d.step for d in hook.decisions]
    assert steps == sorted(set(steps))  # one record per decision step
    for d in hook.decisions:
        for pick in (d.with_activation, d.without_activation, d.target_only, d.context_only):
            assert 0 <= pick < d.frontiers
        assert min(d.with_goal_m, d.without_goal_m, d.target_only_goal_m) >= 0.0
    assert math.isfinite(at_start) and at_start > 0.0
    assert frame.errors and max(frame.errors) < 1e-6  # waypoints reach the plan unturned


@pytest.mark.slow
def test_activation_audit_command_writes_the_summary_and_decisions(tmp_path: Path) -> None:
    config = small_camera_config(tmp_path, 60)
    out = tmp_path / "audit.json"
    args = ["activation-audit", "--split", "val-mini", "--episodes", "1", "--config", str(config)]
    result = CliRunner().invoke(app, [*args, "--relations", "random:3", "--json", str(out)])
    assert result.exit_code == 0, result.output
    assert "activation: changed" in result.output and "context hypotheses alone" in result.output
    assert "against random null" in result.output and "against shuffled null" in result.output
    data = json.loads(out.read_text(encoding="utf-8"))
    assert data["relations"] == "random:3" and data["summary"]["episodes"] == 1
    # the world and the reading the audit ran in
    assert data["benchmark_version"] == DEFAULT_BENCHMARK_VERSION and data["dataset_seed"] is None
    assert data["context_strength"] is None and data["hypothesis_placement"] == "at_context"
    assert len(data["decisions"]) == data["summary"]["decisions"]
    bad = CliRunner().invoke(app, [*args, "--relations", "random:x", "--json", str(out)])
    assert bad.exit_code == 2 and "random:SEED" in bad.output


@pytest.mark.slow
def test_an_audit_with_a_store_resumes_without_running_an_episode_again(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    config = small_camera_config(tmp_path, 60)
    store = tmp_path / "store"
    args = ["activation-audit", "--split", "val-mini", "--episodes", "1", "--config", str(config)]
    args += ["--store", str(store)]
    first, again = tmp_path / "first.json", tmp_path / "again.json"
    result = CliRunner().invoke(app, [*args, "--json", str(first)])
    assert result.exit_code == 0, result.output
    assert len((store / AUDIT_EPISODES_FILE).read_text(encoding="utf-8").splitlines()) == 1

    def no_episode(*args: Any, **kwargs: Any) -> Any:
        raise AssertionError("an episode ran although the store holds it")

    monkeypatch.setattr(audit_module.EpisodeRunner, "run", no_episode)
    result = CliRunner().invoke(app, [*args, "--json", str(again)])
    assert result.exit_code == 0, result.output
    assert json.loads(again.read_text(encoding="utf-8")) == json.loads(
        first.read_text(encoding="utf-8")
    )
    other = CliRunner().invoke(app, [*args, "--relations", "random:3", "--json", str(again)])
    assert other.exit_code == 2 and "different run configuration" in other.output


def test_a_stored_audit_episode_reads_back_as_written() -> None:
    unreachable = ActivationDecision("e1", "s1", 4, 3, 0, 1, 2.5, math.inf, 0, 2.5, 1, math.inf)
    episode = AuditEpisode("e1", (unreachable, dataclasses.replace(unreachable, step=9)))
    line = json.dumps(episode.to_json(), allow_nan=False)  # the store refuses NaN / inf
    assert AuditEpisode.from_json(json.loads(line)) == episode
    data = episode.to_json() | {"decisions": [{"episode_id": "e1"}]}
    with pytest.raises(ValueError, match="lacks 'scene_id'"):
        AuditEpisode.from_json(data)
    with pytest.raises(ValueError, match="another episode"):
        AuditEpisode.from_json(AuditEpisode("e2", episode.decisions).to_json())
