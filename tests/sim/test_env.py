"""The embedded env follows habitat's ObjectNav conventions."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from tests.houses import two_rooms_dict

from sernav.geometry import yaw_to_quaternion
from sernav.sim import make_env
from sernav.sim.dataset import ObjectNavDataset, build_split, load_dataset_config
from sernav.sim.env import EnvConfig, ObjectNavEnv
from sernav.sim.episodes import ObjectNavEpisode
from sernav.types import COMPASS, DEPTH, GPS, OBJECTGOAL, RGB, SEMANTIC, Action

SMALL = EnvConfig(width=160, height=120)


@pytest.fixture(scope="module")
def dataset(tmp_path_factory: pytest.TempPathFactory) -> ObjectNavDataset:
    root = tmp_path_factory.mktemp("ds")
    (root / "two_rooms.yaml").write_text(yaml.safe_dump(two_rooms_dict()))
    (root / "ds.yaml").write_text(
        yaml.safe_dump(
            {
                "name": "two-rooms",
                "vocabulary": "hm3d",
                "house_files": ["two_rooms.yaml"],
                "splits": {"val": {"episodes_per_house": 4}},
            }
        )
    )
    split_file = build_split(load_dataset_config(root / "ds.yaml"), "val", root / "built")
    return ObjectNavDataset.load(split_file)


def at_pose(dataset: ObjectNavDataset, x: float, z: float, yaw: float, category: str = "chair"):
    ep = ObjectNavEpisode(
        episode_id="probe",
        scene_id=dataset.episodes[0].scene_id,
        start_position=(x, 0.0, z),
        start_rotation=yaw_to_quaternion(yaw),
        object_category=category,
    )
    env = ObjectNavEnv(dataclasses.replace(dataset, episodes=(ep,)), config=SMALL)
    return env, env.reset()


def test_dataset_has_habitat_schema(dataset: ObjectNavDataset) -> None:
    assert len(dataset.episodes) == 4
    assert dataset.category_to_task_category_id["chair"] == 0
    assert dataset.category_to_task_category_id["sofa"] == 5
    ep = dataset.episodes[0]
    goals = dataset.goals_for(ep)
    assert goals and all(g.view_points for g in goals)
    assert ep.goals_key == f"{Path(ep.scene_id).name}_{ep.object_category}"
    assert 1.0 <= ep.info["geodesic_distance"] <= 30.0
    assert ep.info["geodesic_distance"] / ep.info["euclidean_distance"] >= 1.05


def test_observation_format(dataset: ObjectNavDataset) -> None:
    _env, obs = at_pose(dataset, 4.0, 3.0, 0.0)
    assert obs[RGB].shape == (120, 160, 3) and obs[RGB].dtype == np.uint8
    assert obs[DEPTH].shape == (120, 160, 1) and obs[DEPTH].dtype == np.float32
    assert obs[SEMANTIC].shape == (120, 160, 1) and obs[SEMANTIC].dtype == np.int32
    assert obs[OBJECTGOAL].dtype == np.int64 and obs[OBJECTGOAL].tolist() == [0]
    assert obs[COMPASS].shape == (1,) and obs[COMPASS].dtype == np.float32
    assert obs[GPS].shape == (2,) and obs[GPS].dtype == np.float32
    assert float(obs[DEPTH].min()) >= 0.0 and float(obs[DEPTH].max()) <= 1.0
    np.testing.assert_allclose(obs[GPS], [0.0, 0.0], atol=1e-6)


def test_turn_left_then_forward_matches_habitat(dataset: ObjectNavDataset) -> None:
    env, _ = at_pose(dataset, 4.0, 3.0, 0.0)
    env.step(Action.TURN_LEFT)
    obs = env.step(Action.MOVE_FORWARD)
    np.testing.assert_allclose(obs[GPS], [0.2165, -0.125], atol=1e-3)
    assert float(obs[COMPASS][0]) == pytest.approx(math.radians(30), abs=1e-4)


def test_depth_is_normalised_like_habitat(dataset: ObjectNavDataset) -> None:
    # Facing -x (yaw +90 deg) from x = 4: the outer wall's face is at x = 0.05.
    env, obs = at_pose(dataset, 4.0, 3.0, math.pi / 2)
    centre = float(obs[DEPTH][60, 80, 0])
    assert centre == pytest.approx((3.95 - 0.5) / 4.5, abs=2e-3)
    env.close()
    # Facing +x (yaw -90 deg) through the door: the kitchen wall is 8 m away -> clipped to 1.
    env, obs = at_pose(dataset, 4.0, 3.0, -math.pi / 2)
    assert float(obs[DEPTH][60, 80, 0]) == pytest.approx(1.0)


def test_blocked_move_does_not_move_the_agent(dataset: ObjectNavDataset) -> None:
    env, _ = at_pose(dataset, 0.35, 3.0, math.pi / 2)  # 0.3 m from the wall face, facing it
    before = env.agent_state.position
    obs = env.step(Action.MOVE_FORWARD)
    assert env.agent_state.position == before
    assert env.previous_step_collided
    np.testing.assert_allclose(obs[GPS], [0.0, 0.0], atol=1e-6)


def test_step_limit_and_reset(dataset: ObjectNavDataset) -> None:
    env, _ = at_pose(dataset, 4.0, 3.0, 0.0)
    for _ in range(499):
        env.step(Action.TURN_LEFT)
    assert not env.episode_over
    env.step(Action.TURN_RIGHT)
    assert env.episode_over and env.get_metrics()["success"] == 0.0
    with pytest.raises(RuntimeError, match="reset"):
        env.step(Action.MOVE_FORWARD)
    env.reset()
    assert not env.episode_over


def test_invalid_actions_raise_value_error_naming_them(dataset: ObjectNavDataset) -> None:
    env, _ = at_pose(dataset, 4.0, 3.0, 0.0)
    with pytest.raises(ValueError, match="7"):
        env.step(7)
    with pytest.raises(ValueError, match="'JUMP'"):
        env.step("JUMP")
    env.step("move_forward")


def test_stop_next_to_the_goal_succeeds(dataset: ObjectNavDataset) -> None:
    ep = dataset.episodes[0]
    vp = dataset.goals_for(ep)[0].view_points[0]
    env, _ = at_pose(dataset, vp.position[0], vp.position[2], 0.0, ep.object_category)
    env.step(Action.STOP)
    metrics = env.get_metrics()
    assert env.episode_over
    assert metrics["distance_to_goal"] < 0.05
    assert metrics["success"] == 1.0 and metrics["spl"] == pytest.approx(1.0)


def test_depth_below_the_minimum_and_missed_rays_read_zero(dataset: ObjectNavDataset) -> None:
    # 0.3 m from the wall face, facing it: closer than min_depth 0.5 -> 0.0.
    env, obs = at_pose(dataset, 0.35, 3.0, math.pi / 2)
    assert float(obs[DEPTH][60, 80, 0]) == 0.0
    # Outside the house looking away from it: nothing is hit -> 0.0 and instance id 0.
    out = env.render_at((-10.0, 0.0, 3.0), math.pi / 2)
    assert float(np.abs(out[DEPTH]).max()) == 0.0
    assert int(out[SEMANTIC].max()) == 0


def test_depth_is_metric_when_normalization_is_off(dataset: ObjectNavDataset) -> None:
    cfg = SMALL.model_copy(update={"normalize_depth": False})
    ep = dataclasses.replace(
        dataset.episodes[0],
        start_position=(4.0, 0.0, 3.0),
        start_rotation=yaw_to_quaternion(math.pi / 2),
    )
    env = ObjectNavEnv(dataclasses.replace(dataset, episodes=(ep,)), config=cfg)
    obs = env.reset()
    assert float(obs[DEPTH][60, 80, 0]) == pytest.approx(3.95, abs=1e-2)


def test_a_move_into_furniture_is_blocked(dataset: ObjectNavDataset) -> None:
    # The sofa's front edge is at z = 1.45; from z = 1.75 facing -z the step would end 0.05 m
    # from it, inside the agent radius.
    env, _ = at_pose(dataset, 2.0, 1.75, 0.0)
    assert env.nav_grid.is_navigable(2.0, 1.75)
    before = env.agent_state.position
    env.step(Action.MOVE_FORWARD)
    assert env.agent_state.position == before and env.previous_step_collided
    env.step(Action.TURN_LEFT)
    env.step(Action.TURN_LEFT)
    env.step(Action.TURN_LEFT)  # now facing -x, along the sofa
    env.step(Action.MOVE_FORWARD)
    assert not env.previous_step_collided
    assert env.agent_state.position[0] == pytest.approx(1.75)


def test_non_integer_actions_are_rejected(dataset: ObjectNavDataset) -> None:
    env, _ = at_pose(dataset, 4.0, 3.0, 0.0)
    for bad in (1.0, True, None, -1):
        with pytest.raises(ValueError, match="invalid action"):
            env.step(bad)  # type: ignore[arg-type]
    assert env.elapsed_steps == 0


def test_make_env_with_a_dataset_name(tmp_path: Path) -> None:
    env = make_env("hm3d-like", "val-mini", cache_dir=tmp_path, config=SMALL)
    assert len(env.episodes) >= 50
    assert (tmp_path / "datasets").is_dir()
    obs = env.reset()
    ep = env.current_episode
    assert 0 <= int(obs[OBJECTGOAL][0]) <= 5
    assert env.dataset.category_to_task_category_id[ep.object_category] == int(obs[OBJECTGOAL][0])
    metrics = env.get_metrics()
    assert set(metrics) == {"distance_to_goal", "success", "spl", "soft_spl"}
    assert metrics["distance_to_goal"] == pytest.approx(ep.info["geodesic_distance"], rel=1e-6)
    env.reset(episode_index=7)
    assert env.current_episode == env.episodes[7]
    env.close()


def test_make_env_with_a_path(dataset: ObjectNavDataset) -> None:
    split_file = dataset.root / "val" / "val.json.gz"
    by_file = make_env(split_file, config=SMALL)
    assert [e.episode_id for e in by_file.episodes] == [e.episode_id for e in dataset.episodes]
    config_file = dataset.root.parent / "ds.yaml"
    by_config = make_env(config_file, "val", cache_dir=dataset.root.parent / "cache", config=SMALL)
    assert [e.episode_id for e in by_config.episodes] == [e.episode_id for e in dataset.episodes]
    obs = by_config.reset()
    assert obs[RGB].shape == (120, 160, 3)
