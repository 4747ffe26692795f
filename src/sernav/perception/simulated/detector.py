"""The simulated open-vocabulary detector: ground truth seen through a noise profile.

For each instance visible in the id image with at least ``visibility.min_pixels`` pixels:

1. **Label.** Each look-alike ``l`` of the instance's row of the confusion table has a
   *confusability* ``c_l``, drawn once per *(seed, house, instance, l)* from a Beta
   distribution with the table value times ``mean_scale`` as mean
   (:class:`~sernav.perception.profiles.ConfusionConfig`): most instances are rarely
   mistaken, a few strongly. A view at distance ``d`` labels it ``l`` with probability
   ``noise_scale * c_l * g(d)``, ``g`` rising from ``close_factor`` at ``near_m`` to 1 at
   ``far_m``. The uniform number that picks the look-alike (or none) is drawn once per
   *(seed, house, instance, viewing sector)*: a confusion persists while the camera sees
   the instance from about the same direction and beyond the same distance, resolves up
   close, and a strongly confusable instance is mistaken from most directions. The output
   label is the look-alike if it was queried, else the true category if it was queried,
   else the instance is not reported.
2. **Miss.** Detected with ``p = (1 - miss(d)) * (1 - miss_small * smallness(area))`` (the
   parameters of the output label's detector), one draw per *(seed, episode, step, instance)*.
3. **Confidence** (a box under the detector's output cut ``floor`` is not reported) from
   the ``correct`` distribution of the output label's detector at distance ``d``, or for a
   look-alike label from the ``confused`` one, moved towards the near ``correct`` mean by
   ``confusable_lift * c_l`` (a strongly confusable instance scores like a clear near view
   of the label, from any distance); a share ``persistence`` of its variance is fixed per
   (house, instance, viewing sector), the rest drawn per step.
4. **Box and mask** from the instance's pixels, box edges jittered, mask eroded and shifted;
   the mask is built only if someone reads it.

Then **hallucinated** boxes centred on background pixels (walls, floor, ceiling, nothing):
a Poisson(``hallucination.rate_per_frame``) number per frame for the open-vocabulary
detector, each labelled with one of the queried labels it reports (so the rate does not grow
with the number of labels asked for), plus Poisson(``hallucination_rate_per_label``) per
queried label of a closed-set detector (an override: YOLO scores each of its classes in every
frame).

``d`` is the median metric depth over the instance's pixels. Everything random is a pure
function of ``(seed, episode_key, step)`` or ``(seed, house)`` (see
:mod:`sernav.perception.simulated.keys`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from enum import IntEnum
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from sernav.errors import EpisodeError
from sernav.perception.base import (
    BoolMask,
    Detection,
    check_depth_metres,
    check_rgb,
    unique_labels,
)
from sernav.perception.phrases import default_phrase_cache
from sernav.perception.profiles import (
    ConfidenceDistribution,
    DetectionConfig,
    NoiseProfile,
    catalog_categories,
)
from sernav.perception.simulated.feed import GroundTruthFeed, SimulatorFrame
from sernav.perception.simulated.frame import FrameAnalysis, FrameAnalyzer, InstanceLookup
from sernav.perception.simulated.keys import (
    FRAME_TAG,
    HOUSE_TAG,
    U64,
    derive_key,
    label_id,
    normal_block,
    normals,
    uniform_block,
    uniforms,
)
from sernav.perception.simulated.wording import PhraseGrounder

DetectionKind = Literal["correct", "confused", "hallucinated"]

#: Random positions tried per hallucinated box to find a background pixel for its centre.
HALLUCINATION_PROBES = 16
#: Item id of the per-frame pool of open-vocabulary hallucinations (no label has it).
POOL_ITEM = 0x504F4F4C
_MASK64 = (1 << 64) - 1


class _Stream(IntEnum):
    """Stream numbers of the counter-based random draws (one per kind of decision)."""

    CONFUSION = 1
    DETECT = 2
    CONFIDENCE = 3
    BOX_X0 = 4
    BOX_Y0 = 5
    BOX_X1 = 6
    BOX_Y1 = 7
    MASK_DX = 8
    MASK_DY = 9
    HALLUCINATION_COUNT = 10
    HALLUCINATION_PROBE_U = 11
    HALLUCINATION_PROBE_V = 12
    HALLUCINATION_SIDE_W = 13
    HALLUCINATION_SIDE_H = 14
    HALLUCINATION_CONFIDENCE = 15
    CONFUSABILITY = 16
    HALLUCINATION_LABEL = 17
    SECTOR = 18
    PHRASE_DETECT = 19
    PHRASE_CONFIDENCE = 20
    PHRASE_CONFUSION = 21


@dataclass(frozen=True)
class DetectionTruth:
    """What a detection really was (for calibration and tests; agents never see it)."""

    kind: DetectionKind
    instance_id: int | None
    true_category: str | None
    distance_m: float | None
    visible_pixels: int


@dataclass(frozen=True)
class TracedDetection:
    detection: Detection
    truth: DetectionTruth


@dataclass(frozen=True)
class _ConfusionRow:
    look_alikes: tuple[str, ...]
    means: NDArray[np.float64]


@dataclass(frozen=True)
class _LabelParams:
    detection: DetectionConfig
    correct: ConfidenceDistribution
    confused: ConfidenceDistribution
    hallucinated: ConfidenceDistribution
    floor: float
    lift: float
    #: Per-label rate of a closed-set detector, or None: the open-vocabulary per-frame pool.
    hallucination_rate: float | None


def ramp(value: float, lo: float, hi: float) -> float:
    """0 at or below ``lo``, 1 at or above ``hi``, linear between."""
    return min(1.0, max(0.0, (value - lo) / (hi - lo)))


def detection_probability(
    cfg: DetectionConfig, distance_m: float, pixels: int, min_pixels: int, noise_scale: float
) -> float:
    """Probability that a visible instance is reported (see the module docstring)."""
    miss = cfg.miss_near + (cfg.miss_far - cfg.miss_near) * ramp(distance_m, cfg.near_m, cfg.far_m)
    if cfg.full_area_px > min_pixels:
        smallness = math.log(cfg.full_area_px / pixels) / math.log(cfg.full_area_px / min_pixels)
        smallness = min(1.0, max(0.0, smallness))
    else:
        smallness = 0.0
    p_seen = 1.0 - min(1.0, noise_scale * miss)
    p_big_enough = 1.0 - min(1.0, noise_scale * cfg.miss_small * smallness)
    return p_seen * p_big_enough


def scaled_confidence(
    dist: ConfidenceDistribution,
    z: float,
    floor: float,
    noise_scale: float,
    far: float = 0.0,
    mean: float | None = None,
) -> float | None:
    """A confidence: the mean moves from 1 (the oracle, ``noise_scale`` 0) to the profile's
    at ``noise_scale`` 1 and stays there above it, the spread grows with ``noise_scale``
    (above 1 right and wrong boxes get harder to tell apart, not rarer). ``far`` in
    ``[0, 1]`` places the mean between the distribution's near and far means (``mean``
    replaces it). None below ``floor``: the detector does not report a box under its output
    cut (a miss for a true object)."""
    m = dist.mean_at(far) if mean is None else mean
    value = 1.0 - min(1.0, noise_scale) * (1.0 - m) + noise_scale * dist.std * z
    return None if value < floor else min(1.0, value)


def reported_share(
    dist: ConfidenceDistribution, floor: float, noise_scale: float, far: float = 0.0
) -> float:
    """Share of boxes drawn from ``dist`` (its mean at ``far``) that reach ``floor``."""
    mean = 1.0 - min(1.0, noise_scale) * (1.0 - dist.mean_at(far))
    std = noise_scale * dist.std
    if std <= 0.0:
        return 1.0 if mean >= floor else 0.0
    return 0.5 * math.erfc((floor - mean) / (std * math.sqrt(2.0)))


def beta_quantile(
    shape: float, mean: NDArray[np.float64], u: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Quantile ``u`` of ``Beta(shape, shape (1 - mean) / mean)`` (0 for mean 0, 1 for 1)."""
    from scipy.special import betaincinv

    m = np.clip(mean, 0.0, 1.0)
    inner = (m > 0.0) & (m < 1.0)
    out = np.where(m >= 1.0, 1.0, 0.0)
    if inner.any():
        a = np.full(int(inner.sum()), shape)
        b = shape * (1.0 - m[inner]) / m[inner]
        out[inner] = betaincinv(a, b, u[inner])
    return np.asarray(out, dtype=np.float64)


def poisson_quantile(rate: float, u: float) -> int:
    """The Poisson(``rate``) count whose CDF first exceeds ``u`` (inverse-CDF sampling)."""
    k, term = 0, math.exp(-rate)
    cdf = term
    while u >= cdf and term > 0.0:
        k += 1
        term *= rate / k
        cdf += term
    return k


class SimulatedDetector:
    """:class:`~sernav.perception.base.Detector` over the ground truth of a feed."""

    def __init__(
        self,
        profile: NoiseProfile,
        feed: GroundTruthFeed,
        seed: int,
        analyzer: FrameAnalyzer | None = None,
        phrases: PhraseGrounder | None = None,
    ) -> None:
        if seed < 0:
            raise ValueError(f"seed must be >= 0, got {seed}")
        self.profile = profile
        self.feed = feed
        self.seed = seed
        self.analyzer = analyzer if analyzer is not None else FrameAnalyzer()
        #: Groundings of labels that are no category name (built on the first such label).
        self.phrases = phrases
        self._known_categories = catalog_categories()
        self._noise = profile.noise_scale
        self._rows = {
            true: _ConfusionRow(tuple(row), np.fromiter(row.values(), dtype=float))
            for true, row in ((t, profile.confusion.means(t)) for t in profile.confusion.table)
            if row
        }
        #: label -> {true category: index of the label in its row}: the categories the
        #: profile reports as that label (a phrase naming the label inherits them).
        self._confused_as: dict[str, dict[str, int]] = {}
        for true, row in self._rows.items():
            for k, look_alike in enumerate(row.look_alikes):
                self._confused_as.setdefault(look_alike, {})[true] = k
        self._params: dict[str, _LabelParams] = {}
        self._house: str | None = None
        self._confusability: dict[int, NDArray[np.float64]] = {}
        self._centers: tuple[InstanceLookup, NDArray[np.float64]] | None = None

    # ------------------------------------------------------------------ public API

    def detect(
        self,
        rgb: NDArray[np.uint8],
        depth: NDArray[np.floating],
        labels: Sequence[str],
    ) -> list[Detection]:
        """Detections of ``labels`` in the current view; ``depth`` in metres."""
        return [t.detection for t in self.detect_with_truth(rgb, depth, labels)]

    def detect_with_truth(
        self,
        rgb: NDArray[np.uint8],
        depth: NDArray[np.floating],
        labels: Sequence[str],
    ) -> list[TracedDetection]:
        """Like :meth:`detect`, each detection paired with what it really was."""
        frame = self.feed.current()
        shape = check_rgb(rgb)
        if frame.shape != shape:
            raise EpisodeError(
                f"simulator frame {frame.shape} does not match the image {shape}: "
                "was the frame of this step published?"
            )
        depth_m = check_depth_metres(depth, shape)
        queried = unique_labels(labels)
        if not queried:
            return []
        # Category names take the profile's own path; any other label is a phrase, answered
        # after them by its grounding (sernav.perception.simulated.wording).
        phrases = [label for label in queried if label not in self._known_categories]
        label_set = frozenset(queried) if not phrases else frozenset(queried) - set(phrases)
        frame_key = derive_key(self.seed, frame.episode_key, FRAME_TAG, frame.step)
        analysis = self.analyzer.analyse(frame)
        if frame.house != self._house:
            self._house = frame.house
            self._confusability.clear()
        out = self._instances(analysis, depth_m, label_set, frame_key)
        if phrases:
            out.extend(self._phrase_instances(analysis, depth_m, phrases, out))
        out.extend(self._hallucinations(frame.semantic, analysis.lookup, queried, frame_key))
        out.sort(key=lambda t: -t.detection.confidence)
        return out

    # ------------------------------------------------------------------ instances

    def _instances(
        self,
        analysis: FrameAnalysis,
        depth_m: NDArray[np.float32],
        label_set: frozenset[str],
        frame_key: U64,
    ) -> list[TracedDetection]:
        lookup, counts = analysis.lookup, analysis.counts
        min_pixels = self.profile.visibility.min_pixels
        ids = self._reportable(lookup, counts, min_pixels, label_set)
        if ids.size == 0:
            return []
        s = self._noise
        # Draws fixed per (house, instance, viewing sector): the label's look-alike pick and
        # the persistent part of the confidence.
        view_items = (ids << 8) + self._sectors(analysis.frame, lookup, ids)
        house_key = derive_key(self.seed, analysis.frame.house, HOUSE_TAG)
        u_confusion = uniforms(house_key, view_items, _Stream.CONFUSION)
        z_view = normals(house_key, view_items, _Stream.CONFIDENCE)
        u_detect = uniforms(frame_key, ids, _Stream.DETECT)
        z = normal_block(frame_key, ids, _NORMAL_STREAMS)  # rows: confidence, box x4, shift x2
        rho = self.profile.confidence.persistence
        z_conf = math.sqrt(rho) * z_view + math.sqrt(1.0 - rho) * z[0]
        mask_cfg = self.profile.mask
        box_jitter = s * mask_cfg.box_jitter
        shift_std = s * mask_cfg.jitter_px
        erode = round(s * mask_cfg.erode_px)
        H, W = analysis.frame.shape
        out: list[TracedDetection] = []
        for i, iid in enumerate(ids.tolist()):
            category = lookup.categories[lookup.category_of[iid]]
            pixels = int(counts[iid])
            geom = analysis.geometry(iid, depth_m)
            label, kind, c = self._label(
                iid, category, float(u_confusion[i]), geom.distance_m, label_set
            )
            if label is None:
                continue
            params = self._label_params(label)
            p = detection_probability(params.detection, geom.distance_m, pixels, min_pixels, s)
            if u_detect[i] >= p:
                continue
            cfg = params.detection
            far = ramp(geom.distance_m, cfg.near_m, cfg.far_m)
            if kind == "correct":
                confidence = scaled_confidence(
                    params.correct, float(z_conf[i]), params.floor, s, far
                )
            else:
                # a strongly confusable instance scores like a clear near view of the label,
                # from any distance (G-DINO: a bed as "couch" at 0.90 from afar)
                lo, hi = params.confused.mean_at(far), params.correct.mean
                mean = lo + params.lift * c * max(0.0, hi - lo)
                confidence = scaled_confidence(
                    params.confused, float(z_conf[i]), params.floor, s, far, mean
                )
            if confidence is None:
                continue
            box = _jitter_box(geom.box, z[1:5, i] * box_jitter, W, H)
            shift = (round(float(z[5, i]) * shift_std), round(float(z[6, i]) * shift_std))
            mask = _InstanceMask((H, W), geom.box, geom.crop, erode, shift)
            out.append(
                TracedDetection(
                    Detection(label, confidence, box, mask, self.profile.detector_for(label)),
                    DetectionTruth(kind, iid, category, geom.distance_m, pixels),
                )
            )
        return out

    def _grounder(self) -> PhraseGrounder:
        if self.phrases is None:
            self.phrases = PhraseGrounder(default_phrase_cache())
        return self.phrases

    def _phrase_instances(
        self,
        analysis: FrameAnalysis,
        depth_m: NDArray[np.float32],
        phrases: list[str],
        reported: list[TracedDetection],
    ) -> list[TracedDetection]:
        """Instances answering a phrase: those of the category it names, seen through its
        wording factor, and look-alikes. A look-alike is an instance of a category the
        profile's confusion table reports as the named category (its visual confusability
        ``c_l`` of the instance, as on the category path: the look-alike is in the image,
        not in the word) or of a category whose name is close to the phrase (``related``).
        The two confusions are combined by their maximum, per instance and view: ``p =
        max(P(the category path labels it as the named category), min(1, s c_related))``;
        the confidence lift takes ``max(c_l, c_related)``. Maximum, not a union of
        independent causes: a name close to the phrase (armchair to "couch") mostly measures
        the same visual kinship the table holds, so a union would count it twice; the
        maximum leaves a synonym with no related names exactly the named category's
        confusions. An instance one label already reported is not reported again (one label
        per box)."""
        lookup, counts = analysis.lookup, analysis.counts
        min_pixels = self.profile.visibility.min_pixels
        taken = {t.truth.instance_id for t in reported}
        s = self._noise
        wording = self._grounder().config
        frame = analysis.frame
        H, W = frame.shape
        out: list[TracedDetection] = []
        for phrase in phrases:
            grounding = self._grounder().ground(phrase)
            wanted = {grounding.named} if grounding.named is not None else set()
            wanted.update(grounding.related)
            inherited = (
                self._confused_as.get(grounding.named, {}) if grounding.named is not None else {}
            )
            wanted.update(inherited)
            if not wanted:
                continue
            codes = np.array([c in wanted for c in lookup.categories] + [False], dtype=np.bool_)
            keep = (counts >= min_pixels) & ~lookup.background & codes[lookup.category_of]
            ids = np.flatnonzero(keep).astype(np.int64)
            ids = np.array([i for i in ids.tolist() if i not in taken], dtype=np.int64)
            if ids.size == 0:
                continue
            # Keys of their own per phrase: the category path's draws stay as they are.
            lid = label_id(phrase)
            phrase_frame = derive_key(self.seed, frame.episode_key, FRAME_TAG, frame.step, lid)
            phrase_house = derive_key(self.seed, frame.house, HOUSE_TAG, lid)
            view_items = (ids << 8) + self._sectors(frame, lookup, ids)
            u_confusion = uniforms(phrase_house, view_items, _Stream.PHRASE_CONFUSION)
            u_detect = uniforms(phrase_frame, ids, _Stream.PHRASE_DETECT)
            z_conf = normals(phrase_frame, ids, _Stream.PHRASE_CONFIDENCE)
            z = normal_block(phrase_frame, ids, _NORMAL_STREAMS)
            params = self._label_params(phrase)
            cfg = params.detection
            for i, iid in enumerate(ids.tolist()):
                category = lookup.categories[lookup.category_of[iid]]
                pixels = int(counts[iid])
                geom = analysis.geometry(iid, depth_m)
                far = ramp(geom.distance_m, cfg.near_m, cfg.far_m)
                p = detection_probability(cfg, geom.distance_m, pixels, min_pixels, s)
                kind: DetectionKind
                if category == grounding.named:
                    kind = "correct"
                    p *= grounding.recall_scale(wording)
                    mean = params.correct.mean_at(far) - grounding.confidence_drop(wording)
                    dist = params.correct
                else:
                    kind = "confused"
                    c = grounding.related.get(category, 0.0)
                    p_confused = min(1.0, s * c)
                    index = inherited.get(category)
                    if index is not None:
                        image = self._picked_as(iid, category, index, geom.distance_m)
                        p_confused = max(p_confused, image)
                        row = self._rows[category]
                        c = max(c, float(self._confusability_of(iid, row)[index]))
                    if s <= 0.0 or u_confusion[i] >= p_confused:
                        continue
                    lo, hi = params.confused.mean_at(far), params.correct.mean
                    mean = lo + params.lift * c * max(0.0, hi - lo)
                    dist = params.confused
                if u_detect[i] >= p:
                    continue
                confidence = scaled_confidence(dist, float(z_conf[i]), params.floor, s, far, mean)
                if confidence is None:
                    continue
                taken.add(iid)
                box = _jitter_box(geom.box, z[1:5, i] * s * self.profile.mask.box_jitter, W, H)
                shift_std = s * self.profile.mask.jitter_px
                shift = (round(float(z[5, i]) * shift_std), round(float(z[6, i]) * shift_std))
                erode = round(s * self.profile.mask.erode_px)
                mask = _InstanceMask((H, W), geom.box, geom.crop, erode, shift)
                out.append(
                    TracedDetection(
                        Detection(phrase, confidence, box, mask, self.profile.detector_for(phrase)),
                        DetectionTruth(kind, iid, category, geom.distance_m, pixels),
                    )
                )
        return out

    def _sectors(
        self, frame: SimulatorFrame, lookup: InstanceLookup, ids: NDArray[np.int64]
    ) -> NDArray[np.int64]:
        """The viewing sector (of ``confusion.view_sectors`` around each instance, at a
        random offset per instance) the camera is in; 0 without a pose or with one sector."""
        sectors = self.profile.confusion.view_sectors
        if frame.pose is None or sectors <= 1:
            return np.zeros(ids.size, dtype=np.int64)
        centers = self._centers_of(frame, lookup)
        x, z, _ = frame.pose
        bearing = np.arctan2(z - centers[ids, 1], x - centers[ids, 0]) / (2.0 * math.pi)
        offset = uniforms(derive_key(self.seed, frame.house, HOUSE_TAG), ids, _Stream.SECTOR)
        turns = np.mod(bearing + offset, 1.0)
        return np.asarray(np.minimum((turns * sectors).astype(np.int64), sectors - 1))

    def _centers_of(self, frame: SimulatorFrame, lookup: InstanceLookup) -> NDArray[np.float64]:
        if self._centers is None or self._centers[0] is not lookup:
            centers = np.zeros((lookup.size + 1, 2), dtype=np.float64)
            for iid, info in frame.instance_table.items():
                if 0 < iid <= lookup.size:
                    centers[iid] = (info.center[0], info.center[2])
            self._centers = (lookup, centers)
        return self._centers[1]

    def _reportable(
        self,
        lookup: InstanceLookup,
        counts: NDArray[np.int64],
        min_pixels: int,
        label_set: frozenset[str],
    ) -> NDArray[np.int64]:
        """Visible instances whose category could produce one of the queried labels."""
        possible = np.zeros(len(lookup.categories) + 1, dtype=np.bool_)  # last: unknown id
        for code, category in enumerate(lookup.categories):
            row = self._rows.get(category)
            possible[code] = category in label_set or (
                row is not None and not label_set.isdisjoint(row.look_alikes)
            )
        keep = (counts >= min_pixels) & ~lookup.background & possible[lookup.category_of]
        return np.flatnonzero(keep).astype(np.int64)

    def _label(
        self,
        instance_id: int,
        category: str,
        u: float,
        distance_m: float,
        label_set: frozenset[str],
    ) -> tuple[str | None, DetectionKind, float]:
        """The view's label of an instance, its kind, and the confusability behind it."""
        row = self._rows.get(category)
        if row is not None and self._noise > 0.0:
            c = self._confusability_of(instance_id, row)
            cumulative = self._pick_bounds(c, distance_m)
            k = int(np.searchsorted(cumulative, u, side="right"))
            if k < len(row.look_alikes) and row.look_alikes[k] in label_set:
                return row.look_alikes[k], "confused", float(c[k])
        if category in label_set:
            return category, "correct", 0.0
        return None, "correct", 0.0

    def _pick_bounds(self, c: NDArray[np.float64], distance_m: float) -> NDArray[np.float64]:
        """Upper bounds of the look-alikes' intervals of the pick's uniform at ``distance_m``:
        look-alike ``k`` is picked with probability ``noise_scale * c_k * g(d)``, ``g``
        rising from ``close_factor`` at the confusion's ``near_m`` to 1 at its ``far_m``."""
        cfg = self.profile.confusion
        g = cfg.close_factor + (1.0 - cfg.close_factor) * ramp(distance_m, cfg.near_m, cfg.far_m)
        cumulative = np.cumsum(c * (self._noise * g))
        if cumulative[-1] > 1.0:  # a large noise scale saturates: always confused
            cumulative = cumulative / cumulative[-1]
        return cumulative

    def _picked_as(self, instance_id: int, category: str, index: int, distance_m: float) -> float:
        """The probability that the category path labels this instance with look-alike
        ``index`` of its row at ``distance_m`` (the width of that look-alike's interval)."""
        row = self._rows[category]
        bounds = self._pick_bounds(self._confusability_of(instance_id, row), distance_m)
        return float(bounds[index] - (bounds[index - 1] if index > 0 else 0.0))

    def _confusability_of(self, instance_id: int, row: _ConfusionRow) -> NDArray[np.float64]:
        """``c_l`` per look-alike of the instance's row, drawn once per (seed, house)."""
        c = self._confusability.get(instance_id)
        if c is None:
            shape = self.profile.confusion.confusability_shape
            if shape is None:
                c = row.means
            else:
                assert self._house is not None
                key = derive_key(self.seed, self._house, HOUSE_TAG)
                items = [(instance_id << 16) + k for k in range(len(row.look_alikes))]
                c = beta_quantile(shape, row.means, uniforms(key, items, _Stream.CONFUSABILITY))
            self._confusability[instance_id] = c
        return c

    def confusability(self, frame_house: str, instance_id: int, category: str) -> dict[str, float]:
        """The look-alike confusabilities of one instance of a house (for calibration)."""
        row = self._rows.get(category)
        if row is None:
            return {}
        if frame_house != self._house:
            self._house = frame_house
            self._confusability.clear()
        c = self._confusability_of(instance_id, row)
        return dict(zip(row.look_alikes, (float(v) for v in c), strict=True))

    # ------------------------------------------------------------------ hallucinations

    def _hallucinations(
        self,
        semantic: NDArray[np.int32],
        lookup: InstanceLookup,
        labels: tuple[str, ...],
        frame_key: U64,
    ) -> list[TracedDetection]:
        """The per-frame pool of the open-vocabulary detector (each box takes one of the
        queried labels it reports) and the per-label false boxes of a closed-set one."""
        s = self._noise
        out: list[TracedDetection] = []
        if s <= 0.0:
            return out
        pooled = sorted(
            (label for label in labels if self._label_params(label).hallucination_rate is None),
            key=label_id,
        )
        boxes: list[tuple[int, str]] = []  # (item, label)
        rate = s * self.profile.hallucination.rate_per_frame
        if pooled and rate > 0.0:
            u_count = float(uniforms(frame_key, [POOL_ITEM], _Stream.HALLUCINATION_COUNT)[0])
            count = poisson_quantile(rate, u_count)
            if count:
                items = [((POOL_ITEM << 8) + k) & _MASK64 for k in range(count)]
                u_label = uniforms(frame_key, items, _Stream.HALLUCINATION_LABEL)
                for item, u in zip(items, u_label, strict=True):
                    boxes.append((item, pooled[min(len(pooled) - 1, int(u * len(pooled)))]))
        own = [label for label in labels if self._label_params(label).hallucination_rate]
        if own:
            lids = [label_id(label) for label in own]
            u_count_own = uniforms(frame_key, lids, _Stream.HALLUCINATION_COUNT)
            for label, lid, u in zip(own, lids, u_count_own, strict=True):
                per_label = self._label_params(label).hallucination_rate
                assert per_label is not None
                for k in range(poisson_quantile(s * per_label, float(u))):
                    boxes.append((((lid << 8) + k) & _MASK64, label))
        for item, label in boxes:
            traced = self._hallucinated_box(semantic, lookup, item, label, frame_key)
            if traced is not None:
                out.append(traced)
        return out

    def _hallucinated_box(
        self, semantic: NDArray[np.int32], lookup: InstanceLookup, item: int, label: str, key: U64
    ) -> TracedDetection | None:
        H, W = semantic.shape
        cfg = self.profile.hallucination
        params = self._label_params(label)
        probes = [((item << 5) + j) & _MASK64 for j in range(HALLUCINATION_PROBES)]
        u_probe = uniform_block(key, probes, _PROBE_STREAMS)
        us = (u_probe[0] * W).astype(np.intp)
        vs = (u_probe[1] * H).astype(np.intp)
        ids = np.minimum(semantic[vs, us], lookup.size)
        on_background = np.flatnonzero(lookup.background[ids])
        if on_background.size == 0:
            return None  # no background found: the view is filled by objects
        cu, cv = int(us[on_background[0]]), int(vs[on_background[0]])
        u_side = uniform_block(key, [item], _SIDE_STREAMS)[:, 0]
        side_w, side_h = cfg.min_side_px * (cfg.max_side_px / cfg.min_side_px) ** u_side
        x0 = max(0, round(cu + 0.5 - side_w / 2))
        x1 = min(W, max(x0 + 1, round(cu + 0.5 + side_w / 2)))
        y0 = max(0, round(cv + 0.5 - side_h / 2))
        y1 = min(H, max(y0 + 1, round(cv + 0.5 + side_h / 2)))
        z = float(normals(key, [item], _Stream.HALLUCINATION_CONFIDENCE)[0])
        confidence = scaled_confidence(params.hallucinated, z, params.floor, self._noise)
        if confidence is None:
            return None
        crop = lookup.background[np.minimum(semantic[y0:y1, x0:x1], lookup.size)]
        mask = _EllipseMask((H, W), (x0, y0, x1, y1), crop, (cu, cv))
        return TracedDetection(
            Detection(label, confidence, (x0, y0, x1, y1), mask, self.profile.detector_for(label)),
            DetectionTruth("hallucinated", None, None, None, 0),
        )

    # ------------------------------------------------------------------ caches

    def _label_params(self, label: str) -> _LabelParams:
        params = self._params.get(label)
        if params is None:
            p = self.profile
            conf = p.confidence_for(label)
            params = _LabelParams(
                detection=p.detection_for(label),
                correct=conf.correct,
                confused=conf.confused,
                hallucinated=conf.hallucinated,
                floor=conf.floor,
                lift=conf.confusable_lift,
                hallucination_rate=p.hallucination_rate_for(label),
            )
            self._params[label] = params
        return params


_PROBE_STREAMS = (_Stream.HALLUCINATION_PROBE_U, _Stream.HALLUCINATION_PROBE_V)
_SIDE_STREAMS = (_Stream.HALLUCINATION_SIDE_W, _Stream.HALLUCINATION_SIDE_H)
_NORMAL_STREAMS = (
    _Stream.CONFIDENCE,
    _Stream.BOX_X0,
    _Stream.BOX_Y0,
    _Stream.BOX_X1,
    _Stream.BOX_Y1,
    _Stream.MASK_DX,
    _Stream.MASK_DY,
)


def _jitter_box(
    box: tuple[int, int, int, int], offsets: NDArray[np.float64], W: int, H: int
) -> tuple[float, float, float, float]:
    """Box edges moved by ``offsets`` times the box sides, kept inside the image and non-empty."""
    x0, y0, x1, y1 = box
    w, h = x1 - x0, y1 - y0
    nx0 = min(max(0.0, x0 + offsets[0] * w), W - 1.0)
    ny0 = min(max(0.0, y0 + offsets[1] * h), H - 1.0)
    nx1 = max(min(float(W), x1 + offsets[2] * w), nx0 + 1.0)
    ny1 = max(min(float(H), y1 + offsets[3] * h), ny0 + 1.0)
    return (nx0, ny0, nx1, ny1)


class _InstanceMask:
    """Builds an instance's full-image mask on demand: its pixels, eroded, shifted."""

    __slots__ = ("_box", "_crop", "_erode", "_shape", "_shift")

    def __init__(
        self,
        shape: tuple[int, int],
        box: tuple[int, int, int, int],
        crop: BoolMask,
        erode: int,
        shift: tuple[int, int],
    ) -> None:
        self._shape = shape
        self._box = box
        self._crop = crop
        self._erode = erode
        self._shift = shift

    def __call__(self) -> BoolMask:
        crop = self._crop
        if self._erode > 0:
            import cv2

            size = 2 * self._erode + 1
            kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (size, size))
            eroded = cv2.erode(
                crop.view(np.uint8), kernel, borderType=cv2.BORDER_CONSTANT, borderValue=0
            ).astype(np.bool_)
            if eroded.any():  # a mask never erodes away: small instances keep their pixels
                crop = eroded
        x0, y0, _, _ = self._box
        dx, dy = self._shift
        mask = _paste(self._shape, crop, x0 + dx, y0 + dy)
        if (dx or dy) and not mask.any():  # shifted off the image: keep it in place
            mask = _paste(self._shape, crop, x0, y0)
        return mask


class _EllipseMask:
    """Mask of a hallucinated box: the background pixels inside its inscribed ellipse."""

    __slots__ = ("_background", "_box", "_centre", "_shape")

    def __init__(
        self,
        shape: tuple[int, int],
        box: tuple[int, int, int, int],
        background: BoolMask,
        centre: tuple[int, int],
    ) -> None:
        self._shape = shape
        self._box = box
        self._background = background
        self._centre = centre

    def __call__(self) -> BoolMask:
        x0, y0, x1, y1 = self._box
        h, w = y1 - y0, x1 - x0
        yy = (np.arange(h) + 0.5 - h / 2.0)[:, None] / (h / 2.0)
        xx = (np.arange(w) + 0.5 - w / 2.0)[None, :] / (w / 2.0)
        crop = (xx * xx + yy * yy <= 1.0) & self._background
        cu, cv = self._centre
        crop[cv - y0, cu - x0] = True  # the centre is background by construction
        return _paste(self._shape, crop, x0, y0)


def _paste(shape: tuple[int, int], crop: BoolMask, x0: int, y0: int) -> BoolMask:
    """A full-image mask with ``crop`` placed at ``(x0, y0)``, clipped to the image."""
    H, W = shape
    out = np.zeros(shape, dtype=np.bool_)
    h, w = crop.shape
    ya, yb = max(0, y0), min(H, y0 + h)
    xa, xb = max(0, x0), min(W, x0 + w)
    if ya < yb and xa < xb:
        out[ya:yb, xa:xb] = crop[ya - y0 : yb - y0, xa - x0 : xb - x0]
    return out
