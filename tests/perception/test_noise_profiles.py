"""Noise profiles: packaged YAMLs, user YAMLs, one-line errors naming the field."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import pytest
import yaml

from sernav.config import package_data_path
from sernav.errors import ConfigError
from sernav.perception import load_noise_profile, packaged_noise_profiles
from sernav.perception.profiles import catalog_categories


def test_the_three_profiles_ship():
    assert set(packaged_noise_profiles()) == {"oracle", "gdino", "yolo+gdino"}


@pytest.mark.parametrize("name", ["oracle", "gdino", "yolo+gdino"])
def test_packaged_profiles_load_and_take_the_noise_scale(name):
    profile = load_noise_profile(name, 0.5)
    assert profile.name == name
    assert profile.noise_scale == 0.5


def test_profiles_name_only_catalog_categories():
    known = catalog_categories()
    for name in packaged_noise_profiles():
        for category in load_noise_profile(name, 1.0).categories_named().values():
            assert category in known


def test_gdino_covers_the_known_confusions_of_the_goals():
    table = load_noise_profile("gdino", 1.0).confusion.table
    # instance of <row> labelled as <col>: what open-vocabulary detectors are known to
    # mistake for the HM3D goals (docs/perception.md, "Simulated detector")
    for true, label in [
        ("armchair", "sofa"),
        ("bench", "sofa"),
        ("monitor", "tv_monitor"),
        ("laptop", "tv_monitor"),
        ("picture", "tv_monitor"),
        ("window", "tv_monitor"),
        ("stool", "chair"),
        ("lamp", "plant"),
        ("teddy_bear", "plant"),
        ("sink", "toilet"),
        ("bed", "sofa"),
        ("refrigerator", "cabinet"),
        ("door", "cabinet"),
    ]:
        assert table[true][label] > 0, (true, label)


def test_yolo_gdino_is_cleaner_for_coco_labels():
    gdino = load_noise_profile("gdino", 1.0)
    yolo = load_noise_profile("yolo+gdino", 1.0)
    # G-DINO's false boxes are a per-frame pool; YOLO's a small rate per class and frame.
    assert gdino.hallucination_rate_for("sofa") is None
    assert yolo.expected_hallucinations(["sofa"]) < gdino.expected_hallucinations(["sofa"])
    assert yolo.detection_for("chair").miss_far < gdino.detection_for("chair").miss_far
    assert yolo.detection_for("armchair") == gdino.detection_for("armchair")  # GDINO's label
    assert yolo.confidence_for("toilet").correct.mean > gdino.confidence_for("toilet").correct.mean
    assert yolo.detector_for("sofa") == "yolo" and yolo.detector_for("armchair") == "gdino"


def test_hallucinations_per_frame_do_not_grow_with_the_labels_queried():
    gdino = load_noise_profile("gdino", 1.0)
    one = gdino.expected_hallucinations(["sofa"])
    many = gdino.expected_hallucinations(["sofa", "chair", "bed", "armchair", "lamp", "sink"])
    assert one == many == gdino.hallucination.rate_per_frame


def test_lookalikes_are_read_both_ways_from_the_confusion_table():
    gdino = load_noise_profile("gdino", 1.0)
    sofa = gdino.lookalikes_of("sofa")
    assert {"armchair", "bed", "bench", "seating"} <= sofa and "sofa" not in sofa
    assert load_noise_profile("oracle", 1.0).lookalikes_of("sofa") == frozenset()


def test_confidence_mean_follows_distance():
    conf = load_noise_profile("yolo+gdino", 1.0).confidence_for("chair").correct
    assert conf.far_mean is not None
    assert conf.mean_at(0.0) == conf.mean and conf.mean_at(1.0) == conf.far_mean
    assert conf.far_mean < conf.mean_at(0.5) < conf.mean


#: The parameters of each packaged profile version (sha256 of the loaded model's JSON dump):
#: changing a number without bumping ``version`` fails here, so a store never holds results of
#: two parameter sets under one version. Version 3 is issue 30's frozen fit.
PINNED = {
    ("oracle", 2): "9716ce6173ddd871",
    ("gdino", 2): "c17e1ca143524e53",
    ("yolo+gdino", 2): "247466948039366d",
    ("oracle", 3): "d30fe10f1d234c72",
    ("gdino", 3): "4371378f231020cb",
    ("yolo+gdino", 3): "69228d89849adf16",
}


@pytest.mark.parametrize("benchmark_version", [2, 3])
@pytest.mark.parametrize("name", ["oracle", "gdino", "yolo+gdino"])
def test_packaged_profile_parameters_are_pinned_to_their_version(name, benchmark_version):
    profile = load_noise_profile(name, 1.0, benchmark_version=benchmark_version)
    assert profile.version == benchmark_version
    blob = json.dumps(profile.model_dump(mode="json"), sort_keys=True).encode()
    digest = hashlib.sha256(blob).hexdigest()[:16]
    assert PINNED.get((name, profile.version)) == digest, (
        f"{name} v{profile.version} parameters changed: bump its version and pin {digest}"
    )


@pytest.mark.parametrize("name", ["oracle", "gdino", "yolo+gdino"])
def test_version_3_profiles_differ_from_version_2_only_where_the_fit_moved_them(name):
    """docs/perception.md, version 3: the fit moved YOLO's far confidence of correct
    detections (0.60 -> 0.42) and nothing else."""
    v2 = load_noise_profile(name, 1.0, benchmark_version=2).model_dump(mode="json")
    v3 = load_noise_profile(name, 1.0, benchmark_version=3).model_dump(mode="json")
    assert v2.pop("version") == 2 and v3.pop("version") == 3
    if name == "yolo+gdino":  # YOLO's numbers are the override of the COCO labels
        moved = [
            o["confidence"]["correct"] for v in (v2, v3) for o in v["overrides"] if o["confidence"]
        ]
        assert [m.pop("far_mean") for m in moved] == [0.60, 0.42]
    assert v2 == v3


def test_user_yaml_by_path(tmp_path: Path):
    data = yaml.safe_load(package_data_path("noise", "gdino.yaml").read_text())
    data["name"] = "mine"
    data["hallucination"]["rate_per_frame"] = 0.2
    path = tmp_path / "mine.yaml"
    path.write_text(yaml.safe_dump(data))
    profile = load_noise_profile(str(path), 2.0)
    assert profile.name == "mine" and profile.hallucination.rate_per_frame == 0.2
    assert profile.noise_scale == 2.0


def test_unknown_profile_lists_the_packaged_names():
    with pytest.raises(ConfigError) as err:
        load_noise_profile("gdinoo", 1.0)
    message = str(err.value)
    assert "\n" not in message
    assert all(name in message for name in ("oracle", "gdino", "yolo+gdino"))


def test_negative_noise_scale_is_an_error():
    with pytest.raises(ConfigError, match="noise scale"):
        load_noise_profile("gdino", -0.1)


def _broken(tmp_path: Path, edit) -> str:
    data = yaml.safe_load(package_data_path("noise", "gdino.yaml").read_text())
    edit(data)
    path = tmp_path / "broken.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError) as err:
        load_noise_profile(str(path), 1.0)
    message = str(err.value)
    assert "\n" not in message and str(path) in message
    return message


@pytest.mark.parametrize(
    ("edit", "field"),
    [
        (lambda d: d["detection"].update(miss_far=1.5), "detection.miss_far"),
        (lambda d: d["detection"].pop("near_m"), "detection.near_m"),
        (lambda d: d["confidence"]["correct"].update(std="wide"), "confidence.correct.std"),
        (lambda d: d["hallucination"].update(rate_per_frame=-1), "hallucination.rate_per_frame"),
        (lambda d: d["itm"]["field"].update(length_m=0), "itm.field.length_m"),
        (lambda d: d["itm"].update(similarity_floor=0.3), "itm.similarity_floor"),
        (lambda d: d["confusion"].update(confusability_shape=0), "confusion.confusability_shape"),
        (lambda d: d["mask"].update(blur=3), "mask.blur"),
        (lambda d: d["confusion"]["table"]["sofa"].update(chair=0.99), "confusion.table.sofa"),
        (lambda d: d["confusion"]["table"].update(sofaa={"chair": 0.1}), "confusion.table.sofaa"),
        (lambda d: d["confusion"]["table"]["sofa"].update(chiar=0.1), "confusion.table.sofa.chiar"),
        (
            lambda d: d.update(
                overrides=[{"categories": ["chair"], "detection": {"miss_near": 0}}]
            ),
            "overrides.0.detection.miss_far",
        ),
        (lambda d: d["detection"].update(far_m=0.5), "detection"),
    ],
)
def test_malformed_profile_is_a_one_line_error_naming_the_field(tmp_path, edit, field):
    assert f"field '{field}" in _broken(tmp_path, edit)


def test_yaml_syntax_error_is_one_line(tmp_path: Path):
    path = tmp_path / "bad.yaml"
    path.write_text("name: [unclosed\n")
    with pytest.raises(ConfigError, match="invalid YAML"):
        load_noise_profile(str(path), 1.0)
