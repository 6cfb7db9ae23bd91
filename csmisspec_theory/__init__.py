"""csmisspec-theory: choice-set misspecification in reward inference, made executable."""

from __future__ import annotations

__version__ = "0.1.0"
