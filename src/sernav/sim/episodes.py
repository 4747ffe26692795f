"""ObjectNav episodes: goal view points, start sampling and the ObjectNav-v1 json.gz schema.

Follows habitat-lab's ObjectNav-v1 dataset format: a split file holding the category maps,
one content file per scene holding ``episodes`` and ``goals_by_category`` (keyed
``"{basename(scene_id)}_{category}"``), goals with ``view_points``.

View points (as Meta's ObjectNav generator): a 0.1 m grid over the object's box grown by
1.0 m; a point is kept when it is navigable, in the house's main navigable component,
within 1.0 m of the object's oriented box, and sees the object without a wall in between
(a 2D line-of-sight test on the wall raster stands in for habitat's pixel-coverage test).
Each view point faces the object. Starts are 1-30 m geodesic from the nearest view point
with geodesic / euclidean >= 1.05.
"""

from __future__ import annotations

import gzip
import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from pydantic import Field, model_validator

from sernav.config import StrictModel
from sernav.errors import ConfigError
from sernav.geometry import yaw_to_quaternion
from sernav.sim.house import SceneObject
from sernav.sim.navmesh import GeodesicField, NavGrid
from sernav.sim.scene import Scene

Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]


class EpisodeSamplingConfig(StrictModel):
    """How goals and starts are chosen (defaults: Habitat's ObjectNav generator)."""

    #: View points lie within this distance (m) of the goal object's box.
    view_point_radius: float = Field(default=1.0, gt=0.0)
    #: Spacing (m) of the grid view points are taken from.
    view_point_grid: float = Field(default=0.1, gt=0.0)
    #: Geodesic distance (m) from the start to the nearest view point.
    min_geodesic: float = Field(default=1.0, ge=0.0)
    max_geodesic: float = Field(default=30.0, gt=0.0)
    #: Starts whose path is almost straight are rejected (geodesic / euclidean below this).
    min_geodesic_euclidean_ratio: float = Field(default=1.05, ge=1.0)
    #: Start positions tried per episode before the category is skipped for this draw.
    max_tries_per_episode: int = Field(default=2000, ge=1)

    @model_validator(mode="after")
    def _check(self) -> EpisodeSamplingConfig:
        if self.min_geodesic > self.max_geodesic:
            raise ValueError(
                f"field 'min_geodesic': {self.min_geodesic} exceeds max_geodesic "
                f"{self.max_geodesic}"
            )
        return self


@dataclass(frozen=True)
class ViewPoint:
    position: Vec3
    rotation: Quat
    iou: float | None = None


@dataclass(frozen=True)
class ObjectGoal:
    object_id: int
    object_category: str
    position: Vec3
    radius: float
    room_id: int | None
    room_name: str | None
    view_points: tuple[ViewPoint, ...]


@dataclass(frozen=True)
class ObjectNavEpisode:
    episode_id: str
    scene_id: str
    start_position: Vec3
    start_rotation: Quat
    object_category: str
    info: dict[str, Any] = field(default_factory=dict, compare=False)

    @property
    def scene_key(self) -> str:
        return os.path.basename(self.scene_id)

    @property
    def goals_key(self) -> str:
        return f"{self.scene_key}_{self.object_category}"


# ------------------------------------------------------------------------- view points


def object_view_points(
    obj: SceneObject, grid: NavGrid, main_component: NDArray[np.bool_], cfg: EpisodeSamplingConfig
) -> tuple[ViewPoint, ...]:
    """Navigable points within ``view_point_radius`` of ``obj`` that see it, facing it."""
    box = obj.box
    (lo_x, _, lo_z), (hi_x, _, hi_z) = box.aabb()
    r = cfg.view_point_radius
    step = cfg.view_point_grid
    xs = np.arange(lo_x - r, hi_x + r + 1e-9, step)
    zs = np.arange(lo_z - r, hi_z + r + 1e-9, step)
    pts = np.stack(np.meshgrid(xs, zs, indexing="ij"), axis=-1).reshape(-1, 2)
    cells = grid.spec.to_cell(pts)
    inside = grid.spec.contains(cells)
    pts, cells = pts[inside], cells[inside]
    ok = grid.navigable[cells[:, 0], cells[:, 1]] & main_component[cells[:, 0], cells[:, 1]]
    pts = pts[ok]
    if pts.shape[0] == 0:
        return ()
    dist, nearest = distance_to_footprint(pts, obj)
    keep = dist <= r
    pts, nearest = pts[keep], nearest[keep]
    if pts.shape[0] == 0:
        return ()
    pts = pts[_wall_free(grid, pts, nearest)]
    vps: list[ViewPoint] = []
    cx, cz = box.center[0], box.center[2]
    for x, z in pts:
        # Facing the object centre: forward (-sin yaw, -cos yaw) points at (cx - x, cz - z).
        yaw = math.atan2(-(cx - x), -(cz - z))
        vps.append(ViewPoint(position=(float(x), 0.0, float(z)), rotation=yaw_to_quaternion(yaw)))
    return tuple(vps)


def distance_to_footprint(
    pts: NDArray[np.float64], obj: SceneObject
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Plan distance from points ``(N, 2)`` to an object's oriented footprint (0 inside),
    and the nearest footprint points."""
    box = obj.box
    c, s = math.cos(box.yaw), math.sin(box.yaw)
    d = pts - np.array([box.center[0], box.center[2]])
    # Inverse of the footprint rotation (x' = c x + s z, z' = -s x + c z).
    lx = c * d[:, 0] - s * d[:, 1]
    lz = s * d[:, 0] + c * d[:, 1]
    hx, hz = box.size[0] / 2.0, box.size[2] / 2.0
    qx = np.clip(lx, -hx, hx)
    qz = np.clip(lz, -hz, hz)
    dist = np.hypot(lx - qx, lz - qz)
    nx = c * qx + s * qz + box.center[0]
    nz = -s * qx + c * qz + box.center[2]
    return dist, np.stack([nx, nz], axis=1)


def _wall_free(
    grid: NavGrid, a: NDArray[np.float64], b: NDArray[np.float64], samples: int = 24
) -> NDArray[np.bool_]:
    """Whether each segment a->b stays off wall cells (its last 6 cm are not tested)."""
    length = np.linalg.norm(b - a, axis=1, keepdims=True)
    frac_end = np.clip(1.0 - 0.06 / np.maximum(length, 1e-9), 0.0, 1.0)
    t = np.linspace(0.0, 1.0, samples)[None, :, None] * frac_end[:, None, :]
    seg = a[:, None, :] + t * (b - a)[:, None, :]
    cells = grid.spec.to_cell(seg.reshape(-1, 2))
    inside = grid.spec.contains(cells)
    hit = np.zeros(cells.shape[0], dtype=bool)
    hit[inside] = grid.walls[cells[inside, 0], cells[inside, 1]]
    return np.asarray(~hit.reshape(-1, samples).any(axis=1))


def build_goals(
    scene: Scene, grid: NavGrid, categories: list[str], cfg: EpisodeSamplingConfig
) -> dict[str, list[ObjectGoal]]:
    """Goals with view points for every instance of the given categories (none if unseen)."""
    main = grid.largest_component()
    rooms = {r.id: r.room_type for r in scene.house.rooms}
    goals: dict[str, list[ObjectGoal]] = {}
    for category in categories:
        found: list[ObjectGoal] = []
        for obj in scene.instances_of(category):
            vps = object_view_points(obj, grid, main, cfg)
            if not vps:
                continue
            found.append(
                ObjectGoal(
                    object_id=obj.id,
                    object_category=category,
                    position=obj.box.center,
                    radius=0.5 * math.hypot(obj.box.size[0], obj.box.size[2]),
                    room_id=obj.room_id,
                    room_name=rooms.get(obj.room_id) if obj.room_id is not None else None,
                    view_points=vps,
                )
            )
        if found:
            goals[category] = found
    return goals


def view_point_array(goals: list[ObjectGoal]) -> NDArray[np.float64]:
    """Plan positions ``(N, 2)`` of all view points of some goals."""
    return np.array(
        [(vp.position[0], vp.position[2]) for g in goals for vp in g.view_points], dtype=np.float64
    ).reshape(-1, 2)


# ---------------------------------------------------------------------- start sampling


def sample_episodes(
    scene: Scene,
    scene_id: str,
    grid: NavGrid,
    goals: dict[str, list[ObjectGoal]],
    count: int,
    rng: np.random.Generator,
    cfg: EpisodeSamplingConfig,
    id_prefix: str,
) -> list[ObjectNavEpisode]:
    """Sample ``count`` episodes over the categories that have goals, cycling categories."""
    categories = sorted(goals)
    if not categories:
        return []
    main = grid.largest_component()
    starts = grid.navigable_points(main)
    fields: dict[str, GeodesicField] = {}
    order = list(rng.permutation(len(categories)))
    episodes: list[ObjectNavEpisode] = []
    attempt = 0
    while len(episodes) < count and attempt < count * len(categories):
        category = categories[order[attempt % len(categories)]]
        attempt += 1
        if category not in fields:
            fields[category] = grid.geodesic_field(view_point_array(goals[category]))
        ep = _sample_start(
            scene, scene_id, grid, goals[category], fields[category], starts, rng, cfg
        )
        if ep is None:
            continue
        position, yaw, geo, euclid, closest = ep
        episodes.append(
            ObjectNavEpisode(
                episode_id=f"{id_prefix}{len(episodes)}",
                scene_id=scene_id,
                start_position=position,
                start_rotation=yaw_to_quaternion(yaw),
                object_category=category,
                info={
                    "geodesic_distance": geo,
                    "euclidean_distance": euclid,
                    "closest_goal_object_id": closest,
                },
            )
        )
    return episodes


def _sample_start(
    scene: Scene,
    scene_id: str,
    grid: NavGrid,
    goals: list[ObjectGoal],
    geo_field: GeodesicField,
    starts: NDArray[np.float64],
    rng: np.random.Generator,
    cfg: EpisodeSamplingConfig,
) -> tuple[Vec3, float, float, float, int] | None:
    vps = view_point_array(goals)
    owners = np.array([g.object_id for g in goals for _ in g.view_points])
    for _ in range(cfg.max_tries_per_episode):
        x, z = starts[int(rng.integers(starts.shape[0]))]
        geo = geo_field.at(float(x), float(z))
        if not (cfg.min_geodesic <= geo <= cfg.max_geodesic):
            continue
        d = np.linalg.norm(vps - np.array([x, z]), axis=1)
        euclid = float(d.min())
        if euclid <= 0 or geo / euclid < cfg.min_geodesic_euclidean_ratio:
            continue
        yaw = float(rng.uniform(-math.pi, math.pi))
        try:
            closest = _closest_goal(grid, goals, owners, vps, float(x), float(z))
        except ValueError:
            # A start in a pocket of floor joined to the rest only corner to corner: the
            # fast marching from it cannot get out. No such start in the default worlds
            # (their builds never got here); dense context-strength worlds have a few.
            continue
        return (float(x), 0.0, float(z)), yaw, float(geo), euclid, closest
    return None


def _closest_goal(
    grid: NavGrid,
    goals: list[ObjectGoal],
    owners: NDArray[np.int64],
    vps: NDArray[np.float64],
    x: float,
    z: float,
) -> int:
    if len(goals) == 1:
        return goals[0].object_id
    field = grid.geodesic_field(np.array([[x, z]]))
    cells = grid.spec.to_cell(vps)
    vals = field.distance[cells[:, 0], cells[:, 1]]
    return int(owners[int(np.argmin(vals))])


# --------------------------------------------------------------------------- json I/O


def episode_to_json(ep: ObjectNavEpisode) -> dict[str, Any]:
    return {
        "episode_id": ep.episode_id,
        "scene_id": ep.scene_id,
        "scene_dataset_config": "sernav-house",
        "additional_obj_config_paths": [],
        "start_position": list(ep.start_position),
        "start_rotation": list(ep.start_rotation),
        "info": ep.info,
        "goals": [],
        "object_category": ep.object_category,
        "start_room": None,
        "shortest_paths": None,
    }


def goal_to_json(g: ObjectGoal) -> dict[str, Any]:
    return {
        "position": list(g.position),
        "radius": g.radius,
        "object_id": g.object_id,
        "object_name": f"{g.object_category}_{g.object_id}",
        "object_name_id": g.object_id,
        "object_category": g.object_category,
        "room_id": g.room_id,
        "room_name": g.room_name,
        "view_points": [
            {
                "agent_state": {"position": list(vp.position), "rotation": list(vp.rotation)},
                "iou": vp.iou,
            }
            for vp in g.view_points
        ],
    }


def episode_from_json(d: dict[str, Any], source: str) -> ObjectNavEpisode:
    try:
        pos = d["start_position"]
        rot = d["start_rotation"]
        return ObjectNavEpisode(
            episode_id=str(d["episode_id"]),
            scene_id=str(d["scene_id"]),
            start_position=(float(pos[0]), float(pos[1]), float(pos[2])),
            start_rotation=(float(rot[0]), float(rot[1]), float(rot[2]), float(rot[3])),
            object_category=str(d["object_category"]),
            info=dict(d.get("info") or {}),
        )
    except (KeyError, TypeError, ValueError, IndexError) as exc:
        raise ConfigError(f"{source}: malformed episode ({type(exc).__name__}: {exc})") from exc


def goal_from_json(d: dict[str, Any], source: str) -> ObjectGoal:
    try:
        vps = tuple(
            ViewPoint(
                position=_v3(v["agent_state"]["position"]),
                rotation=_q(v["agent_state"]["rotation"]),
                iou=v.get("iou"),
            )
            for v in d["view_points"]
        )
        return ObjectGoal(
            object_id=_object_id(d["object_id"]),
            object_category=str(d["object_category"]),
            position=_v3(d["position"]),
            radius=float(d.get("radius") or 0.0),
            room_id=d.get("room_id"),
            room_name=d.get("room_name"),
            view_points=vps,
        )
    except (KeyError, TypeError, ValueError, IndexError) as exc:
        raise ConfigError(f"{source}: malformed goal ({type(exc).__name__}: {exc})") from exc


def _object_id(value: Any) -> int:
    """An instance id: an integer, or HM3D-OVON's string whose last ``_`` part is one
    ("sofa_12"; OVON's dataset class reads it so)."""
    if isinstance(value, str):
        return int(value.rsplit("_", 1)[-1])
    return int(value)


def _v3(v: Any) -> Vec3:
    return (float(v[0]), float(v[1]), float(v[2]))


def _q(v: Any) -> Quat:
    return (float(v[0]), float(v[1]), float(v[2]), float(v[3]))


def write_json_gz(path: Path, data: dict[str, Any]) -> None:
    """Write gzipped JSON atomically (temporary file + rename)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_bytes(gzip.compress(json.dumps(data, separators=(",", ":")).encode(), mtime=0))
    tmp.replace(path)


def read_json_gz(path: Path) -> dict[str, Any]:
    try:
        raw = Path(path).read_bytes()
        if path.suffix == ".gz":
            raw = gzip.decompress(raw)
        data = json.loads(raw)
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read ({exc.strerror or exc})") from exc
    except (json.JSONDecodeError, gzip.BadGzipFile, EOFError) as exc:
        raise ConfigError(f"{path}: not a valid json(.gz) file ({exc})") from exc
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: expected a JSON object at the top level")
    return data
