"""Exceptions whose message is the one line a user sees."""

from __future__ import annotations


class SernavError(Exception):
    """Base class: the message is a complete, one-line explanation for the user."""


class ConfigError(SernavError):
    """A configuration, dataset or data file is malformed; the message names file and field."""


class EpisodeError(SernavError):
    """An episode cannot be run (unreachable goal, bad observation ...)."""
