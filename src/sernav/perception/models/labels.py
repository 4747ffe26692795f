"""Label text: sernav categories as model prompts, and the COCO classes of YOLO models."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

#: The 80 COCO classes in the order YOLOv8 models (and their ONNX exports) output them.
COCO_CLASSES: tuple[str, ...] = (
    "person", "bicycle", "car", "motorcycle", "airplane", "bus", "train", "truck", "boat",
    "traffic light", "fire hydrant", "stop sign", "parking meter", "bench", "bird", "cat",
    "dog", "horse", "sheep", "cow", "elephant", "bear", "zebra", "giraffe", "backpack",
    "umbrella", "handbag", "tie", "suitcase", "frisbee", "skis", "snowboard", "sports ball",
    "kite", "baseball bat", "baseball glove", "skateboard", "surfboard", "tennis racket",
    "bottle", "wine glass", "cup", "fork", "knife", "spoon", "bowl", "banana", "apple",
    "sandwich", "orange", "broccoli", "carrot", "hot dog", "pizza", "donut", "cake", "chair",
    "couch", "potted plant", "bed", "dining table", "toilet", "tv", "laptop", "mouse",
    "remote", "keyboard", "cell phone", "microwave", "oven", "toaster", "sink",
    "refrigerator", "book", "clock", "vase", "scissors", "teddy bear", "hair drier",
    "toothbrush",
)  # fmt: skip

#: sernav category -> COCO class, where the names differ (the rest match by spelling).
COCO_ALIASES: Mapping[str, str] = {
    "sofa": "couch",
    "tv_monitor": "tv",
    "plant": "potted plant",
    "dining_table": "dining table",
    "teddy_bear": "teddy bear",
}

#: Default prompt text for categories whose name alone is a poor prompt.
DEFAULT_PROMPTS: Mapping[str, str] = {
    "tv_monitor": "tv",
    "gym_equipment": "exercise machine",
    "chest_of_drawers": "chest of drawers",
    "seating": "seat",
}


def prompt_text(label: str, overrides: Mapping[str, str]) -> str:
    """What a model is prompted with for ``label``: override, default, or the spaced name."""
    if label in overrides:
        return overrides[label]
    if label in DEFAULT_PROMPTS:
        return DEFAULT_PROMPTS[label]
    return label.replace("_", " ")


def coco_class(label: str, classes: Sequence[str]) -> str | None:
    """The class of ``classes`` that detects the sernav category ``label``, if any: the
    label itself, its COCO alias, or its name with spaces."""
    for name in (label, COCO_ALIASES.get(label), label.replace("_", " ")):
        if name is not None and name in classes:
            return name
    return None


def class_to_labels(labels: Sequence[str], classes: Sequence[str]) -> dict[int, list[str]]:
    """Class index -> the queried labels it answers (several labels may share a class)."""
    index = {name: i for i, name in enumerate(classes)}
    out: dict[int, list[str]] = {}
    for label in labels:
        cls = coco_class(label, classes)
        if cls is not None:
            out.setdefault(index[cls], []).append(label)
    return out
