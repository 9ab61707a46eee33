"""Config validation shared by the config dataclasses: one rule, one message.

Each check takes the config object and the names of its fields, and raises ValueError naming
the first field that breaks the rule and its value (``{label}{name} must be ..., got ...``),
so every config says the same thing about the same mistake. Booleans are never numbers here.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable
from typing import TypeGuard


def _number(v: object) -> TypeGuard[float]:
    """A finite real number that is not a bool (numbers.Real: compares and converts as a float)."""
    return isinstance(v, numbers.Real) and not isinstance(v, bool) and math.isfinite(v)


def _check(obj: object, names: tuple[str, ...], ok: Callable[[object], bool], rule: str,
           label: str) -> None:
    for name in names:
        v = getattr(obj, name)
        if not ok(v):
            raise ValueError(f"{label}{name} must be {rule}, got {v!r}")


def positive_value(v: object, name: str) -> float:
    """``v`` as a float if it is a finite number > 0, else ValueError naming ``name``."""
    if not (_number(v) and v > 0):
        raise ValueError(f"{name} must be a finite number > 0, got {v!r}")
    return float(v)


def positive(obj: object, *names: str, label: str = "") -> None:
    """Every named field a finite number > 0."""
    _check(obj, names, lambda v: _number(v) and v > 0, "a finite number > 0", label)


def non_negative(obj: object, *names: str, label: str = "") -> None:
    """Every named field a finite number >= 0."""
    _check(obj, names, lambda v: _number(v) and v >= 0, "a finite number >= 0", label)


def fraction(obj: object, *names: str, label: str = "") -> None:
    """Every named field a finite number in [0, 1)."""
    _check(obj, names, lambda v: _number(v) and 0.0 <= v < 1.0, "in [0, 1)", label)


def count(obj: object, *names: str, label: str = "") -> None:
    """Every named field an integer >= 1 (NumPy integers too)."""
    _check(obj, names, lambda v: isinstance(v, numbers.Integral) and not isinstance(v, bool)
           and int(v) >= 1, "an integer >= 1", label)


__all__ = ["count", "fraction", "non_negative", "positive", "positive_value"]
