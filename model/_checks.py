"""The one scalar range check behind the model's ValueError messages."""

from __future__ import annotations

import math


def in_range(value, name: str, unit: str, hi: float, allow_zero: bool = False) -> float:
    """``value`` as a float in (0, hi] (or [0, hi]); ``ValueError`` names ``name`` and the range."""
    left = "[0" if allow_zero else "(0"
    allowed = f"{left}, {hi:g}] {unit}".rstrip()
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number in {allowed}; got {value!r}") from None
    if not (math.isfinite(x) and (x >= 0 if allow_zero else x > 0) and x <= hi):
        raise ValueError(f"{name} must be in {allowed}; got {value!r}")
    return x
