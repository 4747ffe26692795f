"""``ovon-like``: an open-vocabulary benchmark in HM3D-OVON's episode schema.

HM3D-OVON (Yokoyama et al., IROS 2024) asks for goals as free text over 379 categories, in
three validation splits (val seen, val seen synonyms, val unseen). Its dataset class
(``OVONDatasetV1``, registered as ``OVON-v1`` in ``ovon/dataset/ovon_dataset.py`` of the
public naokiyokoyama/ovon repository) extends habitat-lab's ObjectNav-v1 layout:

- episodes are ``OVONEpisode`` (habitat's ``ObjectGoalNavEpisode`` plus
  ``children_object_categories``, a list), with ``object_category`` the goal phrase;
- goals live in ``goals_by_category`` under ``"{basename(scene_id)}_{object_category}"``,
  episodes' own ``goals`` are empty;
- a goal's ``object_id`` is a string whose last ``_``-separated part is the instance id
  (the class keeps ``int(object_id.split("_")[-1])``); view points are
  ``{"agent_state": {"position", "rotation"}, "iou", "radius"}``;
- the split file may hold no episodes: ``content/{scene}.json.gz`` holds them.

An ovon-like split is built from the houses of an embedded ObjectNav dataset (the named
``houses_from`` dataset's generator settings and seed, the house seeds of its
``house_split``: the same houses), with goals for every instance of the split's categories
and starts sampled as for ObjectNav (:mod:`sernav.sim.episodes`). A dataset seed
(``--dataset-seed``) replaces the ``houses_from`` dataset's seed: other houses and other
episodes, the same houses as that dataset built with the same seed. Its folder::

    DIR/ovon-dataset.yaml                     the resolved config (with the houses' seed)
    DIR/houses/{house_id}.json.gz             the house files
    DIR/{split}/{split}.json.gz               no episodes; the phrase -> id map
    DIR/{split}/content/{house_id}.json.gz    episodes + goals_by_category of one house
    DIR/{split}/manifest.json                 episode count and file hashes (sim/manifest.py)

The phrase -> id map (``category_to_task_category_id``) is not part of OVON's schema (its
agents embed the phrase); it is there so habitat's ``ObjectGoalSensor`` and sernav's env
can give an ``objectgoal`` id, and OVON's class ignores it.
"""

from __future__ import annotations

import hashlib
import shutil
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any, Final, Literal

import numpy as np
import yaml
from pydantic import Field

from sernav.config import (
    DEFAULT_BENCHMARK_VERSION,
    BenchmarkVersion,
    StrictModel,
    package_data_path,
    read_yaml,
    validate_model,
)
from sernav.errors import ConfigError
from sernav.sim.catalog import Catalog, load_catalog
from sernav.sim.dataset import (
    BUILDER_VERSION,
    DatasetConfig,
    ObjectNavDataset,
    load_dataset_config,
    move_into_place,
    read_dataset_file,
    with_seed,
)
from sernav.sim.episodes import (
    EpisodeSamplingConfig,
    ObjectGoal,
    ObjectNavEpisode,
    build_goals,
    episode_from_json,
    episode_to_json,
    goal_from_json,
    goal_to_json,
    sample_episodes,
    write_json_gz,
)
from sernav.sim.generator import generate_house
from sernav.sim.generator.house_gen import GENERATOR_NAME
from sernav.sim.house import save_house
from sernav.sim.manifest import write_manifest
from sernav.sim.navmesh import NavGrid
from sernav.sim.scene import Scene
from sernav.vocabulary.cooccurrence import load_cooccurrence
from sernav.vocabulary.names import CategoryNames, canonical_phrase, category_names

OVON_DATASETS = ("ovon-like",)
#: Bumped whenever the same config gives other episodes (part of the cache key).
OVON_BUILDER_VERSION = "sernav-ovon-v2"
#: habitat's registry name of OVON's dataset class (ovon/dataset/ovon_dataset.py).
OVON_DATASET_TYPE = "OVON-v1"
CONFIG_FILE = "ovon-dataset.yaml"
#: ovon-like exists at one benchmark version, whatever the default is: its houses are
#: hm3d-like's of version 2 and its calibration check (docs/perception.md) ran there.
OVON_BENCHMARK_VERSION: Final[BenchmarkVersion] = 2


class OvonSplitConfig(StrictModel):
    #: "seen": the ``seen_vocabulary``'s goal categories; "unseen": every other goal one.
    categories: Literal["seen", "unseen"]
    #: "canonical": the category's own phrase; "synonym": its first other name.
    names: Literal["canonical", "synonym"]
    num_houses: int = Field(ge=1)
    episodes_per_house: int = Field(ge=1)


class OvonDatasetConfig(StrictModel):
    """An ovon-like dataset (``sernav/data/datasets/ovon-like.yaml``, docs/datasets.md)."""

    name: str = Field(min_length=1)
    version: int = Field(default=1, ge=1)
    #: The named ObjectNav dataset whose houses (generator settings, seed) are used.
    houses_from: str
    #: Whose house seeds: the houses are that split's first ``num_houses`` houses.
    house_split: str
    #: The goal vocabulary whose categories are "seen" (hand-made knowledge exists).
    seen_vocabulary: Literal["hm3d", "mp3d"]
    splits: dict[str, OvonSplitConfig] = Field(min_length=1)


def is_ovon_dataset(name: str | Path) -> bool:
    return str(name) in OVON_DATASETS


def ovon_version_problem(dataset: str | Path, version: int) -> str | None:
    """Why ``dataset`` cannot run at benchmark ``version``, or None: ovon-like exists at one
    version (every check of it says so in these words)."""
    if not is_ovon_dataset(dataset) or version == OVON_BENCHMARK_VERSION:
        return None
    return (
        f"{dataset}: has no benchmark version {version} ({dataset} exists only at benchmark "
        f"version {OVON_BENCHMARK_VERSION}: its houses are hm3d-like's of that version)"
    )


def default_benchmark_version(dataset: str | Path) -> BenchmarkVersion:
    """The benchmark version a run over ``dataset`` uses unless told otherwise: ovon-like's
    own (:data:`OVON_BENCHMARK_VERSION`), the default for every other dataset."""
    return OVON_BENCHMARK_VERSION if is_ovon_dataset(dataset) else DEFAULT_BENCHMARK_VERSION


def load_ovon_config(name: str) -> OvonDatasetConfig:
    path = package_data_path("datasets", f"{name}.yaml")
    return validate_model(OvonDatasetConfig, read_yaml(path), str(path))


def split_categories(
    cfg: OvonDatasetConfig, split: str, catalog: Catalog, names: CategoryNames
) -> dict[str, str]:
    """``category -> goal phrase`` of one split."""
    if split not in cfg.splits:
        raise ConfigError(
            f"dataset {cfg.name}: field 'splits': no split '{split}' "
            f"(available: {', '.join(sorted(cfg.splits))})"
        )
    split_cfg = cfg.splits[split]
    seen = set(catalog.vocabulary(cfg.seen_vocabulary))
    goals = names.goal_categories
    chosen = [c for c in goals if (c in seen) == (split_cfg.categories == "seen")]
    out: dict[str, str] = {}
    for category in chosen:
        if split_cfg.names == "canonical":
            out[category] = canonical_phrase(category)
        else:
            synonyms = names.synonyms(category)
            if not synonyms:
                raise ConfigError(
                    f"dataset {cfg.name}: split {split}: category {category!r} has no other "
                    "name in sernav/data/vocabulary/names.yaml"
                )
            out[category] = synonyms[0]
    return out


def _house_seed(base: DatasetConfig, split: str, index: int) -> int:
    # The recipe of sernav.sim.dataset's house seeds (entropy: the dataset seed; spawn key:
    # split, house index, stream 0), so house i is the same house as in ``houses_from``.
    split_word = int.from_bytes(hashlib.sha256(split.encode()).digest()[:4], "little")
    seq = np.random.SeedSequence(entropy=base.seed, spawn_key=(split_word, index, 0))
    return int(seq.generate_state(1, dtype=np.uint32)[0])


def _episode_seed(cfg: OvonDatasetConfig, base: DatasetConfig, categories: str, index: int) -> int:
    # Keyed by the category set, not the split: val-seen and val-seen-synonyms have the same
    # starts and goals, only the phrase differs (paired), and a -mini split's episodes are
    # the first ones of the full split's first houses.
    word = f"{cfg.name}/{categories}"
    split_word = int.from_bytes(hashlib.sha256(word.encode()).digest()[:4], "little")
    seq = np.random.SeedSequence(entropy=base.seed, spawn_key=(split_word, index, 1))
    return int(seq.generate_state(1, dtype=np.uint32)[0])


def ovon_episode_to_json(ep: ObjectNavEpisode) -> dict[str, Any]:
    """An ``OVONEpisode``: ObjectNav-v1's fields and ``children_object_categories``."""
    data = episode_to_json(ep)
    data["children_object_categories"] = []
    return data


def ovon_goal_to_json(goal: ObjectGoal, phrase: str) -> dict[str, Any]:
    """A goal as OVON stores it: the goal phrase as category, ``object_id`` "{name}_{id}"."""
    data = goal_to_json(goal)
    data["object_id"] = f"{goal.object_category}_{goal.object_id}"
    data["object_category"] = phrase
    for view in data["view_points"]:
        view["radius"] = None
    return data


def houses_config(cfg: OvonDatasetConfig, seed: int | None = None) -> DatasetConfig:
    """The ObjectNav dataset config whose houses and seed the split uses (``seed``
    replaces that dataset's seed; None: kept), at :data:`OVON_BENCHMARK_VERSION`."""
    return with_seed(load_dataset_config(cfg.houses_from, OVON_BENCHMARK_VERSION), seed).config


def build_ovon_split(
    cfg: OvonDatasetConfig,
    split: str,
    out_dir: Path,
    progress: Callable[[int, int], None] | None = None,
    replace: bool = True,
    seed: int | None = None,
) -> Path:
    """Build one split into ``out_dir`` (a temporary folder first, then moved); returns the
    split file. ``seed`` replaces the houses' dataset seed (other houses and episodes)."""
    catalog = load_catalog()
    phrases = split_categories(cfg, split, catalog, category_names())
    base = houses_config(cfg, seed)
    split_cfg = cfg.splits[split]
    sampling: EpisodeSamplingConfig = base.episodes
    out_dir = Path(out_dir)
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}-", dir=out_dir.parent))
    try:
        used: set[str] = set()
        scene_ids: set[str] = set()
        count = 0
        for i in range(split_cfg.num_houses):
            house = generate_house(
                base.houses,
                _house_seed(base, cfg.house_split, i),
                f"{cfg.house_split}_{i:04d}",
                catalog,
            )
            scene = Scene(house, catalog)
            scene_id = f"houses/{house.id}.json.gz"
            save_house(house, tmp / scene_id)
            scene_ids.add(scene_id)
            grid = NavGrid.from_scene(scene)
            goals = build_goals(scene, grid, sorted(phrases), sampling)
            rng = np.random.default_rng(_episode_seed(cfg, base, split_cfg.categories, i))
            episodes = sample_episodes(
                scene,
                scene_id,
                grid,
                goals,
                split_cfg.episodes_per_house,
                rng,
                sampling,
                id_prefix=f"{house.id}_",
            )
            renamed = [
                ObjectNavEpisode(
                    episode_id=e.episode_id,
                    scene_id=e.scene_id,
                    start_position=e.start_position,
                    start_rotation=e.start_rotation,
                    object_category=phrases[e.object_category],
                    info=e.info,
                )
                for e in episodes
            ]
            used.update(e.object_category for e in renamed)
            count += len(renamed)
            content = {
                "episodes": [ovon_episode_to_json(e) for e in renamed],
                "goals_by_category": {
                    f"{house.id}.json.gz_{phrases[cat]}": [
                        ovon_goal_to_json(g, phrases[cat]) for g in gs
                    ]
                    for cat, gs in sorted(goals.items())
                },
            }
            write_json_gz(tmp / split / "content" / f"{house.id}.json.gz", content)
            if progress is not None:
                progress(i + 1, split_cfg.num_houses)
        ids = {p: k for k, p in enumerate(sorted(phrases.values()))}
        write_json_gz(
            tmp / split / f"{split}.json.gz",
            {
                "episodes": [],
                "category_to_task_category_id": ids,
                # habitat's ObjectNav loader asks for both maps, with the same keys
                "category_to_scene_annotation_category_id": ids,
            },
        )
        resolved = cfg.model_dump(mode="json") | {
            "success_distance": base.success_distance,
            "houses_seed": base.seed,
            "phrases": {c: phrases[c] for c in sorted(phrases)},
        }
        (tmp / CONFIG_FILE).write_text(yaml.safe_dump(resolved, sort_keys=False), encoding="utf-8")
        write_manifest(tmp, split, count, scene_ids)
        move_into_place(tmp, out_dir, split, replace)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return out_dir / split / f"{split}.json.gz"


def ovon_dataset_key(cfg: OvonDatasetConfig, split: str, seed: int | None = None) -> str:
    """Cache key: this config, the houses' dataset config (with ``seed``), the catalog, the
    co-occurrence table, the names list and the builder versions."""
    base = houses_config(cfg, seed)
    names = category_names()
    digest = hashlib.sha256()
    parts = (
        OVON_BUILDER_VERSION,
        BUILDER_VERSION,
        GENERATOR_NAME,
        cfg.config_hash(),
        base.config_hash(),
        load_catalog().config_hash(),
        load_cooccurrence().digest,
        repr(sorted(names.names.items())),
        split,
    )
    for part in parts:
        digest.update(part.encode())
        digest.update(b"\0")
    return digest.hexdigest()[:12]


def cached_ovon_split(
    name: str,
    split: str,
    cache_dir: Path,
    progress: Callable[[int, int], None] | None = None,
    force: bool = False,
    seed: int | None = None,
) -> Path:
    """The split file of a named ovon-like dataset, built into ``cache_dir`` when not there
    yet (``force``: built again); ``seed`` replaces the houses' dataset seed."""
    cfg = load_ovon_config(name)
    if split not in cfg.splits:
        raise ConfigError(
            f"dataset {cfg.name}: field 'splits': no split '{split}' "
            f"(available: {', '.join(sorted(cfg.splits))})"
        )
    key = ovon_dataset_key(cfg, split, seed)
    folder = Path(cache_dir) / "datasets" / f"{cfg.name}-{split}-{key}"
    split_file = folder / split / f"{split}.json.gz"
    if split_file.exists() and not force:
        return split_file
    return build_ovon_split(cfg, split, folder, progress=progress, replace=force, seed=seed)


def is_ovon_split_file(split_file: Path) -> bool:
    """Whether a split file belongs to an ovon-like build (its config beside the houses)."""
    return (Path(split_file).parent.parent / CONFIG_FILE).is_file()


def load_ovon_split(split_file: Path, success_distance: float | None = None) -> ObjectNavDataset:
    """An ovon-like (or any OVON-v1) split as sernav's dataset: the goal phrase is each
    episode's ``object_category``; ``vocabulary`` is the seen vocabulary (whose hand-made
    knowledge the agents have)."""
    split_file = Path(split_file)
    root = split_file.parent.parent
    top = read_dataset_file(split_file)
    episodes = [episode_from_json(e, str(split_file)) for e in top.get("episodes", [])]
    goals: dict[str, tuple[ObjectGoal, ...]] = {}
    sources = [(split_file, top)]
    content = split_file.parent / "content"
    if content.is_dir():
        for f in sorted(content.glob("*.json.gz")):
            data = read_dataset_file(f)
            episodes.extend(episode_from_json(e, str(f)) for e in data.get("episodes", []))
            sources.append((f, data))
    for f, data in sources:
        gbc = data.get("goals_by_category", {})
        if not isinstance(gbc, dict):
            raise ConfigError(f"{f}: field 'goals_by_category' must be a mapping")
        for key, items in gbc.items():
            goals[str(key)] = tuple(goal_from_json(g, str(f)) for g in items)
    stored: dict[str, Any] = {}
    cfg_file = root / CONFIG_FILE
    if cfg_file.is_file():
        raw = read_yaml(cfg_file)
        stored = raw if isinstance(raw, dict) else {}
    phrases = sorted({e.object_category for e in episodes})
    cat_map = {str(k): int(v) for k, v in (top.get("category_to_task_category_id") or {}).items()}
    if not cat_map:
        cat_map = {p: k for k, p in enumerate(phrases)}
    missing = [p for p in phrases if p not in cat_map]
    if missing:
        raise ConfigError(
            f"{split_file}: goal phrase {missing[0]!r} is not in category_to_task_category_id"
        )
    if success_distance is None:
        success_distance = float(stored.get("success_distance", 0.1))
    return ObjectNavDataset(
        root=root,
        split=split_file.name.split(".")[0],
        episodes=tuple(episodes),
        goals_by_category=goals,
        category_to_task_category_id=cat_map,
        success_distance=success_distance,
        vocabulary=str(stored.get("seen_vocabulary", "mp3d")),
    )
