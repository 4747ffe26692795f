"""What a goal phrase means to the simulated detector and image-text scorer.

A label that is a catalog category name takes the noise profile's own path, unchanged. Any
other label is a *phrase*; its :class:`PhraseGrounding` says, from the text encoder's
cosines (:mod:`sernav.perception.phrases`) and the hand-written names
(:mod:`sernav.vocabulary.names`):

- the category it *names*: the one the names list ties it to, else the closest category when
  the cosine reaches ``synonym_floor``, else none (an unrelated word);
- the *wording factor* ``t = clip((1 - cos) / (1 - synonym_floor), 0, 1)`` of the named
  category (0 for a name as close as the canonical one, 1 at or below the floor);
- the *related* categories: others with a cosine of at least ``related.floor``, each with a
  confusability ``confusability_at_one * (cos - floor) / (1 - floor)``.

The named category's instances are detected with probability ``1 - (1 - recall_at_floor) t``
times the canonical name's and a confidence mean ``confidence_drop_at_floor * t`` lower; the
image-text lift of the named category in view is ``1 - (1 - target_ratio_at_floor) t`` of
the canonical one. The named category's look-alikes are the detector's business: a phrase
that names a category inherits that category's row of the profile's confusion table (an
armchair answers "couch" as often as it answers "sofa"), combined with the ``related``
categories by their maximum (``SimulatedDetector._phrase_instances`` in
:mod:`sernav.perception.simulated.detector`). The parameters are
``sernav/data/wording.yaml``; their anchors are in ``docs/perception.md``.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path

from pydantic import Field

from sernav.config import StrictModel, load_yaml_model, package_data_path
from sernav.perception.phrases import PhraseResolver
from sernav.vocabulary.names import CategoryNames, category_names, normalize_phrase


class WordingDetection(StrictModel):
    recall_at_floor: float = Field(ge=0.0, le=1.0)
    confidence_drop_at_floor: float = Field(ge=0.0, le=1.0)


class WordingRelated(StrictModel):
    floor: float = Field(gt=-1.0, lt=1.0)
    confusability_at_one: float = Field(ge=0.0, le=1.0)


class WordingItm(StrictModel):
    target_ratio_at_floor: float = Field(ge=0.0, le=1.0)


class WordingConfig(StrictModel):
    """The word-dependence of simulated perception (``sernav/data/wording.yaml``)."""

    version: int = Field(ge=1)
    synonym_floor: float = Field(gt=-1.0, lt=1.0)
    detection: WordingDetection
    related: WordingRelated
    itm: WordingItm


@functools.lru_cache(maxsize=1)
def load_wording() -> WordingConfig:
    return load_yaml_model(WordingConfig, package_data_path("wording.yaml"))


@dataclass(frozen=True)
class PhraseGrounding:
    """What one phrase means for the simulated perception (see the module docstring)."""

    phrase: str
    named: str | None
    cosine: float
    wording: float
    related: dict[str, float]

    def recall_scale(self, cfg: WordingConfig) -> float:
        return 1.0 - (1.0 - cfg.detection.recall_at_floor) * self.wording

    def confidence_drop(self, cfg: WordingConfig) -> float:
        return cfg.detection.confidence_drop_at_floor * self.wording

    def itm_scale(self, cfg: WordingConfig) -> float:
        return 1.0 - (1.0 - cfg.itm.target_ratio_at_floor) * self.wording


def wording_factor(cosine: float, floor: float) -> float:
    return min(1.0, max(0.0, (1.0 - cosine) / (1.0 - floor)))


class PhraseGrounder:
    """Groundings of phrases, computed once per phrase."""

    def __init__(
        self,
        cache_dir: Path | None,
        config: WordingConfig | None = None,
        names: CategoryNames | None = None,
        resolver: PhraseResolver | None = None,
    ) -> None:
        self.config = config if config is not None else load_wording()
        self.names = names if names is not None else category_names()
        # Never embeds: a run embeds its goal phrases in its setup, before any episode.
        self.resolver = (
            resolver if resolver is not None else PhraseResolver(cache_dir, encode=False)
        )
        self._known: dict[str, PhraseGrounding] = {}

    def ground(self, phrase: str) -> PhraseGrounding:
        key = normalize_phrase(phrase)
        known = self._known.get(key)
        if known is not None:
            return known
        cfg = self.config
        cosines = self.resolver.cosines(key)
        named = self.names.category_named(key)
        if named is None:
            best, cos = cosines.best()
            named = best if cos >= cfg.synonym_floor else None
        cosine = cosines.of(named) if named is not None else 0.0
        rel = cfg.related
        related = {
            c: rel.confusability_at_one * (cos - rel.floor) / (1.0 - rel.floor)
            for c, cos in zip(cosines.categories, cosines.cosines.tolist(), strict=True)
            if c != named and cos >= rel.floor
        }
        grounding = PhraseGrounding(
            phrase=key,
            named=named,
            cosine=cosine,
            wording=wording_factor(cosine, cfg.synonym_floor) if named is not None else 1.0,
            related=related,
        )
        self._known[key] = grounding
        return grounding
