"""Validation helpers shared by every parameter dataclass.

Each helper raises :class:`ValueError` whose message names the parameter, the
allowed range and the value received, so that the CLI can print it as a
one-line usage error.
"""

from __future__ import annotations

import math
from numbers import Integral, Real

__all__ = ["check_real", "check_int"]


def _describe(lo: float | None, hi: float | None, lo_open: bool, hi_open: bool) -> str:
    parts = []
    if lo is not None:
        parts.append(f"{'>' if lo_open else '>='} {lo:g}")
    if hi is not None:
        parts.append(f"{'<' if hi_open else '<='} {hi:g}")
    return "a finite number " + " and ".join(parts) if parts else "a finite number"


def check_real(
    name: str,
    value: object,
    *,
    lo: float | None = None,
    hi: float | None = None,
    lo_open: bool = False,
    hi_open: bool = False,
) -> float:
    """Return ``value`` as a float, or raise ``ValueError`` naming ``name``.

    Parameters
    ----------
    name : str
        Parameter name used in the error message.
    value : object
        Candidate value; bools and non-real types are rejected.
    lo, hi : float, optional
        Bounds of the allowed interval.
    lo_open, hi_open : bool
        Whether the corresponding bound is excluded.
    """
    allowed = _describe(lo, hi, lo_open, hi_open)
    if isinstance(value, bool) or not isinstance(value, Real):
        raise ValueError(f"{name} must be {allowed}, got {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{name} must be {allowed}, got {value!r}")
    if lo is not None and (v < lo or (lo_open and v == lo)):
        raise ValueError(f"{name} must be {allowed}, got {value!r}")
    if hi is not None and (v > hi or (hi_open and v == hi)):
        raise ValueError(f"{name} must be {allowed}, got {value!r}")
    return v


def check_int(name: str, value: object, *, lo: int = 1, hi: int | None = None) -> int:
    """Return ``value`` as an int in ``[lo, hi]``, or raise ``ValueError`` naming ``name``."""
    rng = f">= {lo}" + (f" and <= {hi}" if hi is not None else "")
    if isinstance(value, bool) or not isinstance(value, Integral):
        raise ValueError(f"{name} must be an integer {rng}, got {value!r}")
    v = int(value)
    if v < lo or (hi is not None and v > hi):
        raise ValueError(f"{name} must be an integer {rng}, got {value!r}")
    return v
