"""The project's user-error type and the validation helpers every entry point uses.

A :class:`TrackvibError` is a mistake the user can fix (a bad value, an unknown name, a
model that is not available, a solver that cannot certify its answer).  The CLI prints it as
one line ``trackvib: error: <message>`` and exits with status 2.  Anything else is a bug and
keeps its traceback.
"""
from __future__ import annotations

import math
from typing import Iterable


class TrackvibError(ValueError):
    """A user-facing error: the message names the parameter and its valid range."""


def _is_number(value) -> bool:
    try:
        float(value)
    except (TypeError, ValueError):
        return False
    return True


def check_finite(name: str, value, unit: str = "") -> float:
    """Return ``float(value)``; raise if it is not a finite number."""
    if not _is_number(value) or not math.isfinite(float(value)):
        raise TrackvibError(f"{name} must be a finite number{_unit(unit)}, got {value!r}")
    return float(value)


def check_positive(name: str, value, unit: str = "") -> float:
    """Return ``float(value)``; raise unless finite and > 0."""
    if not _is_number(value) or not math.isfinite(float(value)) or float(value) <= 0:
        raise TrackvibError(f"{name} must be a finite number > 0{_unit(unit)}, got {value!r}")
    return float(value)


def check_nonnegative(name: str, value, unit: str = "") -> float:
    """Return ``float(value)``; raise unless finite and >= 0."""
    if not _is_number(value) or not math.isfinite(float(value)) or float(value) < 0:
        raise TrackvibError(f"{name} must be a finite number >= 0{_unit(unit)}, got {value!r}")
    return float(value)


def check_range(name: str, value, low: float, high: float, *, low_open=False, high_open=True,
                unit: str = "") -> float:
    """Return ``float(value)``; raise unless it lies in the interval [low, high) (ends per flags)."""
    v = check_finite(name, value, unit)
    bad = (v <= low if low_open else v < low) or (v >= high if high_open else v > high)
    if bad:
        lo = "(" if low_open else "["
        hi = ")" if high_open else "]"
        raise TrackvibError(f"{name} must lie in {lo}{low:g}, {high:g}{hi}{_unit(unit)}, got {value!r}")
    return v


def check_int(name: str, value, minimum: int, maximum: int | None = None) -> int:
    """Return ``int(value)``; raise unless an integer in [minimum, maximum]."""
    try:
        iv = int(value)
        ok = float(value) == iv
    except (TypeError, ValueError, OverflowError):
        ok = False
    if not ok or iv < minimum or (maximum is not None and iv > maximum):
        rng = f">= {minimum}" if maximum is None else f"in [{minimum}, {maximum}]"
        raise TrackvibError(f"{name} must be an integer {rng}, got {value!r}")
    return iv


def check_choice(name: str, value, choices: Iterable[str]) -> str:
    """Return ``value``; raise unless it is one of ``choices`` (listed in the message)."""
    choices = list(choices)
    if value not in choices:
        raise TrackvibError(f"unknown {name} {value!r}; valid: {', '.join(map(str, choices))}")
    return value


def check_band(fmin, fmax, name_min: str = "fmin", name_max: str = "fmax") -> tuple[float, float]:
    """Validate a frequency band 0 <= fmin < fmax (Hz)."""
    lo = check_nonnegative(name_min, fmin, "Hz")
    hi = check_positive(name_max, fmax, "Hz")
    if lo >= hi:
        raise TrackvibError(f"{name_min} must be < {name_max} (0 <= {name_min} < {name_max}), got {lo:g} >= {hi:g} Hz")
    return lo, hi


def _unit(unit: str) -> str:
    return f" (in {unit})" if unit else ""
