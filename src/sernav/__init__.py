"""sernav: SER-Nav zero-shot object navigation and an embedded ObjectNav benchmark."""

from __future__ import annotations

__version__ = "0.1.0"

__all__ = ["__version__"]
