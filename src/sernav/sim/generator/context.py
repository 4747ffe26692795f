"""Context strength: one world axis that scales how strongly placement follows the
co-occurrence table (issue 31).

The generator places objects by the co-occurrence table (room priors, near relations; see
:mod:`sernav.sim.generator.furnish`). ``context_strength = s`` furnishes from a *scaled*
table instead, each number moved away from (``s > 1``) or toward (``s < 1``) what it would
be if placement ignored which category it is placed with:

- a near relation's ``p`` (and ``p_reverse``) becomes ``pbar + s (p - pbar)``, ``pbar`` the
  mean ``p`` over all near relations of the table;
- a room prior ``prior(c, r)`` becomes ``m(c) + s (prior(c, r) - m(c))``, ``m(c)`` the mean
  prior of ``c`` over the room types,

each clipped to ``[0, 1]``. At ``s = 0`` (``none``) every group member is drawn with the
same probability whatever it stands with and every room type draws the same mix: a
negative control. ``s = 1`` (``default``) is the calibrated world itself: the table is
returned unchanged and nothing else happens, so houses, episodes and records are those of
today bit for bit. Above 1 typical pairings and room mixes are exaggerated and the world
is arranged so that context is seen before the goal, as in a house where the bathroom's
sink shows through the door before the toilet behind the wall
(:mod:`sernav.sim.generator.companions`): goal instances (the dataset's target
categories) stand by a door of their room, each gets about ``(s - 1)`` *companions* in its
room and about ``(s - 1)`` more in the room beyond each door near it (furniture, or what
hangs beside the door or lies before it, of the categories the scaled table places most
strongly with it, within 2 m of it), other objects keep away from goals they are weak
partners of, and corridors give way to rooms (a corridor holds almost no context: the
table gives hallways few partners), all in proportion to :func:`arrangement_share`
(``positive``, the positive control, applies them fully). The catalog's group geometry
(which member stands where relative to its anchor) is never scaled.

The transform is a pure function of the table and ``s``; the scaled table has its own
digest, so a dataset built at another level is cached apart (its houses carry it).
"""

from __future__ import annotations

import hashlib
from dataclasses import replace
from typing import Annotated, Final

import numpy as np
from pydantic import BeforeValidator, Field

from sernav.vocabulary.cooccurrence import Cooccurrence, NearRelation

#: The named levels. ``positive`` is a world setting chosen from world statistics alone
#: (``sernav dataset context-stats``; docs/datasets.md), never from agent results.
CONTEXT_LEVELS: Final[dict[str, float]] = {"none": 0.0, "default": 1.0, "positive": 3.0}
DEFAULT_CONTEXT_STRENGTH: Final = CONTEXT_LEVELS["default"]
#: Names what the levels below the default make of a house; bumped whenever the same
#: (config, seed) at such a level gives other houses (part of their dataset cache key).
CONTEXT_GENERATOR: Final = "sernav-context-v1"
#: The same for the levels above the default (companions, goals by the door; v2: issue 31's
#: second part, context placed where it is seen before the goal; v3: goals out of sight
#: from beyond the door, the rooms likely to hold goals furnished first with their
#: threshold companions, wall-hung and walkable threshold companions, no corridors).
POSITIVE_CONTEXT_GENERATOR: Final = "sernav-context-v3"
#: Strength above the default at which the arrangement of the positive side is complete:
#: every goal placement tries its door sites first and corridors have given way
#: (:func:`arrangement_share`).
ARRANGEMENT_FULL_AT: Final = 2.0
#: Largest strength accepted: far above it every table number is 0 or 1 already.
MAX_CONTEXT_STRENGTH: Final = 10.0


def arrangement_share(strength: float) -> float:
    """How far the positive side's arrangement is applied at ``strength``: 0 at and below
    the default, rising linearly to 1 at ``DEFAULT_CONTEXT_STRENGTH + ARRANGEMENT_FULL_AT``
    (the ``positive`` level) and 1 above. It is the probability that a placement uses the
    context site order, and the share by which corridors give way in the room program."""
    excess = (strength - DEFAULT_CONTEXT_STRENGTH) / ARRANGEMENT_FULL_AT
    return float(np.clip(excess, 0.0, 1.0))


def parse_context_strength(value: object) -> object:
    """A level name (``none``, ``default``, ``positive``) or a number; other values are
    passed on for the number check to reject."""
    if isinstance(value, str):
        text = value.strip().lower()
        if text in CONTEXT_LEVELS:
            return CONTEXT_LEVELS[text]
        try:
            return float(text)
        except ValueError:
            names = ", ".join(CONTEXT_LEVELS)
            raise ValueError(
                f"context strength {value!r}: not a number nor one of {names}"
            ) from None
    return value


#: A context strength in a config: a level name or a number in [0, 10].
ContextStrength = Annotated[
    float,
    BeforeValidator(parse_context_strength),
    Field(ge=0.0, le=MAX_CONTEXT_STRENGTH),
]


def context_level_name(strength: float) -> str:
    """The level's name when ``strength`` is a named level, else the number (``1.5``)."""
    for name, value in CONTEXT_LEVELS.items():
        if abs(value - strength) < 1e-12:
            return name
    return f"{strength:g}"


def context_generator(strength: float) -> str:
    """The generator name a house at ``strength`` carries in its table digest and cache key
    (not used at the default level, which is today's world)."""
    return POSITIVE_CONTEXT_GENERATOR if strength > DEFAULT_CONTEXT_STRENGTH else CONTEXT_GENERATOR


def _scale(value: float, mean: float, strength: float) -> float:
    return float(np.clip(mean + strength * (value - mean), 0.0, 1.0))


def scaled_cooccurrence(table: Cooccurrence, strength: float) -> Cooccurrence:
    """The table the generator furnishes from at ``strength`` (the table itself at the
    default level)."""
    if strength == DEFAULT_CONTEXT_STRENGTH:
        return table
    if not 0.0 <= strength <= MAX_CONTEXT_STRENGTH:
        raise ValueError(f"context strength {strength}: must be in [0, {MAX_CONTEXT_STRENGTH:g}]")
    ps = [r.p for r in table.relations] + [
        r.p_reverse for r in table.relations if r.p_reverse is not None
    ]
    pbar = float(np.mean(ps)) if ps else 0.0
    relations = tuple(
        NearRelation(
            r.a,
            r.b,
            r.relation,
            _scale(r.p, pbar, strength),
            None if r.p_reverse is None else _scale(r.p_reverse, pbar, strength),
            r.source,
        )
        for r in table.relations
    )
    categories = sorted({c for priors in table.priors.values() for c in priors})
    n_rooms = max(len(table.priors), 1)
    marginal = {c: sum(p.get(c, 0.0) for p in table.priors.values()) / n_rooms for c in categories}
    priors = {
        room: {
            c: v
            for c in categories
            if (v := _scale(table.priors[room].get(c, 0.0), marginal[c], strength)) > 0.0
        }
        for room in table.room_types
    }
    tag = f"{table.digest}:{context_generator(strength)}:context_strength={strength!r}"
    digest = hashlib.sha256(tag.encode()).hexdigest()
    return replace(table, priors=priors, relations=relations, digest=digest[:16])


__all__ = [
    "ARRANGEMENT_FULL_AT",
    "CONTEXT_GENERATOR",
    "CONTEXT_LEVELS",
    "DEFAULT_CONTEXT_STRENGTH",
    "MAX_CONTEXT_STRENGTH",
    "POSITIVE_CONTEXT_GENERATOR",
    "ContextStrength",
    "arrangement_share",
    "context_generator",
    "context_level_name",
    "parse_context_strength",
    "scaled_cooccurrence",
]
