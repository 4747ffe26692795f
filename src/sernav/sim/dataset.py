"""Dataset configs, building and loading of embedded ObjectNav datasets.

A dataset is described by a YAML :class:`DatasetConfig` (vocabulary, seed, house generator
settings or hand-written house files, episode sampling, splits). Building it writes a
Habitat-style folder::

    DIR/dataset.yaml                      the resolved config
    DIR/houses/{house_id}.json.gz         the house files (sernav house format)
    DIR/{split}/{split}.json.gz           category maps (habitat's split file, no episodes)
    DIR/{split}/content/{house_id}.json.gz  episodes + goals_by_category of one house
    DIR/{split}/manifest.json             episode count and file hashes (sim/manifest.py)

Named datasets (``hm3d-like``, ``mp3d-like``) ship as package data and are built on first use
into a cache folder keyed by the config hash, so a changed config never reuses stale files.
"""

from __future__ import annotations

import functools
import gzip
import hashlib
import shutil
import tempfile
import zlib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
import yaml
from pydantic import Field, ValidationError, model_validator

from sernav.config import (
    DEFAULT_BENCHMARK_VERSION,
    BenchmarkVersion,
    StrictModel,
    benchmark_data_path,
    read_yaml,
    validate_model,
)
from sernav.errors import ConfigError
from sernav.sim.catalog import Catalog, load_catalog
from sernav.sim.episodes import (
    EpisodeSamplingConfig,
    ObjectGoal,
    ObjectNavEpisode,
    build_goals,
    episode_from_json,
    episode_to_json,
    goal_from_json,
    goal_to_json,
    read_json_gz,
    sample_episodes,
    write_json_gz,
)
from sernav.sim.generator import HouseGenConfig, generate_house
from sernav.sim.generator.context import DEFAULT_CONTEXT_STRENGTH, context_generator
from sernav.sim.generator.house_gen import GENERATOR_NAME
from sernav.sim.house import House, load_house, save_house
from sernav.sim.manifest import check_manifest, write_manifest
from sernav.sim.navmesh import NavGrid
from sernav.sim.scene import Scene
from sernav.vocabulary.cooccurrence import load_cooccurrence

NAMED_DATASETS = ("hm3d-like", "mp3d-like")
#: Bumped whenever the same config gives other episodes (view points, start sampling).
BUILDER_VERSION = "sernav-dataset-v1"


class SplitConfig(StrictModel):
    """One split: how many generated houses (ignored with ``house_files``) and episodes."""

    num_houses: int | None = Field(default=None, ge=1)
    episodes_per_house: int = Field(ge=1)


class DatasetConfig(StrictModel):
    """A dataset: goal vocabulary, seed, houses (generated or hand-written), episodes, splits.

    The format is documented in ``docs/datasets.md``.
    """

    name: str = Field(min_length=1)
    #: Version of the dataset's definition, bumped whenever its houses or episodes change
    #: on purpose (v2: houses v2, co-occurrence placement, larger mp3d-like); part of the
    #: cache key, so a new version is built afresh.
    version: int = Field(default=1, ge=1)
    vocabulary: Literal["hm3d", "mp3d"]
    seed: int = Field(default=100, ge=0)
    success_distance: float = Field(default=0.2, gt=0.0)
    houses: HouseGenConfig = HouseGenConfig()
    #: Hand-written house files (paths relative to the config file); replaces generation.
    house_files: list[str] | None = Field(default=None, min_length=1)
    episodes: EpisodeSamplingConfig = EpisodeSamplingConfig()
    splits: dict[str, SplitConfig]

    @model_validator(mode="after")
    def _check_splits(self) -> DatasetConfig:
        if not self.splits:
            raise ValueError("field 'splits': at least one split is required")
        for name, split in self.splits.items():
            if self.house_files is None and split.num_houses is None:
                raise ValueError(
                    f"field 'splits.{name}.num_houses': required unless house_files are given"
                )
        return self


@dataclass(frozen=True)
class DatasetSource:
    """A dataset config and the folder its relative paths are resolved against."""

    config: DatasetConfig
    base_dir: Path


def parse_dataset_config(data: object, source: str) -> DatasetConfig:
    """Validate a dataset config; any problem is one line naming ``source`` and the field."""
    return validate_model(DatasetConfig, data, source)


def load_dataset_config(
    name_or_path: str | Path, benchmark_version: BenchmarkVersion = DEFAULT_BENCHMARK_VERSION
) -> DatasetSource:
    """A named dataset (``hm3d-like``) at ``benchmark_version``, or a path to a dataset
    YAML (the version does not apply to a file)."""
    text = str(name_or_path)
    if text in NAMED_DATASETS:
        path = benchmark_data_path("datasets", text, benchmark_version)
    else:
        path = Path(text)
        if not path.exists():
            raise ConfigError(
                f"{text}: no such dataset (named datasets: {', '.join(NAMED_DATASETS)}; "
                "or give a dataset .yaml or a split .json.gz)"
            )
    config = parse_dataset_config(read_yaml(path), str(path))
    problem = _catalog_problem(config, load_catalog())
    if problem is not None:
        raise ConfigError(f"{path}: {problem}")
    for i, rel in enumerate(config.house_files or []):
        if not (path.parent / rel).is_file():
            raise ConfigError(
                f"{path}: field 'house_files.{i}': no such house file {path.parent / rel}"
            )
    return DatasetSource(config=config, base_dir=path.parent)


def _catalog_problem(config: DatasetConfig, catalog: Catalog) -> str | None:
    """A room type of the house program that the catalog does not know, as one line."""
    program = config.houses.program
    for i, room_type in enumerate(program.required_rooms):
        if room_type not in catalog.room_types:
            return f"field 'houses.program.required_rooms.{i}': unknown room type '{room_type}'"
    for room_type in program.optional_rooms:
        if room_type not in catalog.room_types:
            return f"field 'houses.program.optional_rooms.{room_type}': unknown room type"
    return None


def with_seed(source: DatasetSource, seed: int | None) -> DatasetSource:
    """``source`` with its seed replaced (None: kept)."""
    if seed is None:
        return source
    if seed < 0:
        raise ConfigError(f"dataset seed {seed}: must be a non-negative integer")
    return DatasetSource(
        config=source.config.model_copy(update={"seed": seed}), base_dir=source.base_dir
    )


def with_context_strength(source: DatasetSource, strength: float | None) -> DatasetSource:
    """``source`` with its houses' context strength replaced (None: kept; see
    :mod:`sernav.sim.generator.context`). Hand-written houses have none to scale."""
    if strength is None:
        return source
    config = source.config
    if config.house_files is not None:
        raise ConfigError(
            f"dataset {config.name}: --context-strength applies to generated houses only"
        )
    try:
        houses = HouseGenConfig.model_validate(
            {**config.houses.model_dump(), "context_strength": strength}
        )
    except ValidationError as exc:
        raise ConfigError(f"--context-strength {strength}: {exc.errors()[0]['msg']}") from None
    return DatasetSource(
        config=config.model_copy(update={"houses": houses}), base_dir=source.base_dir
    )


# ---------------------------------------------------------------------------- building


def _stable_int(text: str) -> int:
    return int.from_bytes(hashlib.sha256(text.encode()).digest()[:4], "little")


def _seed_for(cfg: DatasetConfig, split: str, index: int, stream: int) -> int:
    seq = np.random.SeedSequence(entropy=cfg.seed, spawn_key=(_stable_int(split), index, stream))
    return int(seq.generate_state(1, dtype=np.uint32)[0])


def build_split(
    source: DatasetSource,
    split: str,
    out_dir: Path,
    progress: Callable[[int, int], None] | None = None,
    catalog: Catalog | None = None,
    replace: bool = True,
) -> Path:
    """Build one split into ``out_dir`` (written to a temporary folder, then moved).

    An existing ``out_dir`` is replaced, or with ``replace=False`` kept (another process
    built the same split meanwhile). Returns the split file ``out_dir/{split}/{split}.json.gz``.
    """
    cfg = source.config
    if split not in cfg.splits:
        raise ConfigError(
            f"dataset {cfg.name}: field 'splits': no split '{split}' "
            f"(available: {', '.join(sorted(cfg.splits))})"
        )
    catalog = catalog or load_catalog()
    vocabulary = catalog.vocabulary(cfg.vocabulary)
    split_cfg = cfg.splits[split]
    out_dir = Path(out_dir)
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}-", dir=out_dir.parent))
    try:
        houses = _split_houses(source, split, split_cfg, catalog)
        total = len(houses)
        seen: set[str] = set()
        scene_ids: set[str] = set()
        count = 0
        for i, (file, make) in enumerate(houses):
            house = make()
            if house.id in seen:
                raise ConfigError(
                    f"{file}: field 'id': house id '{house.id}' is used by another house of "
                    "the dataset"
                )
            seen.add(house.id)
            try:
                scene = Scene(house, catalog)
            except ConfigError as exc:
                raise ConfigError(f"{file}: {exc}" if file else str(exc)) from exc
            scene_id = f"houses/{house.id}.json.gz"
            save_house(house, tmp / scene_id)
            scene_ids.add(scene_id)
            grid = NavGrid.from_scene(scene)
            goals = build_goals(scene, grid, sorted(vocabulary), cfg.episodes)
            rng = np.random.default_rng(_seed_for(cfg, split, i, 1))
            episodes = sample_episodes(
                scene,
                scene_id,
                grid,
                goals,
                split_cfg.episodes_per_house,
                rng,
                cfg.episodes,
                id_prefix=f"{house.id}_",
            )
            count += len(episodes)
            content = {
                "episodes": [episode_to_json(e) for e in episodes],
                "goals_by_category": {
                    f"{house.id}.json.gz_{cat}": [goal_to_json(g) for g in gs]
                    for cat, gs in sorted(goals.items())
                },
            }
            write_json_gz(tmp / split / "content" / f"{house.id}.json.gz", content)
            if progress is not None:
                progress(i + 1, total)
        write_json_gz(
            tmp / split / f"{split}.json.gz",
            {
                "episodes": [],
                "category_to_task_category_id": dict(vocabulary),
                "category_to_scene_annotation_category_id": dict(vocabulary),
            },
        )
        (tmp / "dataset.yaml").write_text(
            yaml.safe_dump(cfg.model_dump(mode="json"), sort_keys=False), encoding="utf-8"
        )
        write_manifest(tmp, split, count, scene_ids)
        move_into_place(tmp, out_dir, split, replace)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return out_dir / split / f"{split}.json.gz"


def move_into_place(tmp: Path, out_dir: Path, split: str, replace: bool) -> None:
    """Move a split built whole in ``tmp`` to ``out_dir``. With ``replace=False`` a copy that
    another process finished first is kept and ``tmp`` dropped, so concurrent builds of one
    split all succeed and none sees a half-written folder."""
    if out_dir.exists() and replace:
        shutil.rmtree(out_dir)
    try:
        tmp.replace(out_dir)
    except OSError:
        if replace or not (out_dir / split / f"{split}.json.gz").exists():
            raise
        shutil.rmtree(tmp, ignore_errors=True)


def _split_houses(
    source: DatasetSource, split: str, split_cfg: SplitConfig, catalog: Catalog
) -> list[tuple[str | None, Callable[[], House]]]:
    """``(file, make)`` per house of a split: ``file`` for hand-written houses, else ``None``."""
    cfg = source.config
    if cfg.house_files is not None:
        paths = [(source.base_dir / p).resolve() for p in cfg.house_files]
        return [(str(p), functools.partial(load_house, p)) for p in paths]
    assert split_cfg.num_houses is not None
    return [
        (
            None,
            functools.partial(
                generate_house,
                cfg.houses,
                _seed_for(cfg, split, i, 0),
                f"{split}_{i:04d}",
                catalog,
                goal_categories=frozenset(catalog.vocabulary(cfg.vocabulary)),
            ),
        )
        for i in range(split_cfg.num_houses)
    ]


def dataset_key(source: DatasetSource, split: str, catalog: Catalog | None = None) -> str:
    """Cache key of a split: the config (with its ``version``), the catalog, the
    co-occurrence table, the generator and episode-sampler versions and, for hand-written
    houses, the bytes of the house files."""
    cfg = source.config
    catalog = catalog or load_catalog()
    digest = hashlib.sha256()
    world = (catalog.config_hash(), load_cooccurrence().digest)
    # Another context strength's houses also depend on the context generator's version
    # (the default world's key is as before).
    context = (
        ()
        if cfg.houses.context_strength == DEFAULT_CONTEXT_STRENGTH
        else (context_generator(cfg.houses.context_strength),)
    )
    for part in (BUILDER_VERSION, GENERATOR_NAME, *context, cfg.config_hash(), *world, split):
        digest.update(part.encode())
        digest.update(b"\0")
    for rel in cfg.house_files or []:
        path = source.base_dir / rel
        try:
            digest.update(path.read_bytes())
        except OSError as exc:
            raise ConfigError(
                f"{path}: field 'house_files': cannot read house file ({exc.strerror})"
            ) from exc
    return digest.hexdigest()[:12]


def cached_split(
    source: DatasetSource,
    split: str,
    cache_dir: Path,
    progress: Callable[[int, int], None] | None = None,
    force: bool = False,
) -> Path:
    """The split file of a dataset, building it into ``cache_dir`` when not there yet
    (``force``: build it again and replace what is there, e.g. a damaged copy).

    Safe to call from several processes at once: each builds into its own temporary folder
    and the first to finish wins.
    """
    folder = Path(cache_dir) / "datasets" / f"{source.config.name}-{split}-"
    folder = folder.with_name(folder.name + dataset_key(source, split))
    split_file = folder / split / f"{split}.json.gz"
    if split_file.exists() and not force:
        return split_file
    return build_split(source, split, folder, progress=progress, replace=force)


# ----------------------------------------------------------------------------- loading


@dataclass(frozen=True)
class ObjectNavDataset:
    """Episodes and goals of one split, with the folder that holds the house files."""

    root: Path
    split: str
    episodes: tuple[ObjectNavEpisode, ...]
    goals_by_category: dict[str, tuple[ObjectGoal, ...]]
    category_to_task_category_id: dict[str, int]
    success_distance: float
    #: Goal vocabulary ("hm3d" / "mp3d"): from dataset.yaml, else told by the category map.
    vocabulary: str

    def goals_for(self, episode: ObjectNavEpisode) -> tuple[ObjectGoal, ...]:
        return self.goals_by_category.get(episode.goals_key, ())

    def house_path(self, episode: ObjectNavEpisode) -> Path:
        return self.root / episode.scene_id

    @staticmethod
    def load(split_file: Path, success_distance: float | None = None) -> ObjectNavDataset:
        """Load a split file and its content files (habitat's ObjectNav-v1 layout)."""
        split_file = Path(split_file)
        top = read_dataset_file(split_file)
        split = split_file.name.split(".")[0]
        root = split_file.parent.parent
        if "category_to_task_category_id" not in top:
            raise ConfigError(f"{split_file}: field 'category_to_task_category_id' is missing")
        cat_map = {str(k): int(v) for k, v in top["category_to_task_category_id"].items()}
        episodes = [episode_from_json(e, str(split_file)) for e in top.get("episodes", [])]
        goals: dict[str, tuple[ObjectGoal, ...]] = {}
        _add_goals(goals, top, str(split_file))
        content = split_file.parent / "content"
        if content.is_dir():
            for f in sorted(content.glob("*.json.gz")):
                data = read_dataset_file(f)
                episodes.extend(episode_from_json(e, str(f)) for e in data.get("episodes", []))
                _add_goals(goals, data, str(f))
        cfg_file = root / "dataset.yaml"
        stored = (
            parse_dataset_config(read_yaml(cfg_file), str(cfg_file)) if cfg_file.exists() else None
        )
        if success_distance is None:
            # Habitat's default when a split comes without its dataset config.
            success_distance = stored.success_distance if stored is not None else 0.1
        vocabulary = stored.vocabulary if stored is not None else _infer_vocabulary(cat_map)
        for ep in episodes:
            if ep.object_category not in cat_map:
                raise ConfigError(
                    f"{split_file}: episode {ep.episode_id}: category '{ep.object_category}' "
                    "is not in category_to_task_category_id"
                )
        return ObjectNavDataset(
            root=root,
            split=split,
            episodes=tuple(episodes),
            goals_by_category=goals,
            category_to_task_category_id=cat_map,
            success_distance=success_distance,
            vocabulary=vocabulary,
        )

    def check_manifest(self) -> None:
        """ConfigError if the split's files differ from its manifest (sim/manifest.py)."""
        check_manifest(
            self.root, self.split, len(self.episodes), {e.scene_id for e in self.episodes}
        )

    def check_house_files(self) -> None:
        """Read every house file the episodes use: a missing or damaged one raises a
        one-line ConfigError naming it (before a run rather than in each episode)."""
        for scene_id in sorted({e.scene_id for e in self.episodes}):
            path = self.root / scene_id
            try:
                load_house(path)
            except _DAMAGED as exc:
                raise ConfigError(f"{path}: damaged house file ({_reason(exc)})") from exc


#: What reading a truncated or corrupted (compressed) file raises besides a ConfigError.
_DAMAGED = (zlib.error, gzip.BadGzipFile, EOFError, UnicodeDecodeError, ValueError)


def _reason(exc: BaseException) -> str:
    return f"{type(exc).__name__}: {exc}"


def read_dataset_file(path: Path) -> dict[str, Any]:
    """A split or content file; a truncated or corrupted one is a one-line ConfigError."""
    try:
        return read_json_gz(path)
    except ConfigError:
        raise
    except _DAMAGED as exc:
        raise ConfigError(f"{path}: damaged file ({_reason(exc)})") from exc


def _infer_vocabulary(cat_map: dict[str, int]) -> str:
    catalog = load_catalog()
    for name in ("hm3d", "mp3d"):
        if catalog.vocabulary(name) == cat_map:
            return name
    raise ConfigError(
        "category_to_task_category_id matches neither the HM3D nor the MP3D goal vocabulary"
    )


def _add_goals(goals: dict[str, tuple[ObjectGoal, ...]], data: dict[str, object], src: str) -> None:
    gbc = data.get("goals_by_category", {})
    if not isinstance(gbc, dict):
        raise ConfigError(f"{src}: field 'goals_by_category' must be a mapping")
    for key, items in gbc.items():
        goals[str(key)] = tuple(goal_from_json(g, src) for g in items)
