"""Per-episode pictures for ``sernav eval --save-viz`` (and ``--video``).

``viz/{episode_id}.png``: the agent's final map (obstacles, explored area, frontiers, value
map, object clusters, trajectory, committed object) with the goal's view points from the
simulator drawn in red, and the outcome in the title strip. ``viz/{episode_id}.gif``: the
RGB view beside the map, one frame per step.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import cv2
import imageio.v3 as iio
import numpy as np
from numpy.typing import NDArray

from sernav.geometry import plan_to_start_frame, quaternion_to_yaw
from sernav.policy.navigation import NavigationAgent
from sernav.sim.env import ObjectNavEnv
from sernav.viz.agent_map import MapCrop, fixed_crop, legend_strip, render_agent_map

RGBImage = NDArray[np.uint8]

#: Video frames show the map within this distance (m) of the start.
VIDEO_HALF_EXTENT_M = 12.0


def goal_points_episode_frame(env: ObjectNavEnv) -> NDArray[np.float64]:
    """The goal's view points in the agent's episode frame (x forward, y left)."""
    ep = env.current_episode
    start = (ep.start_position[0], ep.start_position[2])
    yaw = quaternion_to_yaw(ep.start_rotation)
    pts = []
    for goal in env.goals:
        for vp in goal.view_points:
            fwd, right = plan_to_start_frame((vp.position[0], vp.position[2]), start, yaw)
            pts.append((fwd, -right))
    return np.asarray(pts, dtype=np.float64).reshape(-1, 2)


def title_strip(width: int, text: str) -> RGBImage:
    strip = np.full((24, width, 3), 255, dtype=np.uint8)
    cv2.putText(strip, text[:120], (4, 17), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (0, 0, 0), 1)
    return strip


def episode_map_picture(
    agent: NavigationAgent, env: ObjectNavEnv, title: str, crop: MapCrop | None = None
) -> RGBImage:
    goal = goal_points_episode_frame(env)
    traj = np.asarray([(x, y) for x, y, _ in agent.trajectory], dtype=np.float64).reshape(-1, 2)
    objects = np.asarray([c.position for c in agent.objects.clusters], dtype=np.float64)
    crop = crop or MapCrop.around(agent.nav, [traj, goal])
    pic = render_agent_map(
        agent.nav,
        traj,
        crop,
        objects_xy=objects.reshape(-1, 2),
        goal_xy=goal,
        commit_xy=agent.commit_point,
    )
    w = pic.shape[1]
    return np.vstack([title_strip(w, title), pic, legend_strip(w)])


def outcome_title(record: dict[str, Any]) -> str:
    m = record.get("metrics") or {}
    return (
        f"{record['episode_id']} find {record['object_category']}: "
        f"{record.get('failure_reason')} | SPL {float(m.get('spl') or 0):.2f} "
        f"| DTG {float(m.get('distance_to_goal') or 0):.2f} m | {record.get('steps')} steps"
    )


def save_episode_pictures(
    out_dir: Path,
    env: ObjectNavEnv,
    agent: object,
    trajectory: list[tuple[float, float, float]],
    record: dict[str, Any],
    frames: list[RGBImage] | None = None,
) -> list[Path]:
    """Write the map PNG (and the GIF when ``frames`` are given); returns the paths."""
    if not isinstance(agent, NavigationAgent):
        return []
    out_dir.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    png = out_dir / f"{record['episode_id']}.png"
    iio.imwrite(png, episode_map_picture(agent, env, outcome_title(record)))
    written.append(png)
    if frames:
        gif = out_dir / f"{record['episode_id']}.gif"
        iio.imwrite(gif, np.stack(frames), duration=100, loop=0)
        written.append(gif)
    return written


def video_frame(agent: NavigationAgent, env: ObjectNavEnv, rgb: RGBImage) -> RGBImage:
    """One video frame: the RGB view (half size) beside the current map (same height)."""
    half = (rgb.shape[1] // 2, rgb.shape[0] // 2)
    small = np.asarray(cv2.resize(rgb, half, interpolation=cv2.INTER_AREA), dtype=np.uint8)
    h = small.shape[0]
    title = f"step {len(agent.trajectory)} {agent.phase}"
    pic = episode_map_picture(agent, env, title, crop=fixed_crop(agent.nav, VIDEO_HALF_EXTENT_M))
    scale = h / pic.shape[0]
    pic = np.asarray(
        cv2.resize(pic, (max(1, int(pic.shape[1] * scale)), h), interpolation=cv2.INTER_AREA),
        dtype=np.uint8,
    )
    return np.asarray(np.hstack([small, pic]), dtype=np.uint8)
