"""Config validation shared by the config dataclasses: one rule, one message.

Each check takes the config object and the names of its fields, and raises ValueError naming
the first field that breaks the rule and its value (``{label}{name} must be ..., got ...``),
so every config says the same thing about the same mistake. Booleans are never numbers here.
"""

from __future__ import annotations

import math
import numbers
from typing import Any


def _number(v: Any) -> bool:
    return isinstance(v, numbers.Real) and not isinstance(v, bool) and math.isfinite(v)


def _check(obj: Any, names: tuple[str, ...], ok: Any, rule: str, label: str) -> None:
    for name in names:
        v = getattr(obj, name)
        if not ok(v):
            raise ValueError(f"{label}{name} must be {rule}, got {v!r}")


def positive_value(v: Any, name: str) -> float:
    """``v`` as a float if it is a finite number > 0, else ValueError naming ``name``."""
    if not (_number(v) and v > 0):
        raise ValueError(f"{name} must be a finite number > 0, got {v!r}")
    return float(v)


def positive(obj: Any, *names: str, label: str = "") -> None:
    """Every named field a finite number > 0."""
    _check(obj, names, lambda v: _number(v) and v > 0, "a finite number > 0", label)


def non_negative(obj: Any, *names: str, label: str = "") -> None:
    """Every named field a finite number >= 0."""
    _check(obj, names, lambda v: _number(v) and v >= 0, "a finite number >= 0", label)


def fraction(obj: Any, *names: str, label: str = "") -> None:
    """Every named field a finite number in [0, 1)."""
    _check(obj, names, lambda v: _number(v) and 0.0 <= v < 1.0, "in [0, 1)", label)


def count(obj: Any, *names: str, label: str = "") -> None:
    """Every named field an integer >= 1 (NumPy integers too)."""
    _check(obj, names, lambda v: isinstance(v, numbers.Integral) and not isinstance(v, bool)
           and int(v) >= 1, "an integer >= 1", label)


__all__ = ["count", "fraction", "non_negative", "positive", "positive_value"]
